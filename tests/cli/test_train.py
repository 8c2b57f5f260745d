"""``lgts train`` and ``lgts evaluate`` end to end through the command-line entry point."""

from __future__ import annotations

import json
import shutil

import pytest

from lgts import cli as lgts_cli
from lgts.io import read_json
from lgts.resources import specs_dir
from tests.cli.training import kill_at_first_checkpoint, small

OUT, K2 = "At(OutsideRoom)", "Holding(Key_2)"
#: A first edge that the first step completes (learned after two teacher steps), then
#: a real one (pick up Key_2) whose resets chain through the first.
CHAINED = [[OUT, "!Holding(Key_1)", K2]]
#: Two edges the first step completes: the run reaches the goal in a few steps.
TRIVIAL = [[OUT, "!Holding(Key_1)", "!Unlocked(Door)"]]
SMALL = small(eval_episodes=5)
SCHEMA = {"approach", "env", "graph", "seed", "converged", "interactions", "success_rate",
          "spec_success_rate", "chain", "edges", "evaluated_chain"}


def main(*args):
    return lgts_cli.main([str(a) for a in args])


def write_llm(path, paths):
    path.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": paths}))
    return path


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A converged run of the trivial graph (shared by the evaluate tests)."""
    folder = tmp_path_factory.mktemp("finished")
    graph = write_llm(folder / "llm.json", TRIVIAL)
    assert main("train", *SMALL, "--graph", graph, "--budget", 5000,
                "--out", folder / "run") == 0
    return folder / "run"


def test_smoke_run_on_the_shipped_graph(run_lgts, tmp_path):
    graph = specs_dir() / "doorkey" / "llm.json"
    out = tmp_path / "run"
    status, stdout, err = run_lgts("train", "--env", "LgTS-DoorKey-v0", "--env-kwargs", "size=7",
                                   "--graph", graph, "--budget", 3000, "--out", out,
                                   "--no-progress")
    assert status == 1, err  # a few thousand interactions do not reach the goal
    data = read_json(out / "result.json")
    assert set(data) == SCHEMA
    assert (data["approach"], data["env"], data["graph"], data["seed"]) == (
        "lgts", "LgTS-DoorKey-v0", str(graph), 0)
    assert data["converged"] is False and data["chain"] == [] and data["success_rate"] == 0.0
    assert data["interactions"] == 3 * 1024  # three rollouts of 8 x 128 steps
    assert len(data["edges"]) == 7
    for edge in data["edges"]:
        assert set(edge) == {"src", "dst", "status", "interactions", "converged_at"}
        assert edge["status"] in ("active", "inactive")
    trained = [e for e in data["edges"] if e["interactions"]]
    assert sum(e["interactions"] for e in trained) == data["interactions"]
    assert len(list((out / "policies").glob("*.zip"))) == len(trained)
    assert (out / "curves.csv").read_text().count("\n") == 1 + 3
    assert (out / "checkpoint" / "state.json").is_file()
    assert "converged: no (budget)" in stdout and "interactions: 3,072" in stdout
    assert "success rate: 0 (no agent" in stdout and data["evaluated_chain"] == []
    assert read_json(out / "run.json")["config"]["env_kwargs"] == {"size": 7}


def test_the_oracle_spec_is_agts(run_lgts, tmp_path):
    out = tmp_path / "run"
    status, stdout, err = run_lgts("train", *SMALL, "--graph",
                                   specs_dir() / "doorkey" / "oracle.ltlf", "--budget", 256,
                                   "--out", out, "--json")
    assert status == 1, err
    data = json.loads(stdout)
    assert data == read_json(out / "result.json")
    assert data["approach"] == "agts" and len(data["edges"]) == 5


def test_a_converged_run_prints_its_chain(run_lgts, tmp_path):
    graph = write_llm(tmp_path / "llm.json", TRIVIAL)
    status, stdout, err = run_lgts("train", *SMALL, "--graph", graph, "--out", tmp_path / "run",
                                   "--seed", 3)
    assert status == 0, err
    assert f"chain: {' -> '.join(TRIVIAL[0])}" in stdout
    assert "success rate (chained, 5 episodes): 1.000" in stdout
    assert read_json(tmp_path / "run" / "result.json")["seed"] == 3


def test_same_seed_same_result(run_lgts, tmp_path):
    graph = write_llm(tmp_path / "llm.json", CHAINED)
    for name, seed in (("a", 0), ("b", 0), ("c", 1)):
        status, _, err = run_lgts("train", *SMALL, "--graph", graph, "--budget", 1500,
                                  "--seed", seed, "--out", tmp_path / name)
        assert status == 1, err
    a, b, c = (tmp_path / name for name in "abc")
    assert (a / "result.json").read_text() == (b / "result.json").read_text()
    assert (a / "curves.csv").read_text() == (b / "curves.csv").read_text()
    assert (a / "curves.csv").read_text() != (c / "curves.csv").read_text()


def test_a_killed_run_resumes_where_its_checkpoint_left_it(run_lgts, tmp_path):
    graph = write_llm(tmp_path / "llm.json", CHAINED)
    args = ["train", *SMALL, "--graph", graph, "--budget", 3000]
    status, _, err = run_lgts(*args, "--out", tmp_path / "whole")
    assert status == 1, err

    out = tmp_path / "killed"
    state = kill_at_first_checkpoint(args, out)
    saved = read_json(state)["teacher"]
    assert 0 < saved["interactions"] < 3000

    status, _, err = run_lgts("train", *SMALL, "--graph", graph, "--budget", 3000,
                              "--out", out)
    assert status == 2 and "not empty" in err and "--resume" in err
    status, stdout, err = run_lgts("train", "--resume", out, "--no-progress")
    assert status == 1, err
    result = read_json(out / "result.json")
    assert result == read_json(tmp_path / "whole" / "result.json")
    assert result["interactions"] >= 3000 > saved["interactions"]
    curves = (out / "curves.csv").read_text()
    assert curves == (tmp_path / "whole" / "curves.csv").read_text()
    steps = [int(line.split(",")[0]) for line in curves.splitlines()[1:]]
    assert steps == list(range(1, len(steps) + 1))
    assert read_json(out / "stats.json")["sessions"] == 2


def test_bad_invocations_exit_2(run_lgts, tmp_path):
    graph = specs_dir() / "doorkey" / "llm.json"
    status, _, err = run_lgts("train", "--graph", graph, "--out", tmp_path / "a")
    assert status == 2 and "--env" in err and "required" in err
    status, _, err = run_lgts("train", "--env", "LgTS-DorKey-v0", "--graph", graph,
                              "--out", tmp_path / "b")
    assert status == 2 and "did you mean 'LgTS-DoorKey-v0'" in err
    status, _, err = run_lgts("train", "--env", "LgTS-DoorKey-v0", "--graph", graph,
                              "--env-kwargs", "size", "--out", tmp_path / "c")
    assert status == 2 and "KEY=VALUE" in err
    status, _, err = run_lgts("train", "--resume", tmp_path / "d", "--env", "LgTS-DoorKey-v0")
    assert status == 2 and "do not pass --env" in err
    status, _, err = run_lgts("train", "--resume", tmp_path)
    assert status == 2 and "not a run directory" in err
    status, _, err = run_lgts("train", "--env", "LgTS-DoorKey-v0", "--graph",
                              tmp_path / "missing.json", "--out", tmp_path / "e")
    assert status == 2 and "missing.json" in err
    status, _, err = run_lgts("train", "--env", "LgTS-DoorKey-v0", "--graph", graph,
                              "--ppo", "seed=3", "--out", tmp_path / "f")
    assert status == 2 and "'seed'" in err
    status, _, err = run_lgts("train", "--env", "LgTS-DoorKey-v0", "--graph", graph,
                              "--teacher", "epsilon-greddy", "--out", tmp_path / "g")
    assert status == 2 and "did you mean 'epsilon-greedy'" in err
    assert not any((tmp_path / name).exists() for name in "abcefg")


def test_evaluate_writes_the_success_rate(run_lgts, finished_run):
    result = read_json(finished_run / "result.json")
    assert result["converged"] and result["success_rate"] == 1.0
    status, stdout, err = run_lgts("evaluate", finished_run, "--episodes", 12)
    assert status == 0, err
    assert "success rate: 1.000 (12/12 episodes, sampled actions" in stdout
    assert read_json(finished_run / "stats.json")["evaluation"]["episodes"] == 12
    status, stdout, err = run_lgts("evaluate", finished_run, "--episodes", 3, "--deterministic",
                                   "--json")
    assert status == 0, err
    data = json.loads(stdout)
    assert data["episodes"] == 3 and data["deterministic"] is True
    assert read_json(finished_run / "result.json")["success_rate"] == data["success_rate"]


def test_evaluate_refuses_what_it_cannot_evaluate(run_lgts, tmp_path):
    status, _, err = run_lgts("evaluate", tmp_path)
    assert status == 2 and "not a run directory" in err
    # within 300 interactions the last edge is never trained: no policy on the path
    graph = write_llm(tmp_path / "llm.json", [TRIVIAL[0] + [K2]])
    assert run_lgts("train", *SMALL, "--graph", graph, "--budget", 300,
                    "--out", tmp_path / "run")[0] == 1
    status, _, err = run_lgts("evaluate", tmp_path / "run")
    assert status == 2 and "did not reach the goal" in err and "never trained" in err


def test_a_run_that_spends_its_budget_is_evaluated_on_its_best_trained_path(run_lgts, tmp_path):
    graph = write_llm(tmp_path / "llm.json", CHAINED)
    status, stdout, err = run_lgts("train", *SMALL, "--graph", graph, "--budget", 300,
                                   "--out", tmp_path / "run")
    assert status == 1, err
    data = read_json(tmp_path / "run" / "result.json")
    assert not data["converged"] and data["evaluated_chain"] == CHAINED[0]
    path = " -> ".join(CHAINED[0])
    assert f"success rate at the budget (chained, 5 episodes, on the best trained path {path})" \
        in stdout
    status, stdout, err = run_lgts("evaluate", tmp_path / "run", "--episodes", 5)
    assert status == 0, err
    assert f"best trained path (the run spent its budget): {path}" in stdout
    assert f"success rate: {data['success_rate']:.3f}" in stdout


GROUPS = {
    "graph and environment": ["--env", "--env-kwargs", "--graph", "--domain", "--horizon"],
    "approach": ["--approach", "--full-horizon", "--shaping", "--shaping-scale",
                 "--observe-monitor", "--tscl-tasks"],
    "teacher": ["--teacher", "--teacher-set", "--interactions-per-step", "--window"],
    "PPO": ["--ppo", "--n-envs", "--threads"],
    "evaluation": ["--eval-episodes", "--deterministic"],
    "run and output": ["--seed", "--out", "--budget", "--no-progress", "--checkpoint-every",
                       "--resume", "--tensorboard", "--json"],
}


def test_help_puts_every_option_in_a_group(run_lgts):
    status, stdout, _ = run_lgts("train", "--help")
    assert status == 0
    sections = {}
    for block in stdout.split("\n\n"):
        title, _, body = block.partition(":\n")
        sections[title] = [line.split()[0].rstrip(",") for line in body.splitlines()
                           if line.startswith("  -")]
    assert {title: sections.get(title) for title in GROUPS} == GROUPS
    assert sections["options"] == ["-h", "--debug"]  # argparse's own and lgts' global one


def test_evaluate_a_path_or_the_best_path_to_a_node_writes_nothing(run_lgts, finished_run):
    before = {name: (finished_run / name).read_bytes() for name in ("result.json", "stats.json")}
    first = TRIVIAL[0][:2]
    status, stdout, err = run_lgts("evaluate", finished_run, "--episodes", 4,
                                   "--path", "At(OutsideRoom)->  !Holding(Key_1)")
    assert status == 0, err
    assert f"path: {' -> '.join(first)}" in stdout
    assert f"reached {first[-1]}: 1.000 (4/4 episodes" in stdout
    status, stdout, err = run_lgts("evaluate", finished_run, "--episodes", 3, "--json",
                                   "--to", TRIVIAL[0][-1])
    assert status == 0, err
    data = json.loads(stdout)
    assert data["path"] == TRIVIAL[0] and data["episodes"] == 3 and data["successes"] == 3
    assert data["spec_successes"] is None  # a path is not checked against the task's spec
    assert {name: (finished_run / name).read_bytes() for name in before} == before


@pytest.mark.parametrize(("args", "message"), [
    (["--path", "!Holding(Key_1)"], "a path starts at the graph's start 'At(OutsideRoom)'"),
    (["--path", f"{OUT} -> !Unlocked(Door)"],
     "unknown edge 'At(OutsideRoom) -> !Unlocked(Door)'; did you mean "
     "'At(OutsideRoom) -> !Holding(Key_1)'?"),
    (["--to", "!Holding(Key_2)"], "unknown node '!Holding(Key_2)'; did you mean "
                                  "'!Holding(Key_1)'?"),
    (["--to", OUT, "--path", OUT], "not allowed with argument"),
    (["--to", OUT], "'At(OutsideRoom)' is the start: a path to evaluate has at least one edge"),
], ids=["start", "edge", "node", "both", "no-edge"])
def test_evaluate_path_bad_input(run_lgts, finished_run, args, message):
    status, _, err = run_lgts("evaluate", finished_run, "--episodes", 1, *args)
    assert status == 2
    assert message in err and "Traceback" not in err


def test_evaluate_to_a_node_behind_an_untrained_edge_is_refused(run_lgts, tmp_path):
    graph = write_llm(tmp_path / "llm.json", [TRIVIAL[0] + [K2]])
    assert run_lgts("train", *SMALL, "--graph", graph, "--budget", 300,
                    "--out", tmp_path / "run")[0] == 1
    status, stdout, err = run_lgts("evaluate", tmp_path / "run", "--episodes", 2,
                                   "--to", TRIVIAL[0][-1])
    assert status == 0, err
    assert f"reached {TRIVIAL[0][-1]}: 1.000 (2/2" in stdout
    status, _, err = run_lgts("evaluate", tmp_path / "run", "--to", K2)
    assert status == 2 and f"every path to '{K2}' has an edge that was never trained" in err
    status, _, err = run_lgts("evaluate", tmp_path / "run", "--path", " -> ".join(
        TRIVIAL[0] + [K2]))
    assert status == 2 and "missing policy of !Unlocked(Door) -> Holding(Key_2)" in err


@pytest.mark.parametrize(("args", "message"), [
    (["--to", "!Holdng(Key_1)"], "RUN: --to: unknown node '!Holdng(Key_1)'; did you mean "
                                 "'!Holding(Key_1)'?"),
    (["--path", f"{OUT} -> !Holdin(Key_1)"], "RUN: --path: unknown node '!Holdin(Key_1)'; did "
                                             "you mean '!Holding(Key_1)'?"),
], ids=["to", "path"])
def test_evaluate_a_misspelt_node_names_the_run(run_lgts, finished_run, args, message):
    status, _, err = run_lgts("evaluate", finished_run, "--episodes", 1, *args)
    assert status == 2 and len(err.splitlines()) == 1, err
    assert message.replace("RUN", str(finished_run)) in err


@pytest.mark.parametrize(("file", "change", "message"), [
    ("run.json", lambda r: r["config"].update(env="LgTS-DoorKy-v0"),
     "run.json: env: unknown LgTS environment 'LgTS-DoorKy-v0'; did you mean "
     "'LgTS-DoorKey-v0'?"),
    ("run.json", lambda r: r.pop("graph"), "run.json: no 'graph' (the run's sub-goal graph)"),
    ("result.json", lambda r: r.update(chain=3), "result.json: 'chain' must be a list of node "
                                                  "names, got 3"),
], ids=["env", "no-graph", "chain"])
@pytest.mark.parametrize("to", [False, True], ids=["chain", "to"])
def test_evaluate_a_damaged_run_names_the_file(run_lgts, finished_run, tmp_path, file, change,
                                               message, to):
    run = tmp_path / "run"
    shutil.copytree(finished_run, run)
    data = read_json(run / file)
    change(data)
    (run / file).write_text(json.dumps(data))
    args = ["--to", TRIVIAL[0][-1]] if to else []
    status, _, err = run_lgts("evaluate", run, "--episodes", 1, *args)
    if to and file == "result.json":  # --to reads the curves, not the chain
        assert status == 0, err
        return
    assert status == 2 and len(err.splitlines()) == 1 and "unexpected" not in err, err
    assert f"{run / message}" in err


def test_evaluate_writes_nothing_when_stats_json_is_damaged(run_lgts, finished_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(finished_run, run)
    (run / "stats.json").write_text('{"wall_s": 1')
    before = (run / "result.json").read_bytes()
    status, _, err = run_lgts("evaluate", run, "--episodes", 1)
    assert status == 2 and f"{run / 'stats.json'}:1:" in err, err
    assert (run / "result.json").read_bytes() == before
