"""``lgts evaluate``: the chained success rate of a finished training run.

Loads the policies of the run's chain from ``DIR/policies`` (for a run that spent its
budget, of the trained path its policies do best on), runs them from the start state for
K episodes and writes the success rate into ``DIR/result.json`` (and the details into
``DIR/stats.json``), atomically. With ``--path`` or ``--to`` it evaluates a path of the
run's graph instead, to any node, and writes nothing. torch is imported inside ``_run``.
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
        epilog=("With --path or --to: how often the policies of a path from the start reach "
                "its last node, and how the other episodes failed (edge and outcome); "
                "nothing is written. Exit status: 0 evaluated, 2 bad input (not a finished "
                "run, or no path with a trained policy on every edge)."),
    )
    p.add_argument("directory", metavar="DIR", help="a run directory of lgts train")
    from lgts.cli._common import int_option, seed_option

    p.add_argument("--episodes", type=int_option(1, MAX_EPISODES), default=None, metavar="K",
                   help="episodes to run (default: the run's --eval-episodes, else 100)")
    p.add_argument("--seed", type=seed_option(), default=None, metavar="S",
                   help="evaluation seed (default: the run's, as lgts train used)")
    p.add_argument("--deterministic", action="store_true", default=None,
                   help="take the policies' most likely actions instead of sampling")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--path", metavar="'A -> B -> ...'", default=None,
                       help="evaluate this path of the run's graph (from its start node), "
                            "without writing")
    which.add_argument("--to", metavar="NODE", default=None,
                       help="evaluate the trained path to NODE whose policies did best in "
                            "training, without writing")
    p.add_argument("--json", action="store_true", help="print the evaluation as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.rl.run import evaluate_path, evaluate_run
    from lgts.rl.rundir import EVALUATED_CHAIN_KEY

    settings = {"episodes": args.episodes, "seed": args.seed,
                "deterministic": args.deterministic}
    if args.path is not None or args.to is not None:
        path = None if args.path is None else [node.strip() for node in args.path.split("->")]
        evaluation, chain = evaluate_path(args.directory, path=path, to=args.to, **settings)
        what = "path"
    else:
        evaluation, result = evaluate_run(args.directory, **settings)
        chain = result[EVALUATED_CHAIN_KEY]
        what = "chain" if result.get("converged") else \
            "best trained path (the run spent its budget)"
    if args.json:
        print(json.dumps({**evaluation.to_dict(), "path": chain}, indent=2))
        return 0
    mode = "most likely actions" if evaluation.deterministic else "sampled actions"
    print(f"{what}: {' -> '.join(chain)}")
    reached = f"reached {chain[-1]}" if what == "path" else "success rate"
    print(f"{reached}: {evaluation.success_rate:.3f} ({evaluation.successes}/"
          f"{evaluation.episodes} episodes, {mode}, seed {evaluation.seed})")
    if evaluation.spec_success_rate is not None:
        print(f"spec success rate: {evaluation.spec_success_rate:.3f} "
              f"({evaluation.spec_successes}/{evaluation.episodes} label traces the oracle "
              f"spec accepts)")
    for failure, count in sorted(evaluation.failures.items(), key=lambda kv: -kv[1]):
        print(f"  failed {count}x at {failure}")
    return 0
