"""``lgts train``: learn the edges of a sub-goal graph with the teacher and PPO, or a baseline.

LgTS when the graph is an llm.json proposal, AgTS when it is an LTLf spec (its oracle
graph); ``--approach lfs|tscl|agrs|lgrs`` runs the paper's single-policy baselines
(:mod:`lgts.rl.approaches`) on the same graph. The run directory layout, checkpoints
and resume are described in :mod:`lgts.rl.run`. torch and stable-baselines3 are
imported inside ``_run``.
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
    "--full-horizon": "full_horizon", "--shaping": "shaping", "--shaping-scale":
    "shaping_scale", "--observe-monitor": "observe_monitor", "--tscl-tasks": "tscl_tasks",
}


def register(sub: Any) -> None:
    """Add the ``train`` sub-command."""
    from lgts.curriculum.config import DEFAULT_BUDGET
    from lgts.names import SHAPING_NAMES, TSCL_TASK_SETS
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
    p.defaults_from = "lgts.rl.rundir:RunConfig"  # --help shows the settings' defaults
    from lgts.cli._common import add_run_options, add_teacher_options, seed_option

    g = p.add_argument_group("graph and environment")
    g.add_argument("--env", metavar="ENV_ID", default=None,
                   help="the environment, e.g. LgTS-DoorKey-v0")
    g.add_argument("--env-kwargs", metavar="KEY=VALUE", nargs="+", action="extend",
                   default=None, help="environment keywords, e.g. size=7 (values read as "
                                      "JSON when they parse, else as strings)")
    g.add_argument("--graph", metavar="llm.json|SPEC.ltlf", default=None,
                   help="an LLM proposal (LgTS) or an LTLf spec (AgTS: its oracle graph)")
    g.add_argument("--domain", metavar="DOMAIN", default=None,
                   help="the domain used to read GRAPH (default: the llm.json's 'domain' "
                        "key, or the domain.toml next to the spec)")
    g.add_argument("--horizon", type=int, default=None, metavar="T",
                   help="step limit of an edge episode")

    g = p.add_argument_group("approach")
    g.add_argument("--approach", choices=APPROACHES, default=None,
                   help="lgts or agts: the teacher over GRAPH's edges (default: lgts for an "
                        "llm.json, agts for a spec); the baselines, one policy for the whole "
                        "task: lfs (from scratch), tscl (teacher-student curriculum over the "
                        "oracle graph's edges), agrs / lgrs (reward shaping from the oracle "
                        "graph of a spec / the LLM graph of an llm.json)")
    g.add_argument("--full-horizon", type=int, default=None, metavar="T",
                   help="baselines: T_full, the step limit of a whole-task episode and the T "
                        "of its reward 1 - 0.9 t/T (default: the environment's own limit)")
    g.add_argument("--shaping", choices=SHAPING_NAMES, default=None,
                   help="agrs/lgrs: first-visit rewards growing as the graph distance to the "
                        "goal shrinks (default), or potential-based gamma*phi(q')-phi(q)")
    g.add_argument("--shaping-scale", type=float, default=None, metavar="R",
                   help="agrs/lgrs: the shaping reward of entering the goal (1.0)")
    g.add_argument("--observe-monitor", action="store_true", default=None,
                   help="lfs/agrs/lgrs: show the graph automaton's state to the policy as an "
                        "extra observation channel")
    g.add_argument("--tscl-tasks", choices=TSCL_TASK_SETS, default=None,
                   help="tscl: every edge of the oracle graph (default), or the appendix's "
                        "tasks (each sub-goal, then the target task)")

    g = p.add_argument_group("teacher")
    add_teacher_options(g, default=None, note=" (the default of tscl)")
    g.add_argument("--interactions-per-step", type=int, default=None, metavar="X",
                   help="interactions the teacher asks for per step; PPO spends "
                        "whole rollouts of n_steps x n_envs (1024) plus the chained steps")
    g.add_argument("--window", type=int, default=None, metavar="N",
                   help="episodes of an edge's success-rate estimate")

    g = p.add_argument_group("PPO")
    g.add_argument("--ppo", metavar="KEY=VALUE", nargs="+", action="extend", default=None,
                   help="PPO overrides, e.g. n_epochs=10 learning_rate=3e-4")
    g.add_argument("--n-envs", type=int, default=None, metavar="N",
                   help="environment copies per edge")
    g.add_argument("--threads", type=int, default=None, metavar="N",
                   help="torch threads (default 1)")

    g = p.add_argument_group("evaluation")
    g.add_argument("--eval-episodes", type=int, default=None, metavar="K",
                   help="episodes of the final chained evaluation (0: none)")
    g.add_argument("--deterministic", action="store_true", default=None,
                   help="evaluate with the policies' most likely actions")

    g = p.add_argument_group("run and output")
    g.add_argument("--seed", type=seed_option(), default=None, metavar="S",
                   help="the run's seed")
    add_run_options(g, out="the run directory (default runs/APPROACH-ENV-seedS)",
                    budget=f"stop after N interactions (default {DEFAULT_BUDGET:,})",
                    progress="draw no progress bar")
    g.add_argument("--checkpoint-every", type=int, default=None, metavar="N",
                   help="teacher steps between checkpoints")
    g.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the run in DIR with its own settings")
    g.add_argument("--tensorboard", metavar="DIR", default=None,
                   help="log each edge's PPO training with stable-baselines3's TensorBoard "
                        "logger to DIR/RUN/NN-SRC--DST (RUN: the run directory's name)")
    g.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.cli._common import continue_hint, refuse_on_resume

    if args.resume is not None:
        refuse_on_resume(args, _RUN_FLAGS, "run.json", (("--out", args.out),))
        directory = Path(args.resume)
        from lgts.rl.approaches import open_run

        run = open_run(directory, tensorboard=_tensorboard(args, directory))
    else:
        run, directory = _create(args)
    with continue_hint(f"lgts train: continue the run with: lgts train --resume {directory}"):
        data = run.run(progress=not args.no_progress and sys.stderr.isatty())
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
    from lgts.rl.validate import check_env

    check_env(args.env, {})  # not an LgTS domain: fails here, with did-you-mean
    graph, kind = load_graph(args.graph, args.domain)
    warn_graph(graph)
    approach = args.approach or kind
    check_approach(args, approach, kind)
    settings: dict[str, Any] = {
        "env": args.env, "graph": args.graph, "approach": approach, "domain": args.domain,
        "env_kwargs": parse_pairs(args.env_kwargs, "--env-kwargs"),
        "ppo_kwargs": parse_pairs(args.ppo, "--ppo"),
        "teacher_config": parse_pairs(args.teacher_set, "--teacher-set"),
        "budget": DEFAULT_BUDGET if args.budget is None else args.budget,
        "eval_deterministic": bool(args.deterministic),
    }
    for name in ("teacher", "seed", "interactions_per_step", "horizon", "n_envs", "window",
                 "eval_episodes", "checkpoint_every", "threads", "full_horizon", "shaping",
                 "shaping_scale", "observe_monitor", "tscl_tasks"):
        value = getattr(args, name)
        if value is not None:
            settings[name] = value
    config = RunConfig(**settings)
    directory = Path(args.out) if args.out else Path("runs") / default_run_name(config)
    from lgts.rl.approaches import create_run

    return create_run(directory, config, graph,
                      tensorboard=_tensorboard(args, directory)), directory


def _tensorboard(args: argparse.Namespace, directory: Path) -> Path | None:
    if args.tensorboard is None:
        return None
    return Path(args.tensorboard) / (directory.resolve().name or "run")


#: Flags that only some approaches read: flag -> (attribute, approaches).
_APPROACH_FLAGS = {
    "--full-horizon": ("full_horizon", ("lfs", "tscl", "agrs", "lgrs")),
    "--shaping": ("shaping", ("agrs", "lgrs")),
    "--shaping-scale": ("shaping_scale", ("agrs", "lgrs")),
    "--observe-monitor": ("observe_monitor", ("lfs", "agrs", "lgrs")),
    "--tscl-tasks": ("tscl_tasks", ("tscl",)),
}


def check_approach(args: argparse.Namespace, approach: str, kind: str) -> None:
    """Refuse a graph file of the wrong kind for ``approach``, and flags it does not read.

    ``kind`` is what the graph file gives: ``lgts`` (an llm.json) or ``agts`` (a spec).
    """
    from lgts.errors import InputError
    from lgts.rl.rundir import check_graph_kind

    check_graph_kind(approach, kind, args.graph)
    for flag, (name, approaches) in _APPROACH_FLAGS.items():
        if getattr(args, name) is not None and approach not in approaches:
            raise InputError(f"{flag} applies to --approach {', '.join(approaches)}, "
                             f"not {approach}")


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
        except (ValueError, RecursionError):  # not JSON (or too deep, or a huge integer)
            value = text
        out[key] = value
    return out


def format_run(data: dict[str, Any], run: Any, directory: Path) -> str:
    """The human-readable summary: the edge table, the chain, totals, where things are."""
    from lgts.cli.simulate import format_result

    if not hasattr(run, "teacher"):
        return format_policy_run(data, run, directory)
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
    elif data.get("evaluated_chain"):
        lines.append(f"success rate at the budget (chained, {k} episodes, on the best trained "
                     f"path {' -> '.join(data['evaluated_chain'])}): {data['success_rate']:.3f}")
        if data.get("spec_success_rate") is not None:
            lines.append(f"spec success rate (oracle accepts the trace): "
                         f"{data['spec_success_rate']:.3f}")
    else:
        lines.append("success rate: 0 (no agent: every path to the goal has an edge that was "
                     "never trained)")
    lines.append(f"wall-clock time: {run.wall_s:,.0f} s")
    lines.append(f"run directory: {directory}")
    return "\n".join(lines)


def format_policy_run(data: dict[str, Any], run: Any, directory: Path) -> str:
    """The summary of a single-policy run (LFS, TSCL, AgRS, LgRS)."""
    config = run.config
    lines = [f"approach: {config.approach} (one policy; T_full = {run.horizon})",
             f"reason: {run.reason}, {run.steps:,} steps",
             f"converged: {'yes' if data['converged'] else 'no'} (goal success over the last "
             f"{len(run.goal_window)} goal episodes: {run.goal_rate():.3f})",
             f"interactions: {data['interactions']:,}"]
    k = config.eval_episodes
    if k:
        spec = data["spec_success_rate"]
        lines.append(f"success rate ({k} episodes from reset): {data['success_rate']:.3f}"
                     + ("" if spec is None else f", spec success rate: {spec:.3f}"))
    lines.append(f"wall-clock time: {run.wall_s:,.0f} s")
    lines.append(f"run directory: {directory}")
    return "\n".join(lines)
