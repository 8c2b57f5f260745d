from __future__ import annotations

import json
import shutil

import pytest

from lgts.domain import load_domain
from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import SubgoalGraph
from lgts.llm.record import FORMAT, LLMRecord, load_llm_json
from lgts.logic import Atom
from lgts.resources import specs_dir

SHIPPED = sorted(p.relative_to(specs_dir()).as_posix() for p in specs_dir().glob("*/llm*.json"))


def test_shipped_files_are_there():
    assert {"doorkey/llm.json", "doorkey/llm_oracle_paths.json", "doorkey_distractors/llm.json",
            "doorkey_synonyms/llm.json", "search_rescue/llm.json"} <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED, ids=SHIPPED)
def test_shipped_file_loads_says_where_it_came_from(name):
    path = specs_dir() / name
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == FORMAT
    assert "hand-written" in data["source"] and "not a" in data["source"]
    record = load_llm_json(path)
    domain = load_domain(path.parent.name)
    assert record.domain == domain.name and record.checked_domain == domain
    assert len(record.paths) == data["n"]
    graph = record.graph()
    assert isinstance(graph, SubgoalGraph)
    assert graph.label(graph.goal) == domain.goal and graph.avoid == domain.avoid
    assert graph.paths()  # the goal is reachable


def test_at_least_one_shipped_file_exercises_the_grammar():
    assert any("responses" in json.loads((specs_dir() / n).read_text()) for n in SHIPPED)


def test_running_example_graph():
    record = load_llm_json(specs_dir() / "doorkey" / "llm.json")
    graph = record.graph(load_domain("doorkey"))
    assert set(graph.edges) == {
        ("At(OutsideRoom)", "Holding(Key_1)"), ("Holding(Key_1)", "Unlocked(Door)"),
        ("Unlocked(Door)", "At(Green_Goal)"), ("At(OutsideRoom)", "Holding(Key_2)"),
        ("Holding(Key_2)", "Unlocked(Door)"), ("At(OutsideRoom)", "Unlocked(Door)"),
        ("Holding(Key_2)", "At(Green_Goal)"),
    }
    assert graph.start == "At(OutsideRoom)" and graph.goal == "At(Green_Goal)"
    assert graph.source == "llm"
    assert record.paths[0][1] == Atom("Holding(Key_1)")


def test_oracle_paths_graph():
    graph = load_llm_json(specs_dir() / "doorkey" / "llm_oracle_paths.json").graph()
    # the paper's oracle graph: start, Key_1, Key_2, Door, Goal; 5 edges
    assert len(graph.nodes) == 5 and len(graph.edges) == 5


def test_graph_checks_paths_against_another_domain():
    record = load_llm_json(specs_dir() / "doorkey_distractors" / "llm.json")
    with pytest.raises(InputError, match=r"do not fit domain 'doorkey': path 3, state 2: "
                                         r"unknown entity 'Apple'"):
        record.graph("doorkey")


def test_round_trip(tmp_path):
    record = load_llm_json(specs_dir() / "search_rescue" / "llm.json")
    out = tmp_path / "out.json"
    record.save(out)
    again = load_llm_json(out)
    assert again.paths == record.paths
    assert again.to_json()["paths"] == record.path_strings()


