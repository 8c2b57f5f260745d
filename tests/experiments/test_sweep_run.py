"""Sweeps end to end: the pool, Ray tasks, and a sweep killed midway and run again.

Every sweep here is the same tiny one (DoorKey size 7, a trivial LLM graph and the
doorkey oracle, two seeds, 1536 interactions), so their result files can be compared.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lgts import cli as lgts_cli
from lgts.experiments.jobs import job_state
from lgts.io import read_json
from tests.experiments.sweep_helpers import write_sweep

IDS = ["doorkey7/lgts-llm-seed0", "doorkey7/lgts-llm-seed1", "doorkey7/agts-oracle-seed0",
       "doorkey7/agts-oracle-seed1"]
ROOT = Path(__file__).resolve().parents[2]


def results(out: Path) -> dict[str, tuple[dict, str]]:
    """Job id -> (result.json, curves.csv) of every job of the sweep in ``out``."""
    return {job: (read_json(out / job / "result.json"), (out / job / "curves.csv").read_text())
            for job in IDS}


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    return write_sweep(tmp_path_factory.mktemp("sweep"))


@pytest.fixture(scope="module")
def pool_sweep(sweep_file):
    """The sweep on a pool of two processes, uninterrupted: the reference."""
    out = sweep_file.parent / "pool"
    assert lgts_cli.main(["experiment", str(sweep_file), "--out", str(out), "--workers", "2",
                          "--no-progress"]) == 0
    return out


def test_pool_sweep(pool_sweep, capsys):
    data = read_json(pool_sweep / "sweep.json")
    assert data["format"] == "lgts.sweep/1" and data["description"] == "tiny"
    assert [j["id"] for j in data["jobs"]] == IDS
    assert all(j["status"] == "done" and j["error"] is None for j in data["jobs"])
    assert data["settings"]["doorkey7"]["oracle_graph"]["goal"]
    res = results(pool_sweep)
    lgts0, agts0 = res[IDS[0]][0], res[IDS[2]][0]
    assert lgts0["converged"] and lgts0["approach"] == "lgts" and lgts0["seed"] == 0
    assert not agts0["converged"] and agts0["interactions"] == 1536
    for job in IDS:
        config = read_json(pool_sweep / job / "run.json")["config"]
        assert config["threads"] is None  # torch's default for a job: one thread
    # a rerun finds every job finished and trains nothing
    before = {job: (pool_sweep / job / "stats.json").stat().st_mtime_ns for job in IDS}
    assert lgts_cli.main(["experiment", str(sweep_file_of(pool_sweep)), "--out",
                          str(pool_sweep), "--no-progress"]) == 0
    assert "4 of 4 jobs already finished" in capsys.readouterr().err
    assert before == {job: (pool_sweep / job / "stats.json").stat().st_mtime_ns for job in IDS}
    # and the report reads it
    assert lgts_cli.main(["report", str(pool_sweep)]) == 0
    table = capsys.readouterr().out
    assert "| agts | 1,536 ± 0 | 0.00 ± 0.00 |" in table


def sweep_file_of(out: Path) -> Path:
    return Path(read_json(out / "sweep.json")["file"])


def test_ray_sweep_gives_the_same_results(sweep_file, pool_sweep, tmp_path, monkeypatch):
    ray = pytest.importorskip("ray", reason="needs ray (the ray extra)")
    pytest.importorskip("tensorboard", reason="needs tensorboard (the tensorboard extra)")
    # Ray runs its workers at niceness 15, which starves them on a busy shared machine
    monkeypatch.setenv("RAY_worker_niceness", "0")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        out, tb = tmp_path / "ray", tmp_path / "tb"
        # five teacher steps per task: the AgTS jobs (12 steps) go back and forth three times
        assert lgts_cli.main(["experiment", str(sweep_file), "--out", str(out), "--ray", "auto",
                              "--ray-steps", "5", "--tensorboard", str(tb),
                              "--no-progress"]) == 0
    finally:
        ray.shutdown()
    assert results(out) == results(pool_sweep)
    # the workers' TensorBoard logs came back with the run directories
    events = list((tb / "doorkey7" / "agts-oracle-seed0").glob("*/events.out.tfevents.*"))
    assert events


def test_killed_sweep_resumes_to_the_same_results(sweep_file, pool_sweep, tmp_path):
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "lgts", "experiment", str(sweep_file), "--out", str(out),
               "--workers", "2", "--no-progress"]
    process = subprocess.Popen(command, cwd=ROOT, start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 300
        agts = [out / job for job in IDS if "agts" in job]
        # kill the sweep and its workers once an AgTS job has written its first checkpoint
        while not any((d / "checkpoint" / "state.json").is_file() for d in agts):
            assert process.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    assert any(job_state(d) != "done" for d in agts)  # killed midway
    assert lgts_cli.main(["experiment", str(sweep_file), "--out", str(out), "--workers", "2",
                          "--no-progress"]) == 0
    assert results(out) == results(pool_sweep)
    sessions = [read_json(d / "stats.json")["sessions"] for d in agts]
    assert max(sessions) == 2  # at least one job was resumed, not started over


def test_a_pool_worker_ends_with_its_driver(tmp_path):
    # the driver starts a "worker" that watches it, prints the worker's pid, and is killed
    # with -9: the worker must not go on (it would write a job's run directory unseen)
    worker = ("import sys, time; from lgts.experiments.runners import watch_parent; "
              "watch_parent(int(sys.argv[1]), interval=0.05); time.sleep(60)")
    driver = ("import os, subprocess, sys, time; "
              f"p = subprocess.Popen([sys.executable, '-c', {worker!r}, str(os.getpid())]); "
              "print(p.pid, flush=True); time.sleep(60)")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    process = subprocess.Popen([sys.executable, "-c", driver], stdout=subprocess.PIPE,
                               text=True, env=env)
    try:
        pid = int(process.stdout.readline())
        time.sleep(0.5)
        os.kill(pid, 0)  # alive while the driver is
        process.kill()
        process.wait()
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                break
            with_zombie = Path(f"/proc/{pid}/stat")
            if with_zombie.exists() and with_zombie.read_text().split()[2] == "Z":
                break
            time.sleep(0.1)
        else:
            os.kill(pid, signal.SIGKILL)
            pytest.fail("the worker outlived its driver by 20 s")
    finally:
        process.kill()
