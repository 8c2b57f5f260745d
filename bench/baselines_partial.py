"""Evaluate the last checkpoint of a single-policy run that has not finished (yet).

For runs stopped before their budget (``kill -9`` included): opens the run where its
last checkpoint left it, runs the same final evaluation as ``lgts train`` (K episodes of
the goal task from the environment's reset, ``success_rate`` and ``spec_success_rate``)
without writing anything into the run directory, and prints one JSON line with the
checkpoint's interactions, its training goal success over the last window, the
evaluation and the wall-clock the run had spent. The run stays resumable with
``lgts train --resume DIR``.

Usage: ``PYTHONPATH=. .venv/bin/python bench/baselines_partial.py DIR [DIR ...] [--episodes K]``
"""

from __future__ import annotations

import argparse
import json

from lgts.rl.approaches import PolicyRun


def main() -> None:
    """Print one JSON line per run directory."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+")
    parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args()
    for directory in args.dirs:
        run = PolicyRun.open(directory)
        evaluation = run.evaluate(args.episodes)
        print(json.dumps({
            "run": directory, "approach": run.config.approach, "seed": run.config.seed,
            "interactions": run.interactions, "budget": run.config.budget,
            "finished": run.finished, "wall_s": round(run.wall_s, 1),
            "goal_window_success": run.goal_rate(), "goal_window_episodes": len(run.goal_window),
            "success_rate": evaluation.success_rate,
            "spec_success_rate": evaluation.spec_success_rate,
            "eval_episodes": evaluation.episodes, "eval_interactions": evaluation.interactions,
        }), flush=True)


if __name__ == "__main__":
    main()
