"""Jobs without training: run directories as bytes, settings checks, failures, the live view."""

from __future__ import annotations

import io
import json

import pytest

from lgts.errors import InputError
from lgts.experiments.jobs import check_directory, job_state, pack, run_job, unpack
from lgts.experiments.runners import SweepView, job_command
from lgts.experiments.spec import load_sweep
from lgts.io import read_json
from tests.experiments.sweep_helpers import write_sweep


def test_pack_and_unpack(tmp_path):
    src = tmp_path / "src"
    for name, text in {"run.json": "{}", "checkpoint/state.json": "s", "checkpoint/01-v2.zip": "m",
                       "result.json": "r", "stats.json": "x"}.items():
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        (src / name).write_text(text)
    dst = tmp_path / "dst"
    (dst / "checkpoint").mkdir(parents=True)
    (dst / "checkpoint" / "00-v1.zip").write_text("stale")
    unpack(pack(src), dst)
    names = sorted(p.relative_to(dst).as_posix() for p in dst.rglob("*") if p.is_file())
    assert names == ["checkpoint/01-v2.zip", "checkpoint/state.json", "result.json",
                     "run.json", "stats.json"]
    assert job_state(dst) == "done"
    (dst / "stats.json").unlink()
    assert job_state(dst) == "started" and job_state(tmp_path / "none") == "new"


def test_unpack_refuses_paths_outside(tmp_path):
    import tarfile

    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
        info = tarfile.TarInfo("../evil")
        info.size = 1
        tar.addfile(info, io.BytesIO(b"x"))
    with pytest.raises(ValueError, match="unsafe path"):
        unpack(buffer.getvalue(), tmp_path / "d")


def test_a_started_run_must_be_the_same_job(tmp_path):
    job = load_sweep(write_sweep(tmp_path)).jobs()[0]
    directory = tmp_path / "run"
    check_directory(job, directory)  # absent: fine
    directory.mkdir()
    (directory / "junk.txt").write_text("x")
    with pytest.raises(InputError, match="holds something other than a run"):
        check_directory(job, directory)
    (directory / "junk.txt").unlink()
    other = dict(job["config"], budget=99)
    (directory / "run.json").write_text(json.dumps({"format": "lgts.run/1", "config": other,
                                                    "graph": job["graph"]}))
    with pytest.raises(InputError, match=r"started with other settings: budget \(budget: 99 "
                                         r"there, 1536 now\)"):
        check_directory(job, directory)
    (directory / "run.json").write_text(json.dumps({"format": "lgts.run/1",
                                                    "config": job["config"],
                                                    "graph": job["graph"]}))
    check_directory(job, directory)


def test_a_started_baseline_run_is_its_job_with_the_horizon_it_resolved(tmp_path):
    # a new LFS/TSCL run stores full_horizon resolved (the environment's step limit), where
    # the job has None: a rerun of the sweep must see its own job, not other settings
    from lgts.rl.approaches import create_run
    from lgts.rl.rundir import RunConfig

    (job,) = load_sweep(write_sweep(tmp_path, seeds=(0,), approaches=("lfs",))).jobs()
    assert job["config"]["full_horizon"] is None
    directory = tmp_path / "run"
    create_run(directory, RunConfig.from_dict(job["config"]))
    stored = json.loads((directory / "run.json").read_text())["config"]["full_horizon"]
    assert stored == 490  # DoorKey size 7: 10 * 7 * 7
    check_directory(job, directory)
    explicit = dict(job, config=dict(job["config"], full_horizon=77))
    with pytest.raises(InputError, match=r"full_horizon \(full_horizon: 490 there, 77 now\)"):
        check_directory(explicit, directory)


def test_a_failing_job_returns_its_error(tmp_path):
    job = load_sweep(write_sweep(tmp_path, seeds=(0,))).jobs()[0]
    job["config"]["ppo_kwargs"] = {"no_such_keyword": 1}
    outcome = run_job(job, tmp_path / "run")
    assert outcome["status"] == "failed"
    assert "no_such_keyword" in outcome["error"] and "Traceback" in outcome["traceback"]


def test_dry_run_command(tmp_path):
    job = load_sweep(write_sweep(tmp_path, seeds=(3,))).jobs()[0]
    text = job_command(job, "out")
    assert text.startswith("lgts train --env LgTS-DoorKey-v0 --graph ")
    assert "--approach lgts --seed 3 --budget 1536 --env-kwargs size=7" in text
    assert "--ppo n_steps=64 batch_size=64 n_epochs=2" in text
    assert text.endswith("--out out/doorkey7/lgts-llm-seed3")


