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


def test_bad_graph_files_are_errors_as_when_loading_the_graph(tmp_path):
    with pytest.raises(InputError, match="is a directory"):
        load_oracle(tmp_path)
    with pytest.raises(FileNotFoundError):
        load_oracle(tmp_path / "missing.ltlf")
    with pytest.raises(FileNotFoundError):
        load_oracle(tmp_path / "missing.json")
    bad = tmp_path / "bad.ltlf"
    bad.write_text("F(a &")
    with pytest.raises(InputError, match="bad.ltlf"):
        load_oracle(bad)
