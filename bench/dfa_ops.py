"""Benchmark: DFA operations (equivalence, inclusion, MONA read-back) beside the translation.

Measured in one process, on the same formulas, in the same run:

- the anchors: the native translation of each operand (``to_dfa(f)``) and MONA's own
  run (the ``mona -q -u -xw`` process alone, and ``-w``, on ``mona_program``);
- ``equivalent(a, b)``, ``includes(a, b)`` and ``includes(b, a)``, each with its
  shortest counterexample when there is one (median of ``--repeat`` runs);
- the MONA read-back: ``lgts.automata.mona.parse_output`` on MONA's output, as
  ``translate`` gets it (the program declared in the shared manager's order, the
  automaton in MONA's external format, ``mona -xw``), and on the paths that ``mona -w``
  prints for the same program;
- specs nested 10,000 levels deep (``X`` x 10,000 and ``F`` x 10,000) and 1,000 deep,
  whose ratio tells linear from quadratic.

Families (assume-guarantee specs: hundreds of states, guards over about 20 atoms):

- ``arbiter``: an arbiter of 10 clients, 9 served eventually and one at once, grants
  mutually exclusive: ``G(ri -> F gi)`` (i < 9), ``G(r9 -> g9)``, ``G !(gi & gj)``
  (i < j): 20 atoms, 514 states (the set of pending requests), about 160 transitions a
  state. Each DFA is paired with one built another way: the same formula through
  MONA, and the formula rewritten (``!F(ri & G !gi)``, ``!F(r9 & !g9)``,
  ``!F(gi & gj)``, conjuncts in the reverse order) through the native translation.
  Inclusion and counterexamples: against the arbiter without the mutual exclusion of
  g0 and g1 (a strict superset, whose rows differ from the arbiter's), and against
  the arbiter with ``G(r0 -> WX !r0)`` (a strict subset, told apart at the second
  letter);
- ``corpus``: two-player games of the shared corpus (Spot dialect), native against MONA:
  ``Single-Counter/counter_06`` and ``Double-Counter/counters_04``.

Times are seconds; the machine may be shared, so CPU seconds of this process (and of the
mona child) are printed beside wall-clock ones, and the targets are judged on CPU
seconds. ``--reference`` also times the algorithm ``equivalent``/``includes`` used before
(build the whole product, then ``shortest_accepted``), once, and checks that it returns
the same answer.

    .venv/bin/python bench/dfa_ops.py                # about 5 minutes on 2 loaded cores
    .venv/bin/python bench/dfa_ops.py --reference    # plus the old algorithm (minutes)
    .venv/bin/python bench/dfa_ops.py --only arbiter --runs 5   # medians of 5 fresh runs
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
#: the shared corpus beside the repository (or beside the folder of a git worktree)
CORPUS = next((base / "shared" / "corpus" / "ltlf-synthesis" for base in
               (ROOT.parent, ROOT.parent.parent) if (base / "shared" / "corpus").is_dir()),
              ROOT.parent / "shared" / "corpus" / "ltlf-synthesis")
GAMES = ("Two-player-Game/Single-Counter/System-first/counter_06.ltlf",
         "Two-player-Game/Double-Counter/System-first/counters_04.ltlf")


# -- formulas -------------------------------------------------------------------------------
def arbiter(clients: int = 10, eventually: int = 9, *, rewritten: bool = False,
            drop: tuple[int, int] | None = None, extra: str = "") -> str:
    """The arbiter spec; ``rewritten`` gives an equivalent text, ``drop`` omits one mutex."""
    parts = []
    for i in range(clients):
        if i < eventually:
            parts.append(f"!F(r{i} & G !g{i})" if rewritten else f"G(r{i} -> F g{i})")
        else:
            parts.append(f"!F(r{i} & !g{i})" if rewritten else f"G(r{i} -> g{i})")
    for i in range(clients):
        for j in range(i + 1, clients):
            if (i, j) != drop:
                parts.append(f"!F(g{i} & g{j})" if rewritten else f"G !(g{i} & g{j})")
    if extra:
        parts.append(extra)
    return " & ".join(reversed(parts) if rewritten else parts)


# -- measurements ---------------------------------------------------------------------------
@dataclass
class Time:
    wall: float
    cpu: float

    def __str__(self) -> str:
        return f"{self.wall:.3f} / {self.cpu:.3f}"


def timed(call: Callable[[], object]) -> tuple[object, Time]:
    wall, cpu = time.perf_counter(), time.process_time()
    value = call()
    return value, Time(time.perf_counter() - wall, time.process_time() - cpu)


def median_timed(call: Callable[[], object], repeat: int) -> tuple[object, Time]:
    runs = [timed(call) for _ in range(repeat)]
    return runs[0][0], Time(statistics.median(t.wall for _, t in runs),
                            statistics.median(t.cpu for _, t in runs))


def run_mona_timed(program: str, external: bool = True) -> tuple[str, Time]:
    """MONA's output and the wall and CPU time of the mona process alone."""
    from lgts.automata.mona import run_mona

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter()
    text = run_mona(program, timeout=600, memory_mb=8192, external=external)
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return text, Time(wall, cpu)


