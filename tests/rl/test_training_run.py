from __future__ import annotations

import csv
import json

import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.io import read_json
from lgts.rl.evaluate import budget_chain
from lgts.rl.run import TrainingRun, evaluate_run
from lgts.rl.rundir import RunConfig, policy_file, read_curves, read_run

OUT, K2 = "At(OutsideRoom)", "Holding(Key_2)"
#: Two edges the first step always completes (their returns are constant, so the
#: teacher converges on each after two steps), then a real one: pick up Key_2.
PATHS = [[OUT, "!Holding(Key_1)", "!Unlocked(Door)", K2]]
SMALL_PPO = {"n_steps": 32, "batch_size": 64, "n_epochs": 2}
SCHEMA = {"approach", "env", "graph", "seed", "converged", "interactions", "success_rate",
          "spec_success_rate", "chain", "edges", "evaluated_chain"}


@pytest.fixture
def llm_json(tmp_path):
    path = tmp_path / "llm.json"
    path.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": PATHS}))
    return path


def config(llm_json, **kwargs):
    options = dict(env="LgTS-DoorKey-v0", graph=str(llm_json), env_kwargs={"size": 7},
                   n_envs=4, interactions_per_step=128, ppo_kwargs=SMALL_PPO, budget=2500,
                   eval_episodes=5, checkpoint_every=2, threads=1)
    options.update(kwargs)
    return RunConfig(**options)


def test_run_config_round_trip_and_validation(llm_json):
    cfg = config(llm_json)
    assert RunConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    assert cfg.teacher_settings().budget == 2500
    assert cfg.teacher_settings().interactions_per_step == 128
    with pytest.raises(UnknownNameError, match="did you mean 'budget'"):
        RunConfig.from_dict({**cfg.to_dict(), "budgt": 3})
    with pytest.raises(InputError, match="n_envs"):
        config(llm_json, n_envs=0)
    with pytest.raises(InputError, match="eta"):
        config(llm_json, teacher_config={"eta": 2.0})
    with pytest.raises(InputError, match="run setting"):
        config(llm_json, teacher_config={"budget": 3})


def test_a_run_learns_chains_evaluates_and_lays_out_its_directory(llm_json, tmp_path):
    out = tmp_path / "run"
    run = TrainingRun.create(out, config(llm_json, budget=4000))
    data = run.run()
    assert set(data) == SCHEMA
    assert data["approach"] == "lgts" and data["env"] == "LgTS-DoorKey-v0"
    assert data["graph"] == str(llm_json) and data["seed"] == 0
    edges = {(e["src"], e["dst"]): e for e in data["edges"]}
    first, second = (OUT, "!Holding(Key_1)"), ("!Holding(Key_1)", "!Unlocked(Door)")
    assert edges[first]["status"] == edges[second]["status"] == "learned"
    assert edges[first]["converged_at"] == 256  # two steps of 128
    assert data["interactions"] == sum(e["interactions"] for e in data["edges"])
    assert data["interactions"] == run.student.counter.count
    # chaining steps are counted: the third edge's resets run two chained edges
    chain_attempts, _, _ = run.student.chain_stats()[("!Unlocked(Door)", K2)]
    assert chain_attempts > 0
    assert not data["converged"] and data["chain"] == []
    assert edges[("!Unlocked(Door)", K2)]["status"] == "active"
    # every edge of the path has a policy: the run is evaluated on it at the budget
    assert data["evaluated_chain"] == PATHS[0]
    stats = read_json(out / "stats.json")
    evaluation = stats["evaluation"]
    assert evaluation["episodes"] == 5 and data["success_rate"] == evaluation["success_rate"]
    # how every training episode of an edge ended
    for edge in stats["edges"]:
        assert sum(edge["outcomes"].values()) == edge["episodes"] > 0
        assert edge["outcomes"].get("success", 0) == edge["successes"]
        assert set(edge["outcomes"]) <= {"success", "sibling", "avoid", "timeout", "ended",
                                         "chain-failed"}
    assert stats["edges"][0]["outcomes"] == {"success": stats["edges"][0]["episodes"]}
    # the directory
    names = {p.name for p in out.iterdir()}
    assert names == {"run.json", "checkpoint", "curves.csv", "policies", "result.json",
                     "stats.json"}
    assert read_json(out / "result.json") == data
    config_back, graph = read_run(out)
    assert config_back == run.config and graph == run.graph
    for index, edge in enumerate(graph.edges):
        if edge in run.student.learners:
            assert (out / "policies" / policy_file(index, edge)).stat().st_size > 1000
    rows = read_curves(out)
    assert len(rows) == run.teacher.steps
    assert [r["interactions"] for r in rows] == sorted(r["interactions"] for r in rows)
    with (out / "curves.csv").open() as fh:
        header = next(csv.reader(fh))
    assert header[:6] == ["step", "interactions", "edge", "src", "dst", "edge_interactions"]
    state = read_json(out / "checkpoint" / "state.json")
    referenced = run.student.checkpoint_files(state["teacher"]["student"])
    assert {p.name for p in (out / "checkpoint").iterdir()} == referenced | {"state.json"}
    stats = read_json(out / "stats.json")
    assert stats["interactions"] == data["interactions"] and stats["wall_s"] > 0


