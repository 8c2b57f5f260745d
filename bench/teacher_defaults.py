"""The teacher's convergence test and initial Q on LgTS-DoorKey-v0: a grid of real runs.

Runs ``lgts train`` for every (convergence test, q_init, approach, seed) of the grid,
each into its own run directory under ``--out`` (a rerun skips finished runs and
resumes unfinished ones), at most ``--jobs`` at a time with one torch thread each, and
prints the table of ``bench/README.md``: per setting and approach, the mean
interactions to the goal, the chained success, the spec success and the wall-clock.

    .venv/bin/python bench/teacher_defaults.py --out runs/teacher --jobs 2
    .venv/bin/python bench/teacher_defaults.py --out runs/teacher --table-only
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LGTS = [sys.executable, "-m", "lgts"]
GRAPHS = {"lgts": "specs/doorkey/llm.json", "agts": "specs/doorkey/oracle.ltlf"}
SETTINGS = [("paper", "zero"), ("robust", "zero"), ("paper", "max"), ("robust", "max")]


def job_dir(out: Path, convergence: str, q_init: str, approach: str, seed: int) -> Path:
    return out / f"{convergence}-{q_init}-{approach}-s{seed}"


def claim(directory: Path) -> bool:
    """Claim a job for this process (several orchestrators may share ``--out``).

    A claim whose process has died is taken over (its run is resumed).
    """
    path = directory.with_name(directory.name + ".claim")
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(path.read_text() or 0)
                os.kill(pid, 0)
                return False  # a live process owns it
            except (ValueError, ProcessLookupError):
                path.unlink(missing_ok=True)
                continue
            except PermissionError:
                return False
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        return True
    return False


def run_job(out: Path, convergence: str, q_init: str, approach: str, seed: int,
            budget: int) -> tuple[str, float]:
    directory = job_dir(out, convergence, q_init, approach, seed)
    if (directory / "result.json").is_file():
        return f"{directory.name}: done already", 0.0
    if not claim(directory):
        return f"{directory.name}: run by another process", 0.0
    if (directory / "run.json").is_file():
        cmd = [*LGTS, "train", "--resume", str(directory), "--no-progress", "--json"]
    else:
        cmd = [*LGTS, "train", "--env", "LgTS-DoorKey-v0", "--graph", GRAPHS[approach],
               "--seed", str(seed), "--budget", str(budget), "--teacher-set",
               f"convergence={convergence}", f"q_init={q_init}", "--out", str(directory),
               "--no-progress", "--json"]
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - start
    status = "ok" if proc.returncode in (0, 1) else f"exit {proc.returncode}: {proc.stderr[-300:]}"
    return f"{directory.name}: {status} in {wall:.0f} s", wall


def table(out: Path, seeds: list[int]) -> str:
    lines = ["| convergence | q_init | approach | seeds | interactions (mean ± SD) | goal "
             "reached | chained success (mean) | spec success (mean) | wall s (mean) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for (convergence, q_init), approach in itertools.product(SETTINGS, GRAPHS):
        rows = []
        for seed in seeds:
            directory = job_dir(out, convergence, q_init, approach, seed)
            try:
                result = json.loads((directory / "result.json").read_text())
                stats = json.loads((directory / "stats.json").read_text())
            except OSError:
                continue
            rows.append((result, stats))
        if not rows:
            continue
        inter = [r["interactions"] for r, _ in rows]
        sd = statistics.stdev(inter) if len(inter) > 1 else 0.0
        succ = statistics.mean(r["success_rate"] for r, _ in rows)
        specs = [r.get("spec_success_rate") for r, _ in rows]
        spec = "-" if None in specs else f"{statistics.mean(specs):.2f}"
        wall = statistics.mean(s["wall_s"] for _, s in rows)
        reached = sum(1 for r, _ in rows if r["converged"])
        lines.append(f"| {convergence} | {q_init} | {approach} | {len(rows)} | "
                     f"{statistics.mean(inter):,.0f} ± {sd:,.0f} | {reached}/{len(rows)} | "
                     f"{succ:.2f} | {spec} | {wall:.0f} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/teacher"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=1_500_000)
    parser.add_argument("--table-only", action="store_true")
    parser.add_argument("--order", choices=("seed", "setting"), default="seed",
                        help="run every setting of a seed first (seed) or every seed of a "
                             "setting first (setting)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        if args.order == "seed":
            grid = [(c, q, a, s) for s in args.seeds for (c, q) in SETTINGS for a in GRAPHS]
        else:
            grid = [(c, q, a, s) for (c, q) in SETTINGS for s in args.seeds for a in GRAPHS]
        with ThreadPoolExecutor(args.jobs) as pool:
            futures = [pool.submit(run_job, args.out, c, q, a, s, args.budget)
                       for c, q, a, s in grid]
            for future in futures:
                print(future.result()[0], flush=True)
    print(table(args.out, args.seeds))
    return 0


if __name__ == "__main__":
    sys.exit(main())
