from __future__ import annotations

import json
import subprocess
import sys

import pytest

from lgts.cli import main
from lgts.graphs import SubgoalGraph

START, K1, K2, DOOR, GOAL = ("At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)",
                             "Unlocked(Door)", "At(Green_Goal)")


@pytest.fixture
def doorkey(root):
    return root / "specs" / "doorkey"


def test_llm_graph_as_json(doorkey, capsys):
    assert main(["graph", str(doorkey / "llm.json"), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [n["name"] for n in data["nodes"]] == [START, K1, DOOR, GOAL, K2]
    assert all(n["label"] == n["name"] for n in data["nodes"])
    assert (data["start"], data["goal"], data["avoid"]) == (START, GOAL, "At(Lava)")
    tasks = {(e["src"], e["dst"]): e["task"] for e in data["edges"]}
    assert len(tasks) == 7
    assert tasks[(START, DOOR)] == ("F Unlocked(Door) & G !Holding(Key_1) & G !Holding(Key_2) "
                                    "& G !At(Lava)")
    assert tasks[(K2, GOAL)] == "F At(Green_Goal) & G !Unlocked(Door) & G !At(Lava)"
    graph = SubgoalGraph.from_json(data)
    assert len(graph.paths()) == 4


def test_oracle_graph_takes_the_start_from_the_domain_beside_it(doorkey, capsys):
    assert main(["graph", str(doorkey / "oracle.ltlf"), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [n["name"] for n in data["nodes"]] == [START, K1, K2, DOOR, GOAL]
    assert [(e["src"], e["dst"]) for e in data["edges"]] == [
        (START, K1), (START, K2), (K1, DOOR), (K2, DOOR), (DOOR, GOAL)]
    assert data["edges"][0]["task"] == "F Holding(Key_1) & G !Holding(Key_2) & G !At(Lava)"


def test_spec_without_domain_has_a_true_start(tmp_path, capsys):
    spec = tmp_path / "spec.ltlf"
    spec.write_text("G !lava & F(a & F b)\n")
    assert main(["graph", str(spec), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["start"] == "true" and data["goal"] == "b" and data["avoid"] == "lava"
    assert main(["graph", str(spec), "--format", "json", "--domain", "doorkey"]) == 0
    assert json.loads(capsys.readouterr().out)["start"] == START


def test_dot_is_the_default(doorkey, capsys):
    assert main(["graph", str(doorkey / "llm.json")]) == 0
    out = capsys.readouterr().out
    assert out.startswith('digraph "subgoals" {') and out.count(" -> ") == 7


@pytest.mark.parametrize("name", ["g.png", "g.json", "g.dot"])
def test_format_follows_the_output_suffix(doorkey, tmp_path, capsys, name):
    target = tmp_path / name
    assert main(["graph", str(doorkey / "oracle.ltlf"), "-o", str(target)]) == 0
    fmt = name.split(".")[1]
    assert capsys.readouterr().out == f"wrote {target} (5 nodes, 5 edges, {fmt})\n"
    data = target.read_bytes()
    if fmt == "png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n")
    elif fmt == "json":
        assert len(json.loads(data)["nodes"]) == 5
    else:
        assert data.startswith(b"digraph")


@pytest.mark.parametrize(("args", "message"), [
    (["-o", "g.jpg"], "g.jpg: -o names a .jpg file, but this writes DOT; name it "),
    (["--format", "png", "-o", "g.dot"], "g.dot: -o names a .dot file, but this writes PNG"),
    (["--format", "dot", "-o", "g.json"], "g.json: -o names a .json file, but this writes DOT"),
    (["--format", "json", "-o", "g.png"], "g.png: -o names a .png file, but this writes JSON; "
                                          "name it "),
], ids=["jpg", "png-as-dot", "dot-as-json", "json-as-png"])
def test_an_output_named_for_another_format_exits_2(doorkey, tmp_path, capsys, args, message):
    argv = [a if not a.startswith("g.") else str(tmp_path / a) for a in args]
    assert main(["graph", str(doorkey / "llm.json"), *argv]) == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_dot_to_a_file_of_any_other_name(doorkey, tmp_path, capsys):
    target = tmp_path / "g.txt"
    assert main(["graph", str(doorkey / "llm.json"), "-o", str(target)]) == 0
    assert target.read_text().startswith('digraph "subgoals" {')


def test_bad_inputs_exit_2(doorkey, tmp_path, capsys):
    assert main(["graph", str(tmp_path / "missing.json")]) == 2
    assert "missing.json: no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.ltlf"
    bad.write_text("F (a &\n")
    assert main(["graph", str(bad)]) == 2
    assert "bad.ltlf:1:7: unexpected end of input" in capsys.readouterr().err
    assert main(["graph", str(doorkey / "llm.json"), "--domain", "doorkee"]) == 2
    assert "did you mean 'doorkey'" in capsys.readouterr().err
    unsat = tmp_path / "unsat.ltlf"
    unsat.write_text("F a & G !a\n")
    assert main(["graph", str(unsat)]) == 2
    assert "accepts no trace" in capsys.readouterr().err


def test_imports_neither_torch_nor_stable_baselines3(doorkey, root):
    code = (
        "import sys, json; from lgts.cli import main; code = main(sys.argv[1:]); "
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('torch', 'stable_baselines3')); print(json.dumps(heavy), file=sys.stderr); "
        "sys.exit(code)"
    )
    for fmt in ("json", "dot"):
        for source in ("llm.json", "oracle.ltlf"):
            done = subprocess.run(
                [sys.executable, "-c", code, "graph", str(doorkey / source), "--format", fmt],
                capture_output=True, text=True, cwd=root, env={"PYTHONPATH": str(root)},
                timeout=120,
            )
            assert done.returncode == 0, done.stderr
            assert json.loads(done.stderr.strip().splitlines()[-1]) == []


def test_edges_that_can_never_succeed_are_warned_about(tmp_path, capsys):
    # Unlocked(Door) & At(Lava) lies inside the avoid condition: that edge is empty
    answer = tmp_path / "llm.json"
    answer.write_text(json.dumps({"format": "lgts.llm/1", "paths": [
        ["s", "a", "g"], ["s", "a & b", "g"], ["s", "c & lava", "g"]]}))
    graph = SubgoalGraph.from_paths([["s", "a", "g"], ["s", "a & b", "g"],
                                     ["s", "c & lava", "g"]], avoid="lava")
    assert graph.empty_edges() == [("s", "c & lava")]
    from lgts.cli._common import warn_graph

    assert warn_graph(graph) == 1
    err = capsys.readouterr().err
    assert "warning: edge s -> c & lava can never succeed" in err
    assert "s -> a " not in err  # a & b implies a: no conflict there


def test_graph_reports_ambiguous_successors(doorkey, capsys):
    assert main(["graph", str(doorkey / "oracle.ltlf")]) == 0
    err = capsys.readouterr().err
    assert ("note: successors Holding(Key_1) and Holding(Key_2) of At(OutsideRoom) can hold "
            "on the same letter") in err
    assert "warning" not in err


def test_the_most_specific_successor_gets_the_letter(root, capsys):
    spec = root / "specs" / "search_rescue" / "llm.json"
    assert main(["graph", str(spec), "--format", "json"]) == 0
    out = capsys.readouterr()
    tasks = {(e["src"], e["dst"]): e["task"] for e in json.loads(out.out)["edges"]}
    both = "Extinguished(Fire) & Rescued(Survivor_1)"
    assert tasks[("Extinguished(Fire)", both)] == (
        f"F({both}) & G(Rescued(Survivor_1) -> {both}) & G !Rescued(Survivor_2) & "
        f"G !(Extinguished(Fire) & Rescued(Survivor_1) & Rescued(Survivor_2)) & G !At(Fire)")
    assert "can never succeed" not in out.err
