"""Sweep files and hand-made run directories shared by the experiments tests."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from lgts.resources import specs_dir

OUT = "At(OutsideRoom)"
#: Two edges the first teacher step completes: the LgTS jobs reach the goal at once.
TRIVIAL = [[OUT, "!Holding(Key_1)", "!Unlocked(Door)"]]
TRAIN = """
[train]
n_envs = 2
interactions_per_step = 128
ppo_kwargs = { n_steps = 64, batch_size = 64, n_epochs = 2 }
checkpoint_every = 2
eval_episodes = 5
"""


def write_sweep(folder: Path, *, budget: int = 1536, seeds=(0, 1), approaches=("lgts", "agts"),
                extra: str = "", llm_paths=None) -> Path:
    """A tiny sweep on DoorKey size 7: a trivial LLM graph and the doorkey oracle."""
    folder.mkdir(parents=True, exist_ok=True)
    llm = folder / "llm.json"
    llm.write_text(json.dumps({"format": "lgts.llm/1", "source": "test", "paths": TRIVIAL}))
    oracle = specs_dir() / "doorkey" / "oracle.ltlf"
    paths = llm_paths or ["llm.json"]
    text = f"""
description = "tiny"
budget = {budget}
seeds = {list(seeds)}
approaches = {json.dumps(list(approaches))}
{TRAIN}
{extra}
[[settings]]
name = "doorkey7"
env = "LgTS-DoorKey-v0"
env_kwargs = {{ size = 7 }}
oracle = {json.dumps(str(oracle))}
llm = {json.dumps(paths)}
"""
    path = folder / "tiny.toml"
    path.write_text(text)
    return path


def fake_run(directory: Path, *, approach: str, seed: int, interactions: int, success: float,
             converged: bool, graph: dict, env_kwargs=None, spec=None, curves=(),
             graph_path="llm.json", wall=10.0) -> Path:
    """A finished run directory written by hand (run.json, result.json, curves.csv, stats)."""
    directory.mkdir(parents=True, exist_ok=True)
    config = {"env": "LgTS-DoorKey-v0", "graph": graph_path, "approach": approach,
              "env_kwargs": env_kwargs or {"size": 7}, "seed": seed}
    (directory / "run.json").write_text(json.dumps({"format": "lgts.run/1", "config": config,
                                                    "graph": graph}))
    result = {"approach": approach, "env": "LgTS-DoorKey-v0", "graph": graph_path, "seed": seed,
              "converged": converged, "interactions": interactions, "success_rate": success,
              "chain": [], "edges": []}
    if spec is not None:
        result["spec_success_rate"] = spec
    (directory / "result.json").write_text(json.dumps(result))
    (directory / "stats.json").write_text(json.dumps({"wall_s": wall}))
    with (directory / "curves.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["step", "interactions", "edge", "src", "dst", "edge_interactions",
                         "success_rate", "average_return", "q"])
        for i, (n, src, dst, rate, *task) in enumerate(curves, 1):  # task: a name of its own
            writer.writerow([i, n, task[0] if task else f"{src} -> {dst}", src, dst, n, rate,
                             rate, 0.0])
    return directory
