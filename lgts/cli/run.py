"""``lgts run DOMAIN``: the main job, from the LLM's paths to a report, in one folder.

The stages and the folder are described in :mod:`lgts.rl.pipeline`; this module reads
the flags. torch and stable-baselines3 are imported inside ``_run``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

#: Flags that ``--resume`` takes from ``job.json`` (flag -> attribute).
_JOB_FLAGS = {
    "--env": "env", "--env-kwargs": "env_kwargs", "--llm": "llm", "--replay": "replay",
    "--base-url": "base_url", "--model": "model", "--api-key-env": "api_key_env",
    "--budget": "budget", "--seed": "seed", "--ppo": "ppo", "--eval-episodes":
    "eval_episodes", "--threads": "threads", "--ged-timeout": "ged_timeout",
}


def register(sub: Any) -> None:
    """Add the ``run`` sub-command."""
    from lgts.cli._common import add_run_options, timeout_option
    from lgts.cli.propose import DEFAULT_BASE_URL
    from lgts.names import LLM_BACKENDS

    p = sub.add_parser(
        "run",
        help="the main job: LLM paths, both graphs, comparison, LgTS training, report",
        description=(
            "Read specs/DOMAIN/domain.toml; get the LLM's paths (a replay of the domain's "
            "llm.json, or a live OpenAI-compatible endpoint, recorded); build the LLM "
            "graph and the oracle graph and compare them; train LgTS on the domain's "
            "environment and evaluate the chained policies; write everything, with "
            "report.md, comparison.json, graphs.png and curves.png, into one folder."
        ),
        epilog="Exit status: 0 the goal was reached, 1 it was not, 2 bad input (a "
               "non-empty folder without --resume, too), 130 interrupted (continue with "
               "--resume DIR).",
    )
    p.defaults_from = "lgts.rl.pipeline:JobConfig"  # --help shows the job's defaults
    p.add_argument("domain", metavar="DOMAIN", nargs="?", default=None,
                   help="a shipped domain name (doorkey) or a domain.toml or its folder")
    p.add_argument("--llm", choices=LLM_BACKENDS, default=None,
                   help="where the paths come from")
    p.add_argument("--replay", metavar="FILE", default=None,
                   help="the llm.json to replay (default: the domain's own llm.json)")
    p.add_argument("--base-url", metavar="URL", default=None,
                   help=f"API root of the OpenAI-compatible server, for --llm openai "
                        f"(default: {DEFAULT_BASE_URL}, Ollama)")
    p.add_argument("--model", metavar="NAME", default=None, help="model, for --llm openai")
    p.add_argument("--api-key-env", metavar="VAR", default=None,
                   help="environment variable with the API key (default: LGTS_API_KEY, "
                        "then OPENAI_API_KEY); never printed or saved")
    p.add_argument("--env", metavar="ENV_ID", default=None,
                   help="the environment (default: the one registered for DOMAIN)")
    p.add_argument("--env-kwargs", metavar="KEY=VALUE", nargs="+", action="extend",
                   default=None, help="environment keywords, e.g. size=7")
    p.add_argument("--seed", type=int, default=None, metavar="S",
                   help="seed of the training and of the first LLM attempt")
    p.add_argument("--ppo", metavar="KEY=VALUE", nargs="+", action="extend", default=None,
                   help="PPO overrides, e.g. n_epochs=10")
    p.add_argument("--eval-episodes", type=int, default=None, metavar="K",
                   help="episodes of the chained evaluation")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="torch threads (default: lgts train's)")
    p.add_argument("--ged-timeout", type=timeout_option(), default=None, metavar="S",
                   help="time limit of the edit distance in seconds (default: none)")
    add_run_options(p, out="the job's folder (default: runs/DOMAIN-YYYYMMDD-HHMMSS)",
                    budget="training interactions at most",
                    progress="no training progress bar (lines are printed instead)")
    p.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the job in DIR with its own settings")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.cli._common import continue_hint, refuse_on_resume
    from lgts.errors import InputError
    from lgts.rl.pipeline import JobConfig, MainJob

    if args.resume is not None:
        refuse_on_resume(args, _JOB_FLAGS, "job.json",
                         (("DOMAIN", args.domain), ("--out", args.out)))
        directory = Path(args.resume)
        job = MainJob.open(directory)
    else:
        if args.domain is None:
            raise InputError("DOMAIN required (or --resume DIR)")
        from lgts.cli.train import parse_pairs

        settings: dict[str, Any] = {
            "domain": args.domain,
            "env_kwargs": parse_pairs(args.env_kwargs, "--env-kwargs"),
            "ppo_kwargs": parse_pairs(args.ppo, "--ppo"),
        }
        for name in ("env", "llm", "replay", "base_url", "model", "api_key_env", "budget",
                     "seed", "eval_episodes", "threads", "ged_timeout"):
            value = getattr(args, name)
            if value is not None:
                settings[name] = value
        config = JobConfig(**settings)
        stamp = time.strftime("%Y%m%d-%H%M%S")
        directory = Path(args.out) if args.out else Path("runs") / f"{_slug(args.domain)}-{stamp}"
        job = MainJob.create(directory, config)
        print(f"lgts run: job folder {directory}", file=sys.stderr)
    with continue_hint(f"lgts run: continue the job with: lgts run --resume {directory}"):
        result = job.run(bar=not args.no_progress and sys.stderr.isatty())
    print(summary(result, job.config.eval_episodes))
    print(f"report: {directory / 'report.md'}")
    return 0 if result.get("converged") else 1


def summary(result: dict[str, Any], episodes: int) -> str:
    """Two lines: whether the goal was reached (the chain), the interactions and success.

    Examples:
        >>> print(summary({"converged": False, "interactions": 2048}, 100))
        goal not reached
        interactions: 2,048
    """
    if not result.get("converged"):
        return f"goal not reached\ninteractions: {result.get('interactions', 0):,}"
    chain = " -> ".join(result.get("chain") or [])
    text = f"goal reached: {chain}\ninteractions: {result['interactions']:,}"
    if result.get("success_rate") is not None and episodes:
        text += f"; chained success rate ({episodes} episodes): {result['success_rate']:.3f}"
    return text


def _slug(domain: str) -> str:
    import re

    name = Path(domain).stem if domain.endswith(".toml") else Path(domain).name
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "job"