def _write(tmp_path, data, name="llm.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data, encoding="utf-8")
    return path


PATH = ["At(OutsideRoom)", "Holding(Key_1)", "Unlocked(Door)", "At(Green_Goal)"]

BAD = [
    ("[1, 2]", InputError, "expected a JSON object, got a list"),
    ("{", InputError, r"invalid JSON"),
    ({"path": [PATH]}, UnknownNameError, r"unknown key 'path'; did you mean 'paths'\?"),
    ({"format": "lgts.llm/2", "paths": [PATH]}, InputError,
     r"key 'format': unknown format 'lgts.llm/2'"),
    ({"domain": "doorkey"}, InputError, "needs key 'paths'"),
    ({"paths": "At(OutsideRoom)"}, InputError, "key 'paths' must be a non-empty list"),
    ({"paths": [[1, 2]]}, InputError, r"key 'paths\[0\]' must be a list of state strings"),
    ({"paths": [["At(OutsideRoom)", "Holding(Key_1) &"]]}, InputError,
     r"key 'paths\[0\]\[1\]'.*unexpected end of input"),
    ({"domain": "doorkey", "paths": [PATH[:1] + ["Holds(Key_1)"] + PATH[2:]]}, InputError,
     r"key 'paths': path 1, state 2: unknown predicate 'Holds'; did you mean 'Holding'\?"),
    ({"domain": "doorkey", "paths": [PATH[1:]]}, InputError,
     r"key 'paths': path 1, state 1: a path must begin with the start state"),
    ({"domain": "doorkey", "responses": ["no paths here"]}, InputError,
     r"key 'responses': no valid path in 1 answer\(s\): responses\[0\]: no sequence found"),
    ({"responses": "text"}, InputError, "key 'responses' must be a non-empty list of strings"),
    ({"responses": []}, InputError, "key 'responses' must be a non-empty list of strings$"),
    ({"n": 0, "paths": [PATH]}, InputError, r"key 'n' must be an integer in \[1, 1000\]"),
    ({"n": 10**30, "paths": [PATH]}, InputError,
     r"key 'n' must be an integer in \[1, 1000\], got an integer of 31 digits"),
    ({"model": 3, "paths": [PATH]}, InputError, "key 'model' must be a string"),
    ({"attempts": [{"response": 3}]}, InputError, "needs key 'paths'"),
]


@pytest.mark.parametrize("data,error,message", BAD, ids=[
    "not-object", "not-json", "unknown-key", "format", "no-paths", "paths-not-list",
    "state-not-string", "state-syntax", "unknown-predicate", "wrong-start", "no-valid-response",
    "responses-not-list", "responses-empty", "bad-n", "huge-n", "bad-model", "attempt-not-text"])
def test_bad_files_name_file_and_key(tmp_path, data, error, message):
    path = _write(tmp_path, data)
    with pytest.raises(error, match=message) as info:
        load_llm_json(path)
    assert str(path) in str(info.value)


def test_repeated_paths_are_dropped(tmp_path):
    record = load_llm_json(_write(tmp_path, {"domain": "doorkey", "paths": [PATH, PATH]}))
    assert len(record.paths) == 1
    assert record.problems == ["path 2 repeats path 1; dropped"]


def test_attempts_serve_as_responses(tmp_path):
    text = "Sequence 1: " + repr(PATH)
    data = {"domain": "doorkey", "attempts": [{"response": text}]}
    record = load_llm_json(_write(tmp_path, data))
    assert record.path_strings() == [PATH]


def test_responses_stop_at_n_and_keep_problems(tmp_path):
    responses = ["At(OutsideRoom) -> Holds(Key_1) -> At(Green_Goal)",
                 "Sequence 1: " + repr(PATH), "Sequence 1: ['At(OutsideRoom)', 'At(Green_Goal)']"]
    record = load_llm_json(_write(tmp_path, {"domain": "doorkey", "n": 1, "responses": responses}))
    assert record.path_strings() == [PATH]
    assert record.problems == [
        "responses[0]: path 1, state 2: unknown predicate 'Holds'; did you mean 'Holding'?"]


def test_domain_argument_overrides_file(tmp_path):
    synonym_path = ["At(OutsideRoom)", "Holding(Code_1)", "Unlocked(Gate)", "At(Green_Goal)"]
    path = _write(tmp_path, {"paths": [synonym_path]})
    unchecked = load_llm_json(path)
    assert unchecked.domain is None and unchecked.checked_domain is None
    assert unchecked.path_strings() == [synonym_path]
    checked = load_llm_json(path, domain="doorkey_synonyms")
    assert checked.path_strings() == [PATH]
    assert checked.domain == "doorkey_synonyms"


def test_unknown_domain_name_stays_unchecked(tmp_path):
    record = load_llm_json(_write(tmp_path, {"domain": "my_lab", "paths": [["a", "b(c)"]]}))
    assert record.domain == "my_lab" and record.checked_domain is None
    graph = record.graph()
    assert graph.start == "a" and graph.goal == "b(c)"


def test_sibling_domain_toml_is_used(tmp_path):
    folder = tmp_path / "mydoor"
    shutil.copytree(specs_dir() / "doorkey", folder)
    (folder / "domain.toml").write_text(
        (folder / "domain.toml").read_text().replace("n = 4", 'name = "mydoor"\nn = 4'))
    data = json.loads((folder / "llm.json").read_text())
    data["domain"] = "mydoor"
    (folder / "llm.json").write_text(json.dumps(data))
    record = load_llm_json(folder / "llm.json")
    assert record.checked_domain.folder == folder.resolve()


def test_record_to_json_key_order():
    record = LLMRecord(paths=[[Atom("a"), Atom("b")]], domain="d", source="s", n=1)
    assert list(record.to_json()) == ["format", "domain", "source", "n", "paths"]
