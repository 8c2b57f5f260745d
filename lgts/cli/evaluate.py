"""``lgts evaluate``: the chained success rate of a finished training run.

Loads the policies of the run's chain from ``DIR/policies`` (for a run that spent its
budget, of the trained path its policies do best on), runs them from the start state for
K episodes and writes the success rate into ``DIR/result.json`` (and the details into
``DIR/stats.json``), atomically. torch is imported inside ``_run``.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

#: The most evaluation episodes (``--episodes``).
MAX_EPISODES = 1_000_000


def register(sub: Any) -> None:
    """Add the ``evaluate`` sub-command."""
    p = sub.add_parser(
        "evaluate",
        help="evaluate the chained policies of a finished training run",
        description=(
            "Run the learned policies of DIR's chain from the environment's start state "
            "for K episodes; store the fraction that reaches the goal as success_rate "
            "in DIR/result.json. A run that spent its budget without reaching the goal is "
            "evaluated on the start-to-goal path whose edges all have a trained policy "
            "and whose product of their last training success rates is highest."
        ),
        epilog=("Exit status: 0 evaluated, 2 bad input (not a finished run, or no path with "
                "a trained policy on every edge)."),
    )
    p.add_argument("directory", metavar="DIR", help="a run directory of lgts train")
    from lgts.cli._common import int_option, seed_option

    p.add_argument("--episodes", type=int_option(1, MAX_EPISODES), default=None, metavar="K",
                   help="episodes to run (default: the run's --eval-episodes, else 100)")
    p.add_argument("--seed", type=seed_option(), default=None, metavar="S",
                   help="evaluation seed (default: the run's, as lgts train used)")
    p.add_argument("--deterministic", action="store_true", default=None,
                   help="take the policies' most likely actions instead of sampling")
    p.add_argument("--json", action="store_true", help="print the evaluation as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.rl.run import evaluate_run
    from lgts.rl.rundir import EVALUATED_CHAIN_KEY

    evaluation, result = evaluate_run(args.directory, episodes=args.episodes, seed=args.seed,
                                      deterministic=args.deterministic)
    if args.json:
        print(json.dumps(evaluation.to_dict(), indent=2))
        return 0
    mode = "most likely actions" if evaluation.deterministic else "sampled actions"
    what = "chain" if result.get("converged") else "best trained path (the run spent its budget)"
    print(f"{what}: {' -> '.join(result[EVALUATED_CHAIN_KEY])}")
    print(f"success rate: {evaluation.success_rate:.3f} ({evaluation.successes}/"
          f"{evaluation.episodes} episodes, {mode}, seed {evaluation.seed})")
    if evaluation.spec_success_rate is not None:
        print(f"spec success rate: {evaluation.spec_success_rate:.3f} "
              f"({evaluation.spec_successes}/{evaluation.episodes} label traces the oracle "
              f"spec accepts)")
    for failure, count in sorted(evaluation.failures.items(), key=lambda kv: -kv[1]):
        print(f"  failed {count}x at {failure}")
    return 0
