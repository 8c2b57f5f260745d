"""All six approaches as training runs: run directories, resume, TSCL, one PPO configuration."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.io import read_json
from lgts.resources import specs_dir
from lgts.rl.approaches import PolicyRun, create_run, open_run
from lgts.rl.features import GridCNN
from lgts.rl.run import TrainingRun, evaluate_run
from lgts.rl.rundir import APPROACHES, SINGLE_POLICY_APPROACHES, RunConfig, read_curves
from lgts.rl.student import ppo_settings

SMALL_PPO = {"n_steps": 32, "batch_size": 64, "n_epochs": 2}
SCHEMA = {"approach", "env", "graph", "seed", "converged", "interactions", "success_rate",
          "spec_success_rate", "chain", "edges", "evaluated_chain"}
ORACLE = str(specs_dir() / "doorkey" / "oracle.ltlf")
LLM = str(specs_dir() / "doorkey" / "llm.json")
GRAPH = {"lgts": LLM, "agts": ORACLE, "lfs": ORACLE, "tscl": ORACLE, "agrs": ORACLE,
         "lgrs": LLM}


def config(approach, **kwargs):
    options = dict(env="LgTS-DoorKey-v0", graph=GRAPH[approach], approach=approach,
                   env_kwargs={"size": 7}, n_envs=4, interactions_per_step=128,
                   ppo_kwargs=SMALL_PPO, budget=1000, eval_episodes=3, checkpoint_every=2,
                   threads=1)
    if approach in SINGLE_POLICY_APPROACHES:
        options["full_horizon"] = 60
    options.update(kwargs)
    return RunConfig(**options)


@pytest.mark.parametrize("approach, teacher", [
    ("tscl", "progress"), ("lgts", "epsilon-greedy"), ("agts", "epsilon-greedy"),
    ("lfs", "epsilon-greedy")])
def test_the_default_teacher_is_the_approachs_own(approach, teacher):
    # the same default however the run is made: lgts train, a sweep job or the library
    assert config(approach).teacher == teacher
    assert RunConfig.from_dict(config(approach).to_dict()).teacher == teacher
    assert config(approach, teacher="ucb").teacher == "ucb"


def test_the_approach_names_live_in_one_place():
    assert APPROACHES == ("lgts", "agts", "lfs", "tscl", "agrs", "lgrs")
    with pytest.raises(UnknownNameError, match="did you mean .tscl."):
        RunConfig(**{**config("agrs").to_dict(), "approach": "tcsl"})
    with pytest.raises(UnknownNameError, match="did you mean 'potential'"):
        config("agrs", shaping="potencial")
    with pytest.raises(InputError, match="full_horizon"):
        config("lfs", full_horizon=0)
    with pytest.raises(UnknownNameError, match="did you mean 'appendix'"):
        config("tscl", tscl_tasks="apendix")
    with pytest.raises(InputError, match="a PolicyRun runs"):
        PolicyRun("x", config("lgts"), None)


@pytest.mark.parametrize("approach", APPROACHES)
def test_every_approach_runs_and_resumes_to_the_same_result(approach, tmp_path):
    cfg = config(approach)
    whole = create_run(tmp_path / "whole", cfg)
    data = whole.run()
    assert set(data) == SCHEMA and data["approach"] == approach
    assert data["converged"] is False and data["chain"] == []
    assert data["interactions"] >= 1000
    names = {p.name for p in (tmp_path / "whole").iterdir()}
    assert names == {"run.json", "checkpoint", "curves.csv", "policies", "result.json",
                     "stats.json"}
    stats = read_json(tmp_path / "whole" / "stats.json")
    assert stats["interactions"] == data["interactions"] and stats["wall_s"] > 0
    rows = read_curves(tmp_path / "whole")
    assert rows and rows[-1]["interactions"] == data["interactions"]
    if approach in SINGLE_POLICY_APPROACHES:
        # one pseudo-edge start -> goal; the success rate was measured, not assumed
        assert [(e["src"], e["dst"]) for e in data["edges"]] == \
            [("At(OutsideRoom)", "At(Green_Goal)")]
        assert data["edges"][0]["interactions"] == data["interactions"]
        assert whole.counter.count == data["interactions"]
        evaluation = stats["evaluation"]
        assert evaluation["episodes"] == 3 and evaluation["interactions"] > 0
        assert data["success_rate"] == evaluation["success_rate"]
        assert data["spec_success_rate"] == evaluation["spec_success_rate"]
        assert stats["full_horizon"] == 60
        assert len(list((tmp_path / "whole" / "policies").iterdir())) == 1
    # killed after three steps (its last checkpoint), then reopened
    parts = create_run(tmp_path / "parts", cfg)
    assert parts.run(max_steps=3) is None
    assert not (tmp_path / "parts" / "result.json").exists()
    again = open_run(tmp_path / "parts")
    assert type(again) is type(whole)
    assert again.run() == data
    assert read_json(tmp_path / "parts" / "result.json") == data
    assert (tmp_path / "parts" / "curves.csv").read_text() == \
        (tmp_path / "whole" / "curves.csv").read_text()
    assert read_json(tmp_path / "parts" / "stats.json")["sessions"] == 2


def test_a_single_policy_run_records_each_machine_it_ran_on(tmp_path, monkeypatch):
    import lgts.rl.approaches as approaches
    from lgts.rl.rundir import platform_record

    here = platform_record()
    assert here["cpu_capability"] and here["torch"] and here["machine"]
    run = create_run(tmp_path / "run", config("agrs", budget=1024, checkpoint_every=1))
    run.run(max_steps=1)
    again = open_run(tmp_path / "run")  # the same machine: one record
    assert again.platforms == [here]
    again.run(max_steps=1)
    elsewhere = {**here, "cpu_capability": "AVX512"}
    monkeypatch.setattr(approaches, "add_platform", lambda seen: [*seen, elsewhere])
    open_run(tmp_path / "run").run()
    assert read_json(tmp_path / "run" / "stats.json")["platforms"] == [here, elsewhere]


def test_a_damaged_platform_list_names_the_checkpoint(tmp_path):
    import json

    run = create_run(tmp_path / "run", config("agrs", budget=1024, checkpoint_every=1))
    run.run(max_steps=1)
    state = tmp_path / "run" / "checkpoint" / "state.json"
    data = json.loads(state.read_text())
    data["platforms"] = [3]
    state.write_text(json.dumps(data))
    with pytest.raises(InputError, match=r"state\.json: 'platforms' must be a list"):
        open_run(tmp_path / "run")


def test_a_resumed_run_restores_its_counters(tmp_path):
    cfg = config("agrs", budget=3000, checkpoint_every=3)
    run = create_run(tmp_path / "run", cfg)
    run.run(max_steps=4)  # checkpoints after steps 3 and 4 (the end of the call)
    again = open_run(tmp_path / "run")
    assert again.interactions == run.interactions == again.counter.count == 4 * 128
    assert again.steps == 4 and again.sessions == 2
    assert again.totals == run.totals and list(again.goal_window) == list(run.goal_window)
    assert again.venv.envs[0].counter is again.counter


def test_the_full_horizon_defaults_to_the_environments_limit(tmp_path):
    run = create_run(tmp_path / "run", config("lfs", full_horizon=None))
    assert run.horizon == 490 and run.config.full_horizon == 490
    assert read_json(tmp_path / "run" / "run.json")["config"]["full_horizon"] == 490


def test_tscl_trains_the_task_its_teacher_picks(tmp_path, monkeypatch):
    run = create_run(tmp_path / "run", config("tscl", budget=10_000))
    assert [t.name for t in run.tasks] == [f"{s} -> {d}" for s, d in run.graph.edges]
    script = iter([3, 3, 1, 4, 0, 2])
    picked = []

    def select(active, q, rng):
        index = next(script)
        picked.append(index)
        return active[index]

    monkeypatch.setattr(run.strategy, "select", select)
    for _ in range(2):
        run.step()
    # the first learn call resets every environment: all its episodes play task 3,
    # and the policy sees the task channel (SB3 stores observations channels first)
    # (flattened to one row per step after training)
    buffer = run.model.rollout_buffer.observations
    assert buffer.shape == (32 * 4, 4, 7, 7)
    assert np.unique(buffer[:, 3]).tolist() == [4.0]
    for env in run.venv.envs:
        assert env.next_task == 3 and env.task == 3
    for _ in range(4):
        run.step()
    assert picked == [3, 3, 1, 4, 0, 2]
    assert [row["edge"] for row in run.curve] == [run.tasks[i].name for i in picked]
    # an environment plays the task chosen when its episode started
    assert all(env.next_task == 2 for env in run.venv.envs)
    seen = np.unique(run.model.rollout_buffer.observations[:, 3]).tolist()
    assert set(seen) <= {1.0, 2.0, 3.0, 4.0, 5.0}
    # every episode started from the environment's reset: no chaining, every step counted
    assert run.counter.count == 6 * 128 == sum(run.task_interactions)


def test_a_full_window_of_goal_success_converges(tmp_path):
    # eta = 0: the first step with a full window of goal-task episodes converges
    run = create_run(tmp_path / "run", config("tscl", window=4, teacher_config={"eta": 0.0}))
    run.goal_window.extend([False] * 3)
    run.step()
    if len(run.goal_window) < 4:
        assert not run.finished
        run.goal_window.extend([False] * 4)
        run.step()
    assert run.finished and run.reason == "goal" and run.converged_at == run.interactions
    data = run.finish()
    assert data["converged"] and data["chain"] == ["At(OutsideRoom)", "At(Green_Goal)"]
    assert data["edges"][0]["status"] == "learned"


def test_lgts_evaluate_re_evaluates_a_baseline(tmp_path):
    out = tmp_path / "run"
    data = create_run(out, config("lfs")).run()
    evaluation, result = evaluate_run(out, episodes=4)
    assert evaluation.episodes == 4 and result["interactions"] == data["interactions"]
    assert read_json(out / "stats.json")["evaluation"]["episodes"] == 4


@pytest.mark.parametrize("approach", ["lfs", "lgts"])
def test_evaluate_refuses_a_run_another_process_holds(tmp_path, approach):
    import json

    from lgts.rl.integrity import acquire, release

    out = tmp_path / "run"
    if approach == "lgts":  # one edge the first teacher step learns: a finished chain
        graph = tmp_path / "llm.json"
        graph.write_text(json.dumps({"paths": [["At(OutsideRoom)", "!Holding(Key_1)"]]}))
        TrainingRun.create(out, config("lgts", graph=str(graph))).run()
    else:
        create_run(out, config(approach)).run()
    before = (out / "result.json").read_bytes(), (out / "stats.json").read_bytes()
    holder = acquire(out)  # a resume or another evaluation writing the same files
    try:
        with pytest.raises(InputError, match="another process .* is using this run directory"):
            evaluate_run(out, episodes=2)
        assert ((out / "result.json").read_bytes(), (out / "stats.json").read_bytes()) == before
        evaluation, _ = evaluate_run(out, episodes=2, write=False)  # reading needs no lock
        assert evaluation.episodes == 2
    finally:
        release(holder)
    evaluate_run(out, episodes=2)
    assert read_json(out / "stats.json")["evaluation"]["episodes"] == 2


def ppo_signature(model):
    policy = model.policy
    return {
        "policy": type(policy).__name__,
        "features": type(policy.features_extractor).__name__,
        "normalize_images": policy.normalize_images,
        "net_arch": repr(policy.net_arch),
        "learning_rate": model.learning_rate,
        "n_steps": model.n_steps,
        "batch_size": model.batch_size,
        "n_epochs": model.n_epochs,
        "gamma": model.gamma,
        "gae_lambda": model.gae_lambda,
        "clip_range": model.clip_range(1.0),
        "ent_coef": model.ent_coef,
        "vf_coef": model.vf_coef,
        "max_grad_norm": model.max_grad_norm,
        "normalize_advantage": model.normalize_advantage,
        "optimizer": type(policy.optimizer).__name__,
        "lr_now": policy.optimizer.param_groups[0]["lr"],
    }


def test_the_six_approaches_share_one_ppo_configuration(tmp_path):
    """Fails when an approach builds its PPO model with settings of its own."""
    expected = ppo_settings()
    signatures = {}
    for approach in APPROACHES:
        cfg = config(approach, ppo_kwargs={})
        run = create_run(tmp_path / approach, cfg)
        if isinstance(run, TrainingRun):
            edge = run.graph.edges[0]
            model = run.student.model(edge)
        else:
            model = run.model
        signatures[approach] = ppo_signature(model)
        assert isinstance(model.policy.features_extractor, GridCNN)
    first = signatures["lgts"]
    for approach, signature in signatures.items():
        assert signature == first, approach
    for key in ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda",
                "ent_coef", "vf_coef", "max_grad_norm", "normalize_advantage"):
        assert first[key] == expected[key], key
    assert first["clip_range"] == expected["clip_range"]
    assert first["features"] == "GridCNN" and first["normalize_images"] is False


def test_curves_have_the_shared_columns(tmp_path):
    out = tmp_path / "run"
    create_run(out, config("lgrs")).run()
    with (out / "curves.csv").open() as fh:
        header = next(csv.reader(fh))
    assert header == ["step", "interactions", "edge", "src", "dst", "edge_interactions",
                      "success_rate", "average_return", "q"]


def test_a_training_run_refuses_a_single_policy_approach(tmp_path):
    with pytest.raises(InputError, match="create_run"):
        TrainingRun.create(tmp_path / "run", config("lfs"))


@pytest.mark.parametrize(("approach", "graph", "match"), [
    ("agts", LLM, "reads the oracle graph of an LTLf spec"),
    ("agrs", LLM, "reads the oracle graph of an LTLf spec"),
    ("lgts", ORACLE, "reads an LLM's graph"),
    ("lgrs", ORACLE, "reads an LLM's graph"),
])
def test_a_run_refuses_a_graph_file_of_the_other_kind(tmp_path, approach, graph, match):
    with pytest.raises(InputError, match=match):
        create_run(tmp_path / "run", config(approach, graph=graph))
    assert not (tmp_path / "run").exists()


def test_lfs_reads_either_kind_of_graph_file(tmp_path):
    create_run(tmp_path / "run", config("lfs", graph=LLM))
    assert read_json(tmp_path / "run" / "run.json")["config"]["graph"] == LLM


def test_a_second_process_cannot_train_a_locked_baseline_run(tmp_path):
    from lgts.rl.integrity import LOCK_FILE, acquire, release

    run = create_run(tmp_path / "run", config("lfs"))
    holder = acquire(run.directory)
    try:
        with pytest.raises(InputError, match="another process .* is using this run directory"):
            open_run(run.directory).run(max_steps=1)
    finally:
        release(holder)
    open_run(run.directory).run(max_steps=1)  # free again, and the lock file is gone after
    assert not (run.directory / LOCK_FILE).exists()


@pytest.mark.parametrize("approach", ["tscl", "agts"])
def test_a_run_keeps_its_oracle_spec_when_opened_from_elsewhere(approach, tmp_path,
                                                                  monkeypatch):
    """The spec is read once, when the run is made; a resume from another working
    directory (where the relative graph path does not resolve) still has it."""
    from lgts.loading import parse_spec_file
    from lgts.logic.printer import to_string
    from lgts.rl.run import oracle_spec

    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "oracle.ltlf").write_text(open(ORACLE).read())
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path)
    cfg = config(approach, graph="specs/oracle.ltlf", tscl_tasks="appendix")
    run = create_run(tmp_path / "run", cfg)
    spec = parse_spec_file(ORACLE)
    assert read_json(tmp_path / "run" / "run.json")["oracle"] == to_string(spec)
    tasks = [t.name for t in run.tasks] if approach == "tscl" else None
    run.run(max_steps=2)
    monkeypatch.chdir(tmp_path / "elsewhere")
    assert oracle_spec(cfg) is None  # the graph file does not resolve from here
    assert oracle_spec(cfg, tmp_path / "run") == spec
    again = open_run(tmp_path / "run")
    if approach == "tscl":
        assert [t.name for t in again.tasks] == tasks
        data = again.run()
        assert data["spec_success_rate"] is not None


def test_a_damaged_oracle_record_is_an_error_naming_the_file(tmp_path):
    from lgts.io import write_json
    from lgts.rl.run import oracle_spec

    cfg = config("lfs")
    create_run(tmp_path / "run", cfg)
    path = tmp_path / "run" / "run.json"
    data = read_json(path)
    data["oracle"] = "F ("
    write_json(path, data)
    with pytest.raises(InputError, match="run.json"):
        oracle_spec(cfg, tmp_path / "run")
    data["oracle"] = 3
    write_json(path, data)
    with pytest.raises(InputError, match="must be the text of an LTLf spec"):
        oracle_spec(cfg, tmp_path / "run")
    del data["oracle"]  # a run made before runs recorded the spec: read from the graph
    write_json(path, data)
    assert oracle_spec(cfg, tmp_path / "run") is not None
