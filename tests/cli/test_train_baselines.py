"""``lgts train --approach lfs|tscl|agrs|lgrs`` end to end through the command line."""

from __future__ import annotations

import pytest

from lgts.io import read_json
from lgts.resources import specs_dir
from tests.cli.training import kill_at_first_checkpoint, small

ORACLE = specs_dir() / "doorkey" / "oracle.ltlf"
LLM = specs_dir() / "doorkey" / "llm.json"
SMALL = [*small(eval_episodes=3), "--full-horizon", "60"]


@pytest.mark.parametrize(("approach", "graph", "extra"), [
    ("lfs", ORACLE, []),
    ("agrs", ORACLE, ["--shaping", "potential", "--observe-monitor"]),
    ("lgrs", LLM, []),
    ("tscl", ORACLE, ["--tscl-tasks", "appendix"]),
], ids=["lfs", "agrs", "lgrs", "tscl"])
def test_a_baseline_runs_from_the_command_line(run_lgts, tmp_path, approach, graph, extra):
    out = tmp_path / "run"
    status, stdout, err = run_lgts("train", "--approach", approach, *SMALL, *extra,
                                   "--graph", graph, "--budget", 600, "--out", out)
    assert status == 1, err  # a few hundred interactions do not converge
    data = read_json(out / "result.json")
    assert data["approach"] == approach and data["interactions"] == 640
    assert f"approach: {approach} (one policy; T_full = 60)" in stdout
    assert "success rate (3 episodes from reset)" in stdout
    config = read_json(out / "run.json")["config"]
    assert config["approach"] == approach
    if approach == "tscl":
        assert config["teacher"] == "progress" and config["tscl_tasks"] == "appendix"
        tasks = read_json(out / "stats.json")["tasks"]
        assert [t["task"] for t in tasks] == ["Holding(Key_1)", "Holding(Key_2)",
                                              "Unlocked(Door)", "target"]
    if approach == "agrs":
        assert config["shaping"] == "potential" and config["observe_monitor"] is True


def test_a_killed_baseline_resumes_to_the_same_result(run_lgts, tmp_path):
    args = ["train", "--approach", "agrs", *SMALL, "--graph", ORACLE, "--budget", 2500]
    status, _, err = run_lgts(*args, "--out", tmp_path / "whole")
    assert status == 1, err
    out = tmp_path / "killed"
    state = kill_at_first_checkpoint(args, out)
    saved = read_json(state)
    assert 0 < saved["interactions"] < 2500
    status, _, err = run_lgts("train", "--resume", out, "--no-progress")
    assert status == 1, err
    assert read_json(out / "result.json") == read_json(tmp_path / "whole" / "result.json")
    assert (out / "curves.csv").read_text() == (tmp_path / "whole" / "curves.csv").read_text()
    assert read_json(out / "stats.json")["sessions"] == 2


def test_the_wrong_graph_or_flag_exits_2(run_lgts, tmp_path):
    base = ["train", "--env", "LgTS-DoorKey-v0", "--no-progress"]
    status, _, err = run_lgts(*base, "--approach", "agrs", "--graph", LLM, "--out", tmp_path / "a")
    assert status == 2 and "oracle graph of an LTLf spec" in err and "lgrs" in err
    status, _, err = run_lgts(*base, "--approach", "tscl", "--graph", LLM, "--out", tmp_path / "b")
    assert status == 2 and "oracle graph" in err
    status, _, err = run_lgts(*base, "--approach", "lgrs", "--graph", ORACLE,
                              "--out", tmp_path / "c")
    assert status == 2 and "an llm.json" in err and "agrs" in err
    status, _, err = run_lgts(*base, "--approach", "lfs", "--graph", ORACLE, "--shaping",
                              "potential", "--out", tmp_path / "d")
    assert status == 2 and "--shaping applies to --approach agrs, lgrs" in err
    status, _, err = run_lgts(*base, "--approach", "agts", "--graph", ORACLE, "--tscl-tasks",
                              "edges", "--out", tmp_path / "e")
    assert status == 2 and "--tscl-tasks applies to --approach tscl" in err
    status, _, err = run_lgts("train", "--resume", tmp_path / "f", "--shaping", "potential")
    assert status == 2 and "do not pass --shaping" in err
    # the teacher's two approaches name their graph's kind: AgTS on an llm.json is LgTS
    status, _, err = run_lgts(*base, "--approach", "agts", "--graph", LLM, "--out", tmp_path / "g")
    assert status == 2 and "--approach agts reads the oracle graph" in err and "lgts" in err
    status, _, err = run_lgts(*base, "--approach", "lgts", "--graph", ORACLE,
                              "--out", tmp_path / "h")
    assert status == 2 and "--approach lgts reads an LLM's graph" in err and "agts" in err
    assert "Traceback" not in err
    assert not any((tmp_path / name).exists() for name in "abcdegh")
