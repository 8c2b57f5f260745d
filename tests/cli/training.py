"""What the ``lgts train`` tests share: small run settings and a run killed mid-way."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def small(eval_episodes: int) -> list[str]:
    """Settings of a run small enough for a test (DoorKey of size 7, short rollouts)."""
    return ["--env", "LgTS-DoorKey-v0", "--env-kwargs", "size=7", "--n-envs", "4",
            "--interactions-per-step", "128", "--ppo", "n_steps=32", "batch_size=64",
            "n_epochs=2", "--checkpoint-every", "2", "--eval-episodes", str(eval_episodes),
            "--no-progress"]


def kill_at_first_checkpoint(args: list, out: Path) -> Path:
    """Run ``lgts ARGS... --out OUT`` in a subprocess, SIGKILL it at its first checkpoint.

    Returns the checkpoint's ``state.json``; asserts that the run was killed before it
    wrote its result.
    """
    state = out / "checkpoint" / "state.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-c", "from lgts.cli import run; run()", *map(str, args), "--out",
         str(out)], env=env, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not state.is_file() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert state.is_file(), proc.stderr.read().decode() if proc.poll() is not None else ""
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "result.json").exists()  # it was killed mid-run
    return state