def test_dry_run_commands_start_the_jobs_they_list(tmp_path, monkeypatch):
    # every setting reaches the command, against the job's own approach's defaults (TSCL's
    # teacher is progress): the run each command starts is the one the sweep would resume
    import shlex

    from lgts.cli import build_parser
    from lgts.cli.train import _create

    extra = """
[overrides.tscl]
teacher = "epsilon-greedy"
tscl_tasks = "appendix"
[overrides.agrs]
shaping = "potential"
shaping_scale = 2.0
observe_monitor = true
full_horizon = 50
eval_deterministic = true
"""
    sweep = load_sweep(write_sweep(tmp_path, seeds=(1,), extra=extra,
                                   approaches=("lgts", "agts", "tscl", "agrs")))
    monkeypatch.chdir(tmp_path)
    commands = {job["config"]["approach"]: job_command(job, "out") for job in sweep.jobs()}
    for flag in ("--teacher epsilon-greedy ", "--tscl-tasks appendix "):
        assert flag in commands["tscl"]
    for flag in ("--full-horizon 50 ", "--shaping potential ", "--shaping-scale 2.0 ",
                 "--deterministic ", "--observe-monitor "):
        assert flag in commands["agrs"]
    assert "--teacher" not in commands["lgts"] + commands["agts"]
    for job in sweep.jobs():
        argv = shlex.split(job_command(job, "out"))
        assert argv[:2] == ["lgts", "train"]
        _create(build_parser().parse_args(argv[1:]))
        check_directory(job, tmp_path / "out" / job["dir"])  # the same settings


def test_live_view_counts_and_estimates():
    stream = io.StringIO()
    view = SweepView(2, file=stream, live=False)
    records = {f"j{i}": {"id": f"j{i}", "status": "queued", "budget": 1000} for i in range(4)}
    records["j0"]["status"] = "done"
    records["j0"]["interactions"] = 500
    view.start(records)
    view.started("j1")
    view.progress("j1", 100)
    view.progress("j1", 300)
    assert view.counts() == {"done": 1, "running": 1, "failed": 0, "queued": 2}
    assert view.interactions() == 800
    assert "at most ~" in view.status_line()  # from the budgets, before any job finished
    view.finished({"id": "j1"}, {"id": "j1", "status": "done", "interactions": 400,
                                 "converged": True, "wall_s": 60.0})
    view.started("j2")
    view.finished({"id": "j2"}, {"id": "j2", "status": "failed", "error": "TypeError: x"})
    assert view.counts() == {"done": 2, "running": 0, "failed": 1, "queued": 1}
    assert view.time_left() == pytest.approx(30.0)  # one queued job of 60 s on 2 workers
    lines = stream.getvalue().splitlines()
    assert lines[0] == "1 of 4 jobs already finished"
    assert lines[1] == "[2/4] done    j1: goal reached, 400 interactions, 1m00s"
    assert lines[2] == "[3/4] FAILED  j2: TypeError: x"
    view.close()
    assert stream.getvalue().splitlines()[-1].startswith(
        "jobs: 2 done, 0 running, 1 failed, 1 queued | 900 interactions | ~30s left")


def test_status_lines_in_a_log():
    stream = io.StringIO()
    view = SweepView(1, file=stream, live=False, every=0.0)
    view.start({"a": {"id": "a", "status": "queued", "budget": 10}})
    view.draw()
    assert stream.getvalue() == "jobs: 0 done, 0 running, 0 failed, 1 queued | 0 interactions " \
                                "| time left: -\n"
    quiet = io.StringIO()
    view = SweepView(1, file=quiet, live=False)
    view.start({"a": {"id": "a", "status": "queued", "budget": 10}})
    view.draw()
    assert quiet.getvalue() == ""


def test_sweep_json_keeps_what_another_run_on_the_folder_wrote(tmp_path):
    # two lgts experiment runs on one folder with other jobs each (--settings a / b):
    # the second must not write back the first one's job as it was when it started
    from lgts.experiments.runners import SWEEP_FILE, _write_sweep

    header = {"settings": {"a": {}, "b": {}}}
    a, b = {"id": "a/lgts-seed0", "status": "running"}, {"id": "b/lgts-seed0", "status": "running"}
    _write_sweep(tmp_path, header, {a["id"]: a}, {})                  # the first starts
    _write_sweep(tmp_path, header, {b["id"]: b}, {a["id"]: a})        # the second starts
    _write_sweep(tmp_path, header, {a["id"]: {**a, "status": "done"}}, {})
    _write_sweep(tmp_path, header, {b["id"]: {**b, "status": "done"}}, {a["id"]: a})
    jobs = {job["id"]: job["status"] for job in read_json(tmp_path / SWEEP_FILE)["jobs"]}
    assert jobs == {a["id"]: "done", b["id"]: "done"}
    (tmp_path / SWEEP_FILE).write_text("{not json")  # unreadable: what it held at the start
    _write_sweep(tmp_path, header, {b["id"]: b}, {a["id"]: {**a, "status": "done"}})
    jobs = {job["id"]: job["status"] for job in read_json(tmp_path / SWEEP_FILE)["jobs"]}
    assert jobs == {b["id"]: "running", a["id"]: "done"}
