"""``lgts simulate`` end to end through the command-line entry point."""

from __future__ import annotations

import json

import pytest

from lgts import cli as lgts_cli
from lgts.resources import specs_dir

Q0, Q1, Q2, Q3, Q4 = (
    "At(OutsideRoom)",
    "Holding(Key_1)",
    "Holding(Key_2)",
    "Unlocked(Door)",
    "At(Green_Goal)",
)
STUDENT = str(specs_dir() / "doorkey" / "student.toml")


@pytest.fixture
def run_lgts(monkeypatch, capsys):
    """Run ``lgts ARGS``; return (exit status, stdout, stderr)."""
    import importlib

    available = []
    for name in lgts_cli.COMMANDS:  # other sub-commands may not exist in this checkout yet
        try:
            importlib.import_module(f"lgts.cli.{name}")
        except ImportError:
            continue
        available.append(name)
    monkeypatch.setattr(lgts_cli, "COMMANDS", tuple(available))

    def run(*args):
        status = lgts_cli.main([str(a) for a in args])
        out, err = capsys.readouterr()
        return status, out, err

    return run


@pytest.fixture
def llm_json(tmp_path):
    path = tmp_path / "llm.json"
    path.write_text(json.dumps({
        "format": "lgts.llm/1",
        "domain": "doorkey",
        "source": "the paper's running example (Figure 2)",
        "paths": [[Q0, Q1, Q3, Q4], [Q0, Q2, Q3, Q4], [Q0, Q3, Q4], [Q0, Q2, Q4]],
    }))
    return path


def test_human_output(run_lgts, llm_json):
    status, out, err = run_lgts("simulate", llm_json, "--student", STUDENT)
    assert status == 0, err
    lines = out.splitlines()
    assert lines[0].split() == ["edge", "status", "interactions", "converged", "at"]
    row = {line.split("  ")[0].strip(): line.split() for line in lines[2:9]}
    assert row[f"{Q1} -> {Q3}"][3] == "discarded"
    assert row[f"{Q0} -> {Q3}"][3] == "discarded"
    assert row[f"{Q2} -> {Q3}"][3] == "learned"
    assert f"chain: {Q0} -> {Q2} -> {Q3} -> {Q4}" in out
    assert "converged: yes (goal)" in out
    assert "epsilon-greedy teacher, seed 0" in out


