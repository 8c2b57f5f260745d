"""Loading graph files, and the oracle spec of a graph file's task."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

import lgts.automata
from lgts.errors import InputError
from lgts.loading import load_graph, load_oracle
from lgts.logic import parse_file
from lgts.resources import specs_dir

REPO = Path(__file__).resolve().parents[1]
GRAPH_FILES = sorted([*specs_dir().glob("*/llm*.json"), *specs_dir().glob("*/oracle.ltlf"),
                      *(REPO / "experiments" / "n_sweep").glob("*.json")])


@pytest.mark.parametrize("path", GRAPH_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_the_oracle_of_every_shipped_graph_file_is_the_loaded_graphs(path):
    assert load_oracle(path) == load_graph(path).oracle()


def test_an_llm_answer_has_its_domains_oracle():
    domain_oracle = parse_file(specs_dir() / "doorkey_synonyms" / "oracle.ltlf")
    assert load_oracle(specs_dir() / "doorkey_synonyms" / "llm.json") == domain_oracle


def test_a_domain_argument_overrides_the_answers_own(tmp_path):
    answer = specs_dir() / "doorkey" / "llm.json"
    other = tmp_path / "doorkey_strict"
    other.mkdir()
    shutil.copy(specs_dir() / "doorkey" / "domain.toml", other / "domain.toml")
    (other / "oracle.ltlf").write_text("G !At(Lava) & F(Holding(Key_2) & F At(Green_Goal))\n")
    expected = parse_file(other / "oracle.ltlf")
    assert expected != load_oracle(answer)
    assert load_oracle(answer, other / "domain.toml") == expected


def test_a_spec_is_its_own_oracle_and_is_not_translated(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the oracle of a spec file needs no DFA")

    monkeypatch.setattr(lgts.automata, "to_dfa", refuse)
    path = specs_dir() / "search_rescue" / "oracle.ltlf"
    assert load_oracle(path) == parse_file(path)


def test_an_answer_without_a_domain_has_no_oracle(tmp_path):
    record = json.loads((specs_dir() / "doorkey" / "llm.json").read_text())
    record.pop("domain", None)
    file = tmp_path / "llm.json"
    file.write_text(json.dumps(record))
    assert load_graph(file).domain is None
    assert load_oracle(file) is None


def _answer_with(tmp_path, **changes):
    record = json.loads((specs_dir() / "doorkey" / "llm.json").read_text())
    record.update(changes)
    file = tmp_path / "llm.json"
    file.write_text(json.dumps(record))
    return file


def _bad_files(tmp_path):
    """(name, path, domain) of graph files that load_graph refuses."""
    bad_spec = tmp_path / "bad.ltlf"
    bad_spec.write_text("F(a &")
    spec = specs_dir() / "doorkey" / "oracle.ltlf"
    answer = specs_dir() / "doorkey" / "llm.json"
    mixed = json.loads(answer.read_text())["paths"]
    mixed[1] = mixed[1][1:]  # a path that starts elsewhere
    return [
        ("a directory", tmp_path, None),
        ("a missing spec", tmp_path / "missing.ltlf", None),
        ("a missing answer", tmp_path / "missing.json", None),
        ("a spec that does not parse", bad_spec, None),
        ("an unknown domain for a spec", spec, "doorky"),
        ("an unknown domain for an answer", answer, "doorky"),
        ("an answer whose domain key is unknown", _answer_with(tmp_path, domain="doorky"), None),
        ("paths that do not fit the domain key",
         _answer_with(tmp_path, domain=str(specs_dir() / "search_rescue")), None),
        ("paths that do not fit the domain argument", answer, "search_rescue"),
        ("paths from different starts without a domain", _answer_with(
            tmp_path, domain=None, paths=mixed), None),
    ]


def test_bad_graph_files_are_the_errors_of_loading_the_graph(tmp_path):
    for name, path, domain in _bad_files(tmp_path):
        with pytest.raises((InputError, FileNotFoundError)) as graph_error:
            load_graph(path, domain)
        with pytest.raises(type(graph_error.value)) as oracle_error:
            load_oracle(path, domain)
        assert str(oracle_error.value) == str(graph_error.value), name


def test_a_spec_without_a_sub_goal_graph_is_still_its_own_oracle(tmp_path):
    path = tmp_path / "empty.ltlf"
    path.write_text("F a & G !a\n")
    with pytest.raises(InputError):
        load_graph(path)
    assert load_oracle(path) == parse_file(path)
