"""``lgts train``: learn the edges of a sub-goal graph with the teacher and PPO.

LgTS when the graph is an llm.json proposal, AgTS when it is an LTLf spec (its oracle
graph). The run directory layout, checkpoints and resume are described in
:mod:`lgts.rl.run`. torch and stable-baselines3 are imported inside ``_run``.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

#: Run settings that ``--resume`` takes from ``run.json`` (flag -> attribute).
_RUN_FLAGS = {
    "--env": "env", "--env-kwargs": "env_kwargs", "--graph": "graph", "--domain": "domain",
    "--approach": "approach", "--teacher": "teacher", "--budget": "budget", "--seed": "seed",
    "--interactions-per-step": "interactions_per_step", "--horizon": "horizon",
    "--n-envs": "n_envs", "--window": "window", "--ppo": "ppo", "--eval-episodes":
    "eval_episodes", "--deterministic": "deterministic", "--checkpoint-every":
    "checkpoint_every", "--threads": "threads", "--teacher-set": "teacher_set",
}


def register(sub: Any) -> None:
    """Add the ``train`` sub-command."""
    from lgts.curriculum.config import DEFAULT_BUDGET
    from lgts.rl.names import APPROACHES

    p = sub.add_parser(
        "train",
        help="learn the edges of a sub-goal graph with the teacher and a PPO student",
        description=(
            "Run the teacher-student curriculum (Algorithm 1) with one PPO policy per edge "
            "of GRAPH on the labelled environment ENV_ID, checkpointing to the run "
            "directory; at the end, evaluate the chained policies from the start state."
        ),
        epilog="Exit status: 0 the goal was reached, 1 it was not (budget spent or no task "
               "left), 2 bad input (a non-empty run directory without --resume, too), "
               "130 interrupted (continue with --resume DIR).",
    )
    p.add_argument("--env", metavar="ENV_ID", default=None,
                   help="the environment, e.g. LgTS-DoorKey-v0")
    p.add_argument("--env-kwargs", metavar="KEY=VALUE", nargs="+", action="extend",
                   default=None, help="environment keywords, e.g. size=7 (values read as "
                                      "JSON when they parse, else as strings)")
    p.add_argument("--graph", metavar="llm.json|SPEC.ltlf", default=None,
                   help="an LLM proposal (LgTS) or an LTLf spec (AgTS: its oracle graph)")
    p.add_argument("--domain", metavar="DOMAIN", default=None,
                   help="the domain used to read GRAPH (default: the llm.json's 'domain' "
                        "key, or the domain.toml next to the spec)")
    p.add_argument("--approach", choices=APPROACHES, default=None,
                   help="recorded in the result (default: lgts for an llm.json, agts for "
                        "a spec)")
    p.add_argument("--teacher", metavar="NAME", default=None,
                   help="epsilon-greedy (default, the paper's), ucb, thompson or progress")
    p.add_argument("--teacher-set", metavar="KEY=VALUE", nargs="+", action="extend",
                   default=None,
                   help="teacher settings: epsilon, alpha, eta, mu, convergence (paper or "
                        "robust), q_init (zero, max or a number), ...")
    p.add_argument("--budget", type=int, default=None, metavar="N",
                   help=f"stop after N interactions (default {DEFAULT_BUDGET:,})")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="the run's seed (0)")
    p.add_argument("--interactions-per-step", type=int, default=None, metavar="X",
                   help="interactions the teacher asks for per step (1000); PPO spends "
                        "whole rollouts of n_steps x n_envs (1024) plus the chained steps")
    p.add_argument("--horizon", type=int, default=None, metavar="T",
                   help="step limit of an edge episode (100)")
    p.add_argument("--n-envs", type=int, default=None, metavar="N",
                   help="environment copies per edge (8)")
    p.add_argument("--window", type=int, default=None, metavar="N",
                   help="episodes of an edge's success-rate estimate (100)")
    p.add_argument("--ppo", metavar="KEY=VALUE", nargs="+", action="extend", default=None,
                   help="PPO overrides, e.g. n_epochs=10 learning_rate=3e-4")
    p.add_argument("--eval-episodes", type=int, default=None, metavar="K",
                   help="episodes of the final chained evaluation (100; 0: none)")
    p.add_argument("--deterministic", action="store_true", default=None,
                   help="evaluate with the policies' most likely actions")
    p.add_argument("--checkpoint-every", type=int, default=None, metavar="N",
                   help="teacher steps between checkpoints (10)")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="torch threads (default 1)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="the run directory (default runs/APPROACH-ENV-seedS)")
    p.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the run in DIR with its own settings")
    p.add_argument("--tensorboard", metavar="DIR", default=None,
                   help="log each edge's PPO training with stable-baselines3's TensorBoard "
                        "logger to DIR/RUN/NN-SRC--DST (RUN: the run directory's name)")
    p.add_argument("--no-progress", action="store_true", help="draw no progress bar")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.errors import InputError

    if args.resume is not None:
        given = [flag for flag, name in _RUN_FLAGS.items() if getattr(args, name) is not None]
        if args.out is not None:
            given.append("--out")
        if given:
            raise InputError(f"--resume continues with the settings in {args.resume}/run.json; "
                             f"do not pass {', '.join(given)}")
        directory = Path(args.resume)
        from lgts.rl.run import TrainingRun

        run = TrainingRun.open(directory, tensorboard=_tensorboard(args, directory))
    else:
        run, directory = _create(args)
    try:
        data = run.run(progress=not args.no_progress and sys.stderr.isatty())
    except KeyboardInterrupt:
        print(f"lgts train: continue the run with: lgts train --resume {directory}",
              file=sys.stderr)
        raise
    assert data is not None
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        print(format_run(data, run, directory))
    return 0 if data["converged"] else 1


def _create(args: argparse.Namespace) -> tuple[Any, Path]:
    from lgts.cli._common import warn_graph
    from lgts.errors import InputError
    from lgts.rl.rundir import DEFAULT_BUDGET, RunConfig, load_graph

    missing = [flag for flag, value in (("--env", args.env), ("--graph", args.graph))
               if value is None]
    if missing:
        raise InputError(f"{' and '.join(missing)} required (or --resume DIR)")
    import lgts.envs

    lgts.envs.make(args.env).close()  # an unknown id fails here, with did-you-mean
    graph, approach = load_graph(args.graph, args.domain)
    warn_graph(graph)
    approach = args.approach or approach
    settings: dict[str, Any] = {
        "env": args.env, "graph": args.graph, "approach": approach, "domain": args.domain,
        "env_kwargs": parse_pairs(args.env_kwargs, "--env-kwargs"),
        "ppo_kwargs": parse_pairs(args.ppo, "--ppo"),
        "teacher_config": parse_pairs(args.teacher_set, "--teacher-set"),
        "budget": DEFAULT_BUDGET if args.budget is None else args.budget,
        "eval_deterministic": bool(args.deterministic),
    }
    for name in ("teacher", "seed", "interactions_per_step", "horizon", "n_envs", "window",
                 "eval_episodes", "checkpoint_every", "threads"):
        value = getattr(args, name)
        if value is not None:
            settings[name] = value
    config = RunConfig(**settings)
    directory = Path(args.out) if args.out else Path("runs") / default_run_name(config)
    from lgts.rl.run import TrainingRun

    return TrainingRun.create(directory, config, graph,
                              tensorboard=_tensorboard(args, directory)), directory


def _tensorboard(args: argparse.Namespace, directory: Path) -> Path | None:
    if args.tensorboard is None:
        return None
    return Path(args.tensorboard) / (directory.resolve().name or "run")


def default_run_name(config: Any) -> str:
    """``APPROACH-ENV-seedS`` with the env id made file-safe.

    Examples:
        >>> from lgts.rl.rundir import RunConfig
        >>> default_run_name(RunConfig(env="LgTS-DoorKey-v0", graph="x.json", seed=3))
        'lgts-LgTS-DoorKey-v0-seed3'
    """
    env = re.sub(r"[^A-Za-z0-9_.-]+", "_", config.env)
    return f"{config.approach}-{env}-seed{config.seed}"


def parse_pairs(items: list[str] | None, flag: str) -> dict[str, Any]:
    """``KEY=VALUE`` strings as a dict; values are JSON when they parse, else strings.

    Raises:
        InputError: an item without ``=`` or with an empty key.

    Examples:
        >>> parse_pairs(["size=7", "name=a b", "flag=true"], "--env-kwargs")
        {'size': 7, 'name': 'a b', 'flag': True}
    """
    from lgts.errors import InputError

    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise InputError(f"{flag}: expected KEY=VALUE with KEY a Python name, got {item!r}")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        out[key] = value
    return out


def format_run(data: dict[str, Any], run: Any, directory: Path) -> str:
    """The human-readable summary: the edge table, the chain, totals, where things are."""
    from lgts.cli.simulate import format_result

    teacher = run.teacher
    text = format_result(data, teacher=teacher.strategy.name, steps=teacher.steps,
                         reason=teacher.reason or "running")
    lines = text.splitlines()[:-1]
    k = run.config.eval_episodes
    if data["converged"] and k:
        lines.append(f"success rate (chained, {k} episodes): {data['success_rate']:.3f}")
        if data.get("spec_success_rate") is not None:
            lines.append(f"spec success rate (oracle accepts the trace): "
                         f"{data['spec_success_rate']:.3f}")
    elif data["converged"]:
        lines.append(f"success rate (chained estimate): {data['success_rate']:.3f}")
    lines.append(f"wall-clock time: {run.wall_s:,.0f} s")
    lines.append(f"run directory: {directory}")
    return "\n".join(lines)