@dataclass
class Operand:
    """A DFA and what building it cost."""

    label: str
    dfa: object
    anchor: Time | None  # its native translation, when it was built natively
    #: MONA lines, mona run, read-back (external format), and the same for ``-w``'s paths
    read_back: tuple[int, Time, Time, int, Time, Time] | None = None


def native(label: str, text: str, dialect: str) -> Operand:
    from lgts.automata import to_dfa
    from lgts.logic import parse

    formula = parse(text, dialect=dialect)
    dfa, cost = timed(lambda: to_dfa(formula))
    return Operand(label, dfa, cost)


def through_mona(label: str, text: str, dialect: str) -> Operand:
    from lgts.automata.mona import manager_order, mona_program, parse_output
    from lgts.logic import parse

    # As translate() does it: the program declared in the shared manager's order, MONA's
    # automaton printed in its external format (the table of its BDD nodes).
    formula = parse(text, dialect=dialect)
    program, names = mona_program(formula, order=manager_order(formula))
    output, run = run_mona_timed(program)
    raw, read = timed(lambda: parse_output(output, names))
    # The same program's automaton printed as the paths of its BDDs (``mona -w``).
    paths, paths_run = run_mona_timed(program, external=False)
    _, paths_read = timed(lambda: parse_output(paths, names))
    return Operand(label, raw.minimize(), None,
                   (output.count("\n"), run, read, paths.count("\nState "), paths_run,
                    paths_read))


OPS = ("equivalent(a, b)", "includes(a, b)", "includes(b, a)")


def operations(a: Operand, b: Operand, repeat: int, reference: bool) -> list[dict]:
    from lgts.automata import equivalent, includes

    calls = {
        "equivalent(a, b)": (lambda: equivalent(a.dfa, b.dfa), (a, b, "xor")),
        "includes(a, b)": (lambda: includes(a.dfa, b.dfa), (a, b, "diff")),
        "includes(b, a)": (lambda: includes(b.dfa, a.dfa), (b, a, "diff")),
    }
    anchors = [x.anchor.cpu for x in (a, b) if x.anchor is not None]
    rows = []
    for name in OPS:
        call, (x, y, op) = calls[name]
        answer, cost = median_timed(call, repeat)
        row = {"op": name, "answer": answer, "time": cost, "ratio": cost.cpu / min(anchors)}
        if reference:
            old, old_cost = timed(lambda x=x, y=y, op=op: x.dfa.product(y.dfa, op)
                                  .shortest_accepted())
            row["reference"] = old_cost
            row["same"] = answer == (old is None, old)
        rows.append(row)
    return rows


def _answer(answer) -> str:
    same, trace = answer
    return "yes" if same else f"no, {len(trace)} letter{'s' if len(trace) != 1 else ''}"


def deep(op: str, depth: int) -> tuple[int, Time]:
    from lgts.automata import to_dfa
    from lgts.logic import parse

    formula = parse(f"{op} " * depth + "a")
    dfa, cost = timed(lambda: to_dfa(formula))
    return dfa.num_states, cost