@pytest.mark.parametrize("teacher", ["epsilon-greedy", "ucb", "thompson", "progress"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_json_running_example(run_lgts, llm_json, teacher, seed):
    status, out, err = run_lgts("simulate", llm_json, "--student", STUDENT, "--teacher", teacher,
                            "--seed", seed, "--json")
    assert status == 0, err
    data = json.loads(out)
    assert list(data) == ["approach", "env", "graph", "seed", "converged", "interactions",
                          "success_rate", "spec_success_rate", "chain", "edges"]
    assert data["approach"] == "lgts" and data["env"] == "synthetic"
    assert data["graph"] == str(llm_json) and data["seed"] == seed
    assert data["converged"] is True
    assert data["chain"] == [Q0, Q2, Q3, Q4]
    status_of = {(e["src"], e["dst"]): e["status"] for e in data["edges"]}
    assert status_of[(Q1, Q3)] == "discarded"
    assert status_of[(Q0, Q3)] == "discarded"
    assert data["interactions"] == sum(e["interactions"] for e in data["edges"])
    assert 0.9 <= data["success_rate"] <= 1.0
    learned_at = [e["converged_at"] for e in data["edges"] if e["status"] == "learned"]
    assert max(learned_at) == data["interactions"]


def test_same_seed_same_output(run_lgts, llm_json):
    first = run_lgts("simulate", llm_json, "--student", STUDENT, "--seed", 5, "--json")
    again = run_lgts("simulate", llm_json, "--student", STUDENT, "--seed", 5, "--json")
    other = run_lgts("simulate", llm_json, "--student", STUDENT, "--seed", 6, "--json")
    assert first == again
    assert json.loads(first[1])["interactions"] != json.loads(other[1])["interactions"]


def test_budget_not_converged(run_lgts, llm_json):
    status, out, _ = run_lgts("simulate", llm_json, "--student", STUDENT, "--budget", 40000,
                              "--json")
    assert status == 1
    data = json.loads(out)
    assert data["converged"] is False
    assert data["chain"] == []
    assert data["success_rate"] == 0.0
    assert 40000 <= data["interactions"] < 40100
    assert {e["status"] for e in data["edges"]} <= {"active", "inactive", "learned", "discarded"}
    status, out, _ = run_lgts("simulate", llm_json, "--student", STUDENT, "--budget", 40000)
    assert status == 1 and "converged: no (budget)" in out and "chain: none" in out


def test_output_and_curves_files(run_lgts, llm_json, tmp_path):
    result, curves = tmp_path / "result.json", tmp_path / "curves.json"
    status, out, _ = run_lgts("simulate", llm_json, "--student", STUDENT, "--json",
                          "-o", result, "--curves", curves)
    assert status == 0 and out == ""
    data = json.loads(result.read_text())
    points = json.loads(curves.read_text())
    assert len(points) > 10
    assert set(points[0]) == {"step", "src", "dst", "interactions", "edge_interactions",
                              "success_rate", "average_return", "q"}
    assert points[-1]["interactions"] == data["interactions"]


def test_unknown_teacher(run_lgts, llm_json):
    status, _, err = run_lgts("simulate", llm_json, "--student", STUDENT, "--teacher", "thompsn")
    assert status == 2
    assert "unknown teacher strategy 'thompsn'; did you mean 'thompson'?" in err
    assert "Traceback" not in err


def test_unknown_edge_in_student_file(run_lgts, llm_json, tmp_path):
    student = tmp_path / "student.toml"
    student.write_text('default = 20000\n[edges]\n"Holding(Key_1) -> Unlocked(Dor)" = 5\n')
    status, _, err = run_lgts("simulate", llm_json, "--student", student)
    assert status == 2
    assert f"{student}: unknown edge 'Holding(Key_1) -> Unlocked(Dor)'" in err
    assert "did you mean 'Holding(Key_1) -> Unlocked(Door)'" in err


def test_missing_files(run_lgts, llm_json, tmp_path):
    status, _, err = run_lgts("simulate", tmp_path / "nope.json", "--student", STUDENT)
    assert status == 2 and "nope.json" in err
    status, _, err = run_lgts("simulate", llm_json, "--student", tmp_path / "nope.toml")
    assert status == 2 and "nope.toml" in err


def test_graph_without_paths(run_lgts, tmp_path):
    path = tmp_path / "llm.json"
    path.write_text('{"format": "lgts.llm/1", "paths": []}')
    status, _, err = run_lgts("simulate", path, "--student", STUDENT)
    assert status == 2 and "llm.json" in err


def test_oracle_graph_from_ltlf(run_lgts):
    spec = specs_dir() / "doorkey" / "oracle.ltlf"
    student = specs_dir() / "doorkey" / "student_oracle.toml"
    status, out, err = run_lgts("simulate", spec, "--student", student, "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["approach"] == "agts" and data["converged"] is True
    assert data["chain"] == [Q0, Q2, Q3, Q4]
    status_of = {(e["src"], e["dst"]): e["status"] for e in data["edges"]}
    assert status_of[(Q1, Q3)] == "discarded"
    assert len(status_of) == 5


def test_llm_student_file_does_not_fit_the_oracle_graph(run_lgts):
    spec = specs_dir() / "doorkey" / "oracle.ltlf"
    status, _, err = run_lgts("simulate", spec, "--student", STUDENT)
    assert status == 2
    assert f"unknown edge '{Q0} -> {Q3}'" in err


def test_shipped_running_example(run_lgts):
    graph = specs_dir() / "doorkey" / "llm.json"
    status, out, err = run_lgts("simulate", graph, "--student", STUDENT, "--teacher", "ucb",
                                "--seed", 1)
    assert status == 0, err
    assert f"chain: {Q0} -> {Q2} -> {Q3} -> {Q4}" in out