def test_the_trivial_chain_is_evaluated(llm_json, tmp_path):
    paths = [[OUT, "!Holding(Key_1)", "!Unlocked(Door)"]]
    llm_json.write_text(json.dumps({"paths": paths}))
    out = tmp_path / "run"
    data = TrainingRun.create(out, config(llm_json, eval_episodes=10)).run()
    assert data["converged"] and data["chain"] == paths[0]
    assert data["interactions"] > 4 * 128  # two edges, two steps each, plus chaining
    assert data["success_rate"] == 1.0
    stats = read_json(out / "stats.json")
    assert stats["evaluation"]["episodes"] == 10
    evaluation, result = evaluate_run(out, episodes=7)
    assert evaluation.episodes == 7 and result["success_rate"] == 1.0
    assert read_json(out / "stats.json")["evaluation"]["episodes"] == 7


def test_a_non_empty_directory_is_refused(llm_json, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not empty.*--resume"):
        TrainingRun.create(out, config(llm_json))
    with pytest.raises(InputError, match="not a run directory"):
        TrainingRun.open(out)


def test_resumed_run_ends_exactly_as_an_uninterrupted_one(llm_json, tmp_path):
    whole = TrainingRun.create(tmp_path / "whole", config(llm_json)).run()
    first = TrainingRun.create(tmp_path / "parts", config(llm_json))
    assert first.run(max_steps=5) is None
    interactions = first.teacher.interactions
    resumed = TrainingRun.open(tmp_path / "parts")
    assert resumed.teacher.interactions == interactions == resumed.student.counter.count
    assert resumed.teacher.steps == 5 and resumed.sessions == 2
    assert resumed.run() == whole
    assert (tmp_path / "whole" / "curves.csv").read_text() == \
        (tmp_path / "parts" / "curves.csv").read_text()
    edges = [read_json(tmp_path / name / "stats.json")["edges"] for name in ("whole", "parts")]
    assert edges[0] == edges[1]  # the outcome counts survive the checkpoint
    platforms = [read_json(tmp_path / name / "stats.json")["platforms"]
                 for name in ("whole", "parts")]
    assert platforms[0] == platforms[1] and len(platforms[0]) == 1  # one machine
    assert platforms[0][0]["cpu_capability"]


def test_a_checkpoint_with_a_damaged_platform_list_is_named(llm_json, tmp_path):
    run = TrainingRun.create(tmp_path / "run", config(llm_json))
    run.run(max_steps=1)
    state = tmp_path / "run" / "checkpoint" / "state.json"
    data = json.loads(state.read_text())
    data["platforms"] = "x86"
    state.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"state\.json: 'platforms' must be a list"):
        TrainingRun.open(tmp_path / "run")


def test_the_graph_must_use_the_environments_atoms(tmp_path):
    path = tmp_path / "llm.json"
    path.write_text(json.dumps({"paths": [[OUT, "Holding(Key_9)"]]}))
    with pytest.warns(UserWarning, match="Holding\\(Key_9\\)"):
        TrainingRun.create(tmp_path / "run", config(path))


def test_evaluate_run_needs_a_finished_run_with_a_chain(llm_json, tmp_path):
    out = tmp_path / "run"
    run = TrainingRun.create(out, config(llm_json, budget=300))
    run.run(max_steps=1)
    with pytest.raises(InputError, match="has not finished"):
        evaluate_run(out)
    data = TrainingRun.open(out).run()
    # the last edge was never trained: no policy on the only path, nothing to evaluate
    assert data["edges"][-1]["interactions"] == 0
    assert not data["converged"] and data["success_rate"] == 0.0
    assert data["evaluated_chain"] == [] and read_json(out / "stats.json")["evaluation"] is None
    with pytest.raises(InputError, match="did not reach the goal.*never trained"):
        evaluate_run(out)


def test_a_run_that_did_not_converge_is_evaluated_again_on_the_same_path(llm_json, tmp_path):
    out = tmp_path / "run"
    data = TrainingRun.create(out, config(llm_json, budget=4000)).run()
    assert not data["converged"]
    rates = {}
    for row in read_curves(out):
        rates[(row["src"], row["dst"])] = float(row["success_rate"])
    chain = data["evaluated_chain"]
    assert chain == budget_chain(read_run(out)[1], rates) == PATHS[0]
    first = read_json(out / "stats.json")["evaluation"]
    assert first["episodes"] == 5 and first["success_rate"] == data["success_rate"]
    # evaluated again, the same path and seed give the same success; a run finished
    # before result.json named the path gets it from curves.csv
    result = read_json(out / "result.json")
    del result["evaluated_chain"]
    (out / "result.json").write_text(json.dumps(result))
    evaluation, again = evaluate_run(out)
    assert again["evaluated_chain"] == chain and evaluation.to_dict() == first
    assert read_json(out / "result.json") == data
