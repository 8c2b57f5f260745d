"""Run directories under damage, edits and concurrency: each gives an error naming the file."""

from __future__ import annotations

import io
import json
import os
import tempfile

import pytest

from lgts.errors import InputError, UnknownNameError
from lgts.rl.integrity import LOCK_FILE, DamagedRunFile, acquire, reading, release
from lgts.rl.run import TrainingRun
from lgts.rl.rundir import RunConfig, read_curves, read_run

OUT = "At(OutsideRoom)"
PATHS = [[OUT, "!Holding(Key_1)", "!Unlocked(Door)", "Holding(Key_2)"]]
SMALL = dict(env="LgTS-DoorKey-v0", env_kwargs={"size": 7}, n_envs=2,
             interactions_per_step=64, ppo_kwargs={"n_steps": 32, "batch_size": 64,
                                                   "n_epochs": 1},
             budget=100_000, eval_episodes=2, checkpoint_every=1, threads=1)


@pytest.fixture
def llm_json(tmp_path):
    path = tmp_path / "llm.json"
    path.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": PATHS}))
    return path


@pytest.fixture(scope="module")
def checkpointed(tmp_path_factory):
    """A run stopped after one teacher step (a checkpoint of one trained edge)."""
    base = tmp_path_factory.mktemp("integrity")
    graph = base / "llm.json"
    graph.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": PATHS}))
    run = TrainingRun.create(base / "run", RunConfig(graph=str(graph), **SMALL))
    assert run.run(max_steps=1) is None
    return base / "run"


@pytest.fixture
def run_dir(checkpointed, tmp_path):
    """A fresh copy of the checkpointed run to damage."""
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(checkpointed, copy)
    return copy


@pytest.mark.parametrize("settings,error,message", [
    ({"env": "CartPole-v1"}, UnknownNameError, "unknown LgTS environment 'CartPole-v1'"),
    ({"env_kwargs": {"size": "seven"}}, InputError, "size must be an integer in"),
    ({"env_kwargs": {"size": 7.5}}, InputError, "size must be an integer in"),
    ({"env_kwargs": {"size": 100_000}}, InputError, r"size must be an integer in \[1, 64\]"),
    ({"env_kwargs": {"render_mode": "human"}}, UnknownNameError, "'render_mode'"),
    ({"ppo_kwargs": {"n_epoch": 2}}, UnknownNameError, "did you mean 'n_epochs'"),
    ({"ppo_kwargs": {"n_epochs": 0}}, InputError, "n_epochs must be an integer in"),
    ({"ppo_kwargs": {"learning_rate": -1}}, InputError, "learning_rate must be a finite"),
    ({"ppo_kwargs": {"learning_rate": float("nan")}}, InputError, "got nan"),
    ({"ppo_kwargs": {"gamma": "high"}}, InputError, "gamma must be a finite number"),
    ({"ppo_kwargs": {"normalize_advantage": 1}}, InputError, "must be true or false"),
    ({"ppo_kwargs": {"tensorboard_log": "/tmp/x"}}, UnknownNameError, "'tensorboard_log'"),
    ({"ppo_kwargs": {"policy_kwargs": {"net_arch": [0]}}}, InputError, "layer width"),
    ({"threads": 100_000}, InputError, r"threads must be an integer in \[1, 256\]"),
    ({"n_envs": 10_000}, InputError, "n_envs must be"),
], ids=["cartpole", "size-word", "size-float", "size-huge", "render-mode", "ppo-typo",
        "epochs-0", "lr-negative", "lr-nan", "gamma-type", "bool", "tensorboard", "net-arch",
        "threads", "n-envs"])
def test_bad_settings_are_refused_before_a_folder_exists(llm_json, tmp_path, settings, error,
                                                         message):
    with pytest.raises(error, match=message):
        TrainingRun.create(tmp_path / "run", RunConfig(graph=str(llm_json),
                                                       **{**SMALL, **settings}))
    assert not (tmp_path / "run").exists()


def test_a_size_below_the_minimum_is_refused_before_a_folder_exists(llm_json, tmp_path):
    with pytest.raises(InputError, match="--env-kwargs size=3: size must be at least 7"):
        TrainingRun.create(tmp_path / "run", RunConfig(graph=str(llm_json),
                                                       **{**SMALL, "env_kwargs": {"size": 3}}))
    assert not (tmp_path / "run").exists()


def test_training_writes_nothing_to_the_temporary_directory(checkpointed):
    # checkpointed trained with the SB3 logger replaced; SB3's default makes SB3-* folders
    from stable_baselines3.common.logger import Logger

    run = TrainingRun.open(checkpointed)
    model = run.student.model(next(iter(run.student.learners)))
    assert isinstance(model.logger, Logger) and model.logger.dir is None
    assert model._custom_logger


def test_no_sb3_folder_is_left_behind(llm_json, tmp_path, monkeypatch):
    temp = tmp_path / "temp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    run = TrainingRun.create(tmp_path / "run", RunConfig(graph=str(llm_json), **SMALL))
    run.run(max_steps=2)
    assert [p.name for p in temp.iterdir() if p.name.startswith("SB3-")] == []