# -- the run --------------------------------------------------------------------------------
def cases(only: set[str]) -> list[tuple[str, str, Callable[[], tuple[Operand, Operand]]]]:
    out = []
    if "arbiter" in only:
        spec = arbiter()
        built: dict[str, Operand] = {}

        def base() -> Operand:
            if "a" not in built:
                built["a"] = native("arbiter (native)", spec, "default")
            return built["a"]

        out += [
            ("arbiter", "MONA", lambda: (base(), through_mona("arbiter (MONA)", spec,
                                                              "default"))),
            ("arbiter", "rewritten", lambda: (base(), native(
                "rewritten (native)", arbiter(rewritten=True), "default"))),
            ("arbiter", "no g0/g1 mutex", lambda: (base(), native(
                "no g0/g1 mutex", arbiter(drop=(0, 1)), "default"))),
            ("arbiter", "& G(r0 -> WX !r0)", lambda: (base(), native(
                "& G(r0 -> WX !r0)", arbiter(extra="G(r0 -> WX !r0)"), "default"))),
        ]
    if "corpus" in only and CORPUS.is_dir():
        for game in GAMES:
            text = (CORPUS / game).read_text()
            name = Path(game).stem

            def pair(text: str = text, name: str = name) -> tuple[Operand, Operand]:
                return (native(f"{name} (native)", text, "spot"),
                        through_mona(f"{name} (MONA)", text, "spot"))

            out.append(("corpus", name, pair))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs of each operation (median reported; default 3)")
    parser.add_argument("--reference", action="store_true",
                        help="also time the previous algorithm (whole product), once")
    parser.add_argument("--only", default="arbiter,corpus,deep",
                        help="comma-separated parts: arbiter, corpus, deep (default: all)")
    parser.add_argument("--runs", type=int, default=1,
                        help="fresh processes to run the benchmark in; above 1, only the "
                        "median and range of each ratio over the runs are printed, and "
                        "the targets are judged on the medians (default 1)")
    parser.add_argument("--rows-json", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.runs < 1 or (args.runs > 1 and args.reference):
        parser.error(f"--runs must be at least 1, got {args.runs}" if args.runs < 1 else
                     "--reference times the old algorithm once: use it without --runs")
    if args.runs > 1:
        return several_runs(args)
    only = set(args.only.split(","))
    if shutil.which("mona") is None and only & {"arbiter", "corpus"}:
        print("the mona binary is missing (apt-get install mona): cannot run the pairs")
        return 2
    print(f"# bench/dfa_ops.py {' '.join(sys.argv[1:])}")
    load = os.getloadavg()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, load average {load[0]:.1f}")
    print("times: wall / CPU seconds; operations: median of "
          f"{args.repeat} runs; ratios: CPU of the operation / CPU of the native "
          "translation of the faster operand\n")
    from lgts.automata.bdd import paused_gc

    ops_rows, reads = [], []
    print("| family | b built | states a / b | atoms | native a | native b | operation "
          "| answer | time | / native |" + (" before | same |" if args.reference else ""))
    print("|---|---|---|---|---|---|---|---|---|---|" + ("---|---|" if args.reference else ""))
    for family, how, build in cases(only):
        a, b = build()
        if b.read_back:
            reads.append((family, b))
        with paused_gc():
            rows = operations(a, b, args.repeat, args.reference)
        for row in rows:
            ops_rows.append((family, how, row))
            tail = ""
            if args.reference:
                tail = f" {row['reference']} | {'yes' if row['same'] else 'NO'} |"
            print(f"| {family} | {how} | {a.dfa.num_states} / {b.dfa.num_states} | "
                  f"{len(set(a.dfa.atoms) | set(b.dfa.atoms))} | {a.anchor} | "
                  f"{b.anchor or '-'} | `{row['op']}` | {_answer(row['answer'])} | "
                  f"{row['time']} | {row['ratio']:.3f} |{tail}", flush=True)
    if reads:
        print("\n| family | DFA | states | format | MONA lines | mona run | read-back | "
              "read-back / mona run (CPU) |\n|---|---|---|---|---|---|---|---|")
        for family, b in reads:
            numbers = b.read_back
            for how, (lines, run, read) in (("`-xw` (nodes)", numbers[:3]),
                                            ("`-w` (paths)", numbers[3:])):
                print(f"| {family} | {b.label} | {b.dfa.num_states} | {how} | {lines} | "
                      f"{run} | {read} | {read.cpu / max(run.cpu, 1e-9):.2f} |", flush=True)
    deeps = []
    if "deep" in only:
        print("\n| spec | states | translation | 10,000 / 1,000 (CPU) |\n|---|---|---|---|")
        for op in ("X", "F"):
            small = deep(op, 1000)
            large = deep(op, 10000)
            deeps.append((op, large[1]))
            for depth, (states, cost) in ((1000, small), (10000, large)):
                ratio = f"{large[1].cpu / small[1].cpu:.1f}" if depth == 10000 else ""
                print(f"| `{op}` x {depth:,} `a` | {states} | {cost} | {ratio} |", flush=True)
    if args.rows_json is not None:
        write_rows(args.rows_json, ops_rows, reads, deeps)
    print_targets(ops_rows, reads, deeps)
    return 0


def write_rows(path: Path, ops_rows: list, reads: list, deeps: list) -> None:
    """The ratios and CPU times of a run, for :func:`several_runs`."""
    rows = [{"family": family, "how": how, "op": row["op"], "ratio": row["ratio"],
             "cpu": row["time"].cpu} for family, how, row in ops_rows]
    rows += [{"family": family, "how": b.label, "op": "read-back", "ratio": None,
              "cpu": b.read_back[2].cpu} for family, b in reads]
    rows += [{"family": "deep", "how": f"{op} x 10,000", "op": "translation", "ratio": None,
              "cpu": cost.cpu} for op, cost in deeps]
    path.write_text(json.dumps(rows))


def print_targets(ops_rows: list, reads: list, deeps: list) -> None:
    print("\n## targets (CPU seconds)")
    if ops_rows:
        slowest = max(ops_rows, key=lambda item: item[2]["time"].cpu)
        worst = max(ops_rows, key=lambda item: item[2]["ratio"])
        print(f"- equivalence and inclusion with counterexample under 1 s: slowest "
              f"{slowest[2]['time'].cpu:.3f} s ({slowest[0]}, {slowest[2]['op']}): "
              f"{'met' if slowest[2]['time'].cpu < 1 else 'not met'}")
        print(f"- under 0.2x the native translation of either operand: worst "
              f"{worst[2]['ratio']:.3f}x ({worst[0]}, {worst[2]['op']}): "
              f"{'met' if worst[2]['ratio'] < 0.2 else 'not met'}")
    for _, b in reads:
        read = b.read_back[2]
        print(f"- MONA read-back of {b.label}, {b.dfa.num_states} states, under 0.5 s: "
              f"{read.cpu:.3f} s: {'met' if read.cpu < 0.5 else 'not met'} (of `-w`'s "
              f"paths: {b.read_back[5].cpu:.3f} s)")
    for op, cost in deeps:
        print(f"- `{op}` x 10,000 under 5 s: {cost.cpu:.3f} s: "
              f"{'met' if cost.cpu < 5 else 'not met'}")


def several_runs(args: argparse.Namespace) -> int:
    """Run the benchmark in ``args.runs`` fresh processes; print each figure's median.

    One run's ratio rests on one translation of each operand (a second translation in
    the same process would find the BDD manager's caches warm), so on a machine whose
    speed drifts the ratio of a single run can swing by a fifth either way; the median
    over fresh processes is the figure every target is judged on here.
    """
    import subprocess
    import tempfile

    print(f"# bench/dfa_ops.py {' '.join(sys.argv[1:])}")
    print(f"load average {os.getloadavg()[0]:.1f} at the start; {args.runs} runs, each in a "
          f"fresh process (operations: median of {args.repeat} in each)\n")
    runs: list[dict[tuple[str, str, str], dict]] = []
    with tempfile.TemporaryDirectory() as folder:
        for k in range(args.runs):
            out = Path(folder) / f"run{k}.json"
            command = [sys.executable, __file__, "--only", args.only, "--repeat",
                       str(args.repeat), "--rows-json", str(out)]
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode != 0 or not out.is_file():
                print(done.stdout + done.stderr)
                return done.returncode or 1
            runs.append({(r["family"], r["how"], r["op"]): r
                         for r in json.loads(out.read_text())})
    keys = list(runs[0])
    if any(list(run) != keys for run in runs):
        print("the runs measured different rows:", [sorted(run) for run in runs])
        return 1
    if not keys:
        print(f"nothing measured (--only {args.only})")
        return 1
    figures = {key: (statistics.median(run[key]["cpu"] for run in runs),
                     sorted(run[key]["cpu"] for run in runs),
                     None if runs[0][key]["ratio"] is None
                     else sorted(run[key]["ratio"] for run in runs)) for key in keys}
    ops = [key for key in keys if figures[key][2] is not None]
    if ops:
        print("| family | b built | operation | ratio: median | min - max | CPU s: median |")
        print("|---|---|---|---|---|---|")
        for key in ops:
            cpu, _, ratios = figures[key]
            assert ratios is not None
            print(f"| {key[0]} | {key[1]} | `{key[2]}` | {statistics.median(ratios):.3f} | "
                  f"{ratios[0]:.3f} - {ratios[-1]:.3f} | {cpu:.3f} |")
    print("\n## targets (medians over the runs; CPU seconds)")
    if ops:
        slowest = max(ops, key=lambda key: figures[key][0])
        worst = max(ops, key=lambda key: statistics.median(figures[key][2] or [0.0]))
        cpu, ratio = figures[slowest][0], statistics.median(figures[worst][2] or [0.0])
        print(f"- equivalence and inclusion with counterexample under 1 s: slowest "
              f"{cpu:.3f} s ({', '.join(slowest)}): {'met' if cpu < 1 else 'not met'}")
        print(f"- under 0.2x the native translation of either operand: worst "
              f"{ratio:.3f}x ({', '.join(worst)}): {'met' if ratio < 0.2 else 'not met'}")
    for key in keys:
        cpu, values, _ = figures[key]
        limit = {"read-back": 0.5, "translation": 5.0}.get(key[2])
        if limit is None:
            continue
        what = (f"MONA read-back of {key[1]}" if key[2] == "read-back"
                else f"`{key[1].split()[0]}` x 10,000")
        print(f"- {what} under {limit:g} s: median {cpu:.3f} s ({values[0]:.3f} - "
              f"{values[-1]:.3f}): {'met' if cpu < limit else 'not met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
