"""``lgts experiment``: run a sweep file's jobs on a process pool or a Ray cluster.

The sweep file format and the jobs are described in :mod:`lgts.experiments.spec`, the
runners and ``sweep.json`` in :mod:`lgts.experiments.runners`. Neither torch nor Ray is
imported here: the pool's workers import torch, and Ray is imported only with ``--ray``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> None:
    """Add the ``experiment`` sub-command."""
    p = sub.add_parser(
        "experiment",
        help="run a sweep of training runs (settings x graphs x approaches x seeds)",
        description=(
            "Run every job of the sweep FILE.toml (one job: a setting, a graph, an "
            "approach and a seed, each with its own run directory under OUT) on a local "
            "process pool or on a Ray cluster. Finished jobs are skipped and unfinished "
            "ones resumed, so rerunning the same command continues an interrupted sweep."
        ),
        epilog="Exit status: 0 every job finished (reached its goal or spent its budget), "
               "1 some job failed (see OUT/sweep.json; rerun to retry), 2 bad input, "
               "130 interrupted (rerun the same command to continue).",
    )
    p.add_argument("file", metavar="FILE.toml", help="the sweep file")
    from lgts.cli._common import add_run_options, int_option

    add_run_options(p, out="the sweep's folder (default runs/FILE: the sweep file's name)",
                    budget="the budget of every job (replaces the file's, overrides included)",
                    progress="no status line (the line per finished job is still written; "
                             "without a terminal the status line is a line of its own every "
                             "minute)")

    p.add_argument("--workers", type=int_option(1, 256), default=None, metavar="N",
                   help="jobs at once (default: one per core; with --ray: the cluster's CPUs)")
    p.add_argument("--ray", metavar="auto|ADDRESS", default=None,
                   help="run the jobs as Ray tasks: 'auto' (the Ray instance on this machine, "
                        "started if none runs) or a cluster's address (ray start --head)")
    p.add_argument("--ray-steps", type=int_option(1, 10**7), default=None, metavar="N",
                   help="teacher steps a Ray task runs before it sends the run directory "
                        "back (default 50)")
    p.add_argument("--seeds", metavar="LIST", default=None,
                   help="seeds instead of the file's: 0,1,2 or 0-4")
    p.add_argument("--approaches", metavar="LIST", default=None,
                   help="approaches instead of the file's, comma-separated")
    p.add_argument("--settings", metavar="LIST", default=None,
                   help="only these of the file's settings, comma-separated (their names)")
    p.add_argument("--tensorboard", metavar="DIR", default=None,
                   help="TensorBoard logs: DIR/SETTING/APPROACH-GRAPH-seedS/NN-SRC--DST")
    p.add_argument("--dry-run", action="store_true",
                   help="list the jobs, their state and the lgts train command of each")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.errors import InputError
    from lgts.experiments.spec import load_sweep, parse_list, parse_seeds

    if args.ray_steps is not None and args.ray is None:
        raise InputError("--ray-steps needs --ray")
    seeds = parse_seeds(args.seeds) if args.seeds is not None else None
    approaches = parse_list(args.approaches, "--approaches") \
        if args.approaches is not None else None
    settings = parse_list(args.settings, "--settings") if args.settings is not None else None
    sweep = load_sweep(args.file, budget=args.budget, seeds=seeds, approaches=approaches,
                       settings=settings)
    _check_envs(sweep)
    jobs = sweep.jobs()
    out = Path(args.out) if args.out else Path("runs") / Path(args.file).stem
    _check_out(out, [setting.name for setting in sweep.settings])
    if args.tensorboard is not None:
        _check_folder(Path(args.tensorboard), "--tensorboard", "the logs' folder")
    oracle_graphs = sweep.oracle_graphs()  # an oracle no job reads is loaded for the report
    if args.dry_run:
        print(_dry_run(sweep, jobs, out))
        return 0
    if args.tensorboard is not None:
        from lgts.rl.student import check_tensorboard

        check_tensorboard()
    from lgts.experiments.runners import (
        DEFAULT_RAY_STEPS,
        PoolRunner,
        RayRunner,
        SweepView,
        run_sweep,
        summarise,
    )

    header = {"file": str(args.file), "description": sweep.description, "axis": sweep.axis,
              "settings": {s.name: {**s.to_json(), "oracle_graph": g}
                           for s, g in zip(sweep.settings, oracle_graphs.values())}}
    if args.ray is not None:
        runner: Any = RayRunner(args.ray, workers=args.workers,
                                steps=args.ray_steps or DEFAULT_RAY_STEPS,
                                tensorboard=args.tensorboard)
    else:
        runner = PoolRunner(min(args.workers or _cores(), max(1, len(jobs))),
                            tensorboard=args.tensorboard)
    if args.no_progress:
        view = SweepView(runner.capacity, live=False)
    else:  # a status line on a terminal, else one every minute (logs of long sweeps)
        view = SweepView(runner.capacity, every=None if sys.stderr.isatty() else 60.0)
    from lgts.cli._common import continue_hint

    with continue_hint(f"lgts experiment: continue the sweep with the same command "
                       f"(results in {out})"):
        records = run_sweep(jobs, out, runner, sweep=header, view=view)
    total, finished, failed = summarise(records)
    print(f"{finished} of {total} jobs finished, {failed} failed; results in {out} "
          f"(lgts report {out})")
    for record in records:
        if record["status"] != "done":
            print(f"  failed: {record['id']}: {record['error']}")
    return 0 if failed == 0 else 1


def _cores() -> int:
    from lgts.experiments.runners import default_workers

    return default_workers()


def _check_folder(path: Path, flag: str, what: str) -> None:
    """Refuse a folder ``flag`` names (``what`` it holds) that is a file, or under one."""
    from lgts.errors import InputError

    for folder in (path, *path.parents):
        if folder.exists() and not folder.is_dir():
            under = "" if folder == path else f", it lies under the file {folder}"
            raise InputError(f"{path}: not a folder ({flag} names {what}{under})")


def _check_out(out: Path, settings: list[str]) -> None:
    """Refuse an ``--out`` that is no sweep's folder (a file, a run directory, a home).

    A folder with a ``sweep.json`` of ``lgts experiment`` is taken; one without it only
    when it holds nothing but folders named after the sweep's ``settings`` (a sweep whose
    ``sweep.json`` was removed).

    Raises:
        InputError: names the folder (or its ``sweep.json``) and what is wrong.
    """
    from lgts.errors import InputError
    from lgts.experiments.runners import SWEEP_FILE, SWEEP_FORMAT
    from lgts.io import read_json

    _check_folder(out, "--out", "the sweep's folder")
    if not out.is_dir():
        return
    sweep_file = out / SWEEP_FILE
    if not sweep_file.exists():
        other = sorted(p.name for p in out.iterdir() if p.name not in settings or not p.is_dir())
        if other:
            raise InputError(f"{out}: not a sweep's folder (no {SWEEP_FILE}, and it holds "
                             f"{other[0]}); use another --out, or an empty folder")
        return
    data = read_json(sweep_file) if sweep_file.is_file() else None
    if not isinstance(data, dict) or data.get("format") != SWEEP_FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise InputError(f"{sweep_file}: not the sweep file of lgts experiment (format "
                         f"{found!r}); use another --out")


def _check_envs(sweep: Any) -> None:
    """Refuse a setting whose environment or keywords training would refuse (names both)."""
    import lgts.envs
    from lgts.errors import InputError, UnknownNameError
    from lgts.rl.validate import check_env_kwargs

    for setting in sweep.settings:
        where = f"{sweep.file}: setting {setting.name!r}"
        if setting.env not in lgts.envs.ENV_IDS:
            raise UnknownNameError("LgTS environment", setting.env, lgts.envs.ENV_IDS,
                                   where=f"{where}: env")
        check_env_kwargs(setting.env_kwargs, f"{where}: env_kwargs",
                         f"keyword of {setting.env}")  # bounds first: size 10**5 is no grid
        try:
            lgts.envs.make(setting.env, **dict(setting.env_kwargs)).close()
        except (TypeError, ValueError) as err:  # the environment's own refusal (InputError too)
            raise InputError(f"{where}: {str(err).splitlines()[0]}") from None


def _dry_run(sweep: Any, jobs: list[dict[str, Any]], out: Path) -> str:
    from lgts.experiments.jobs import check_directory, job_state
    from lgts.experiments.runners import job_command

    states = {"done": "done", "started": "resume", "new": "new"}
    lines = [f"{len(jobs)} jobs in {out} ({sweep.file})"]
    counts: dict[str, int] = {}
    for job in jobs:
        directory = out / job["dir"]
        check_directory(job, directory)
        state = states[job_state(directory)]
        counts[state] = counts.get(state, 0) + 1
        budget = job["config"].get("budget")
        lines.append(f"{state:6}  {job['id']}  (budget {budget:,})" if budget is not None
                     else f"{state:6}  {job['id']}")
        lines.append(f"        {job_command(job, out)}")
    lines.append(", ".join(f"{n} {s}" for s, n in counts.items()))
    return "\n".join(lines)