def test_a_second_process_cannot_train_a_locked_run(run_dir):
    holder = acquire(run_dir)
    try:
        assert (run_dir / LOCK_FILE).read_text().strip() == str(os.getpid())
        run = TrainingRun.open(run_dir)
        with pytest.raises(InputError, match=rf"{run_dir}: another process \(pid {os.getpid()}\)"
                                             " is using this run directory"):
            run.run(max_steps=1)
    finally:
        release(holder)
    assert not (run_dir / LOCK_FILE).exists()
    TrainingRun.open(run_dir).run(max_steps=1)  # free again; the lock file is removed after
    assert not (run_dir / LOCK_FILE).exists()


def test_a_stale_lock_file_does_not_block(run_dir):
    (run_dir / LOCK_FILE).write_text("12345\n")  # left by a process killed with -9
    TrainingRun.open(run_dir).run(max_steps=1)


def _edit_json(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_run_json_edited_before_resume_is_detected(run_dir):
    _edit_json(run_dir / "run.json", lambda d: d["config"].update(budget=5, seed=3))
    with pytest.raises(InputError, match=r"run.json: differs from the run's checkpoint .* in "
                                         "budget, seed"):
        TrainingRun.open(run_dir)


def test_the_graph_of_run_json_edited_before_resume_is_detected(run_dir):
    _edit_json(run_dir / "run.json", lambda d: d["graph"]["edges"].reverse())
    with pytest.raises(InputError, match="differs from the run's checkpoint .* in graph"):
        TrainingRun.open(run_dir)


def _state(run_dir):
    return json.loads((run_dir / "checkpoint" / "state.json").read_text())


def _edge_file(run_dir, key):
    return run_dir / "checkpoint" / _state(run_dir)["teacher"]["student"]["edges"][0][key]


@pytest.mark.parametrize("key,damage,message", [
    ("envs", b"garbage, not a pickle", "SHA-256 differs from the one the checkpoint recorded"),
    ("model", b"PK\x03\x04 truncated", "SHA-256 differs"),
], ids=["envs-garbage", "model-truncated"])
def test_damaged_checkpoint_files_are_named(run_dir, key, damage, message):
    path = _edge_file(run_dir, key)
    path.write_bytes(damage)
    with pytest.raises(DamagedRunFile, match=rf"^{path}: .*{message}"):
        TrainingRun.open(run_dir)


@pytest.mark.parametrize("key,damage,message", [
    ("envs", b"garbage, not a pickle", "damaged environments"),
    ("model", b"PK\x03\x04 truncated", "damaged or hand-edited model"),
], ids=["envs-garbage", "model-truncated"])
def test_damaged_files_without_digests_are_named_too(run_dir, key, damage, message):
    path = _edge_file(run_dir, key)
    path.write_bytes(damage)

    def drop_digests(state):
        for item in state["teacher"]["student"]["edges"]:
            item.pop("model_sha256"), item.pop("envs_sha256")

    _edit_json(run_dir / "checkpoint" / "state.json", drop_digests)
    with pytest.raises(DamagedRunFile, match=rf"^{path}: {message}"):
        TrainingRun.open(run_dir)


@pytest.mark.parametrize("approach", ["lgts", "lfs"])
def test_a_lost_checkpoint_does_not_start_the_run_over(run_dir, approach):
    state = run_dir / "checkpoint" / "state.json"
    state.unlink()
    _edit_json(run_dir / "run.json", lambda d: d["config"].update(approach=approach))
    curves = (run_dir / "curves.csv").read_bytes()
    from lgts.rl.approaches import open_run

    with pytest.raises(DamagedRunFile, match=rf"^{state}: missing, but the run has made "
                                             r"progress \(curves.csv\)"):
        open_run(run_dir)
    assert (run_dir / "curves.csv").read_bytes() == curves
    (run_dir / "result.json").write_text("{}")  # a finished run: evaluate it instead
    with pytest.raises(DamagedRunFile, match=r"\(curves.csv and result.json\).*; it has "
                                             rf"finished: lgts evaluate {run_dir} evaluates"):
        open_run(run_dir)


def test_a_missing_model_is_named_once(run_dir):
    path = _edge_file(run_dir, "model")
    path.unlink()
    with pytest.raises(DamagedRunFile, match=rf"^{path}: missing") as info:
        TrainingRun.open(run_dir)
    assert ".zip.zip" not in str(info.value)


@pytest.mark.parametrize("name,text,message", [
    ("run.json", "[1, 2]", "not a run file"),
    ("run.json", '{"format": "lgts.run/1", "config": 5}', "'config' must be a table"),
    ("run.json", '{"format": "lgts.run/1", "config": {"env": 5}}', "damaged or hand-edited"),
    ("run.json", "{", "invalid JSON"),
    ("checkpoint/state.json", "{}", "not a checkpoint"),
    ("checkpoint/state.json", '{"format": "lgts.checkpoint/1", "teacher": 7}',
     "damaged or hand-edited checkpoint"),
    ("checkpoint/state.json", "[" * 100_000, "invalid JSON: nested too deeply"),
], ids=["run-list", "run-config", "run-types", "run-syntax", "state-format", "state-teacher",
        "state-deep"])
def test_hand_edited_run_files_are_named(run_dir, name, text, message):
    path = run_dir / name
    path.write_text(text)
    with pytest.raises(InputError, match=rf"{path}.*{message}"):
        TrainingRun.open(run_dir)


def test_an_environment_that_is_no_id_is_named(run_dir):
    path = run_dir / "run.json"
    _edit_json(path, lambda d: d["config"].update(env=5))
    with pytest.raises(InputError, match=rf"^{path}: env must be an environment id, got 5$"):
        read_run(run_dir)


def test_a_malformed_graph_of_run_json_is_named_once(run_dir):
    path = run_dir / "run.json"
    _edit_json(path, lambda d: d.update(graph={"nodes": 5}))
    with pytest.raises(InputError, match=rf"^{path}: key 'graph': not a sub-goal graph: "
                                         "a value of the wrong type") as info:
        read_run(run_dir)
    assert str(info.value).count(str(path)) == 1


def test_a_loader_message_loses_its_object_reprs(tmp_path):
    path = tmp_path / "00-a--b.zip"
    with pytest.raises(DamagedRunFile) as info, reading(path, "policy"):
        raise ValueError(f"Error: the file {io.BytesIO()} wasn't a zip-file")
    assert str(info.value) == (f"{path}: damaged or hand-edited policy (ValueError: Error: "
                               "the file wasn't a zip-file)")


def test_a_file_in_place_of_the_run_directory_is_named(llm_json, tmp_path):
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    with pytest.raises(InputError, match=rf"^{target}: not a directory; choose another run "
                                         "directory$"):
        TrainingRun.create(target, RunConfig(graph=str(llm_json), **SMALL))
    assert target.read_text() == "mine"


def test_run_settings_hand_edited_to_bad_values_are_named(run_dir):
    path = run_dir / "run.json"
    _edit_json(path, lambda d: d["config"]["ppo_kwargs"].update(n_epochs=0))
    with pytest.raises(InputError, match=rf"^{path}: .*n_epochs must be"):
        read_run(run_dir)


@pytest.mark.parametrize("text,message", [
    ("step,interactions\n1,2\n", "missing the column"),
    ("step,interactions,edge,src,dst,edge_interactions,success_rate,average_return,q\n"
     "1,x,e,a,b,1,0.5,0.5,0.1\n", r"curves.csv:2: damaged or hand-edited curves row"),
    ("step,interactions,edge,src,dst,edge_interactions,success_rate,average_return,q\n"
     "1,2,e\n", r"curves.csv:2: too few columns"),
    ("\x00\xff", "not a UTF-8 text file"),
    ("step,interactions,edge,src,dst,edge_interactions,success_rate,average_return,q\n"
     "1,2,e,a,b,1,nan,0.5,0.1\n", r"curves.csv:2: success_rate must be a finite number in "
                                  r"\[0, 1\], got nan"),
    ("step,interactions,edge,src,dst,edge_interactions,success_rate,average_return,q\n"
     "1,2,e,a,b,1,0.5,0.5,inf\n", r"curves.csv:2: q must be a finite number, got inf"),
], ids=["columns", "number", "short-row", "binary", "nan-rate", "inf-q"])
def test_damaged_curves_are_named(run_dir, text, message):
    path = run_dir / "curves.csv"
    if text.startswith("\x00"):
        path.write_bytes(b"\x00\xff")
    else:
        path.write_text(text)
    with pytest.raises(InputError, match=message):
        read_curves(run_dir)


def test_plot_names_a_damaged_checkpoint(run_dir, tmp_path):
    from lgts.rl.plot import plot_curves

    (run_dir / "checkpoint" / "state.json").write_text('{"teacher": {"converged_at": 3}}')
    with pytest.raises(InputError, match="state.json: damaged or hand-edited checkpoint"):
        plot_curves(run_dir, tmp_path / "x.png")
    with pytest.raises(UnknownNameError, match="unknown image format 'xyz'"):
        plot_curves(run_dir, tmp_path / "x.xyz")


@pytest.mark.parametrize("text,message", [
    ("[1]", "not a result"),
    ('{"chain": 5}', "'chain' must be a list of node names, got 5"),
    ('{"chain": [1, 2]}', "'chain' must be a list of node names"),
], ids=["list", "chain-int", "chain-numbers"])
def test_evaluate_names_a_damaged_result(run_dir, text, message):
    from lgts.rl.run import evaluate_run

    path = run_dir / "result.json"
    path.write_text(text)
    with pytest.raises(InputError, match=rf"^{path}: .*{message}"):
        evaluate_run(run_dir, episodes=1)
