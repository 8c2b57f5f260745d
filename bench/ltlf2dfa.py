"""Benchmark: lgts' native LTLf-to-DFA translation vs bare MONA vs ltlf2dfa 2.0.0.

Measured side by side in one run, on the same machine:

- ``native``: ``lgts.automata.to_dfa(f)`` (translation and minimisation), timed inside
  a long-lived worker process (so neither interpreter start-up nor parsing counts);
- ``mona``: the ``mona -q -u -w`` process alone on the MONA program of the formula, once
  for lgts' own program (``lgts.automata.mona.mona_program``) and once for ltlf2dfa's
  (``MonaProgram(...).mona_program()``), each under an address-space limit; the faster
  of the two is "bare MONA", the anchor of the ratios;
- ``ltlf2dfa``: ltlf2dfa's ``to_dfa`` in a subprocess (it writes into its own package
  folder, so runs are serial), parse excluded.

Families: ``F(a1 & F(a2 & ... F(ak)))``, ``F(a1) & ... & F(ak)``, ``G(!lava) &`` each of
those, the right-nested chains ``p1 U (p2 U (... U pk))`` (the corpus' Uright pattern,
longer) and ``p1 R (p2 R (... R pk))``, and the shared corpus (Spot dialect; median of
native / bare MONA over the files both finish). Every measurement has a time limit;
wall-clock seconds are reported, with CPU seconds alongside (the machine is shared, so
wall time is noisy).

    .venv/bin/python bench/ltlf2dfa.py --quick          # about 10 minutes on 2 cores
    .venv/bin/python bench/ltlf2dfa.py --limit 60       # the full sweep
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import select
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# This file is named like the package it measures: keep its folder off the import path.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != ROOT / "bench"]
sys.path.insert(0, str(ROOT))
CORPUS = ROOT / "tests" / "data" / "ltlf-synthesis"

#: Figures measured before this benchmark existed (printed for reference only).
ANCHORS = {
    "ltlf2dfa 2.0.0, nested k=16": "11.8 s (crashes at k=20; MONA needs > 24 GiB there)",
    "ltlf2dfa 2.0.0, conj k=8": "239 s (of which MONA 0.02 s)",
    "native (earlier), nested k=64": "0.21 s",
    "native (earlier), conj k=10 / k=12": "0.50 s / 5.6 s (bare MONA k=12: 0.53 s)",
}
#: MONA needs tens of GiB on the nested family from here on: not run.
MONA_NESTED_MAX = 17
#: The chains: MONA and ltlf2dfa are run up to these k.
CHAIN_MONA_MAX = 20
CHAIN_LTLF2DFA_MAX = 10
MONA_MEMORY_MB = 8192


# -- formulas -------------------------------------------------------------------------------
def nested(k: int) -> str:
    text = f"a{k}"
    for i in range(k - 1, 0, -1):
        text = f"a{i} & F({text})"
    return f"F({text})"


def conj(k: int) -> str:
    return " & ".join(f"F(a{i})" for i in range(1, k + 1))


def lava(text: str) -> str:
    return f"G(!lava) & {text}"


def chain(op: str):
    """``p1 op (p2 op (... op pk))`` for each k."""
    def make(k: int) -> str:
        text = f"p{k}"
        for i in range(k - 1, 0, -1):
            text = f"p{i} {op} ({text})"
        return text
    return make


# -- measurements ---------------------------------------------------------------------------
@dataclass
class Result:
    wall: float | None = None
    cpu: float | None = None
    states: int | None = None
    note: str = ""

    def cell(self) -> str:
        if self.wall is None:
            return self.note or "-"
        return f"{self.wall:.3f}"


@dataclass
class Row:
    family: str
    k: int | str
    results: dict[str, Result] = field(default_factory=dict)

    def bare_mona(self) -> Result | None:
        done = [r for key, r in self.results.items() if key.startswith("mona") and r.wall]
        return min(done, key=lambda r: r.wall) if done else None


class NativeWorker:
    """A child process that translates formulas on request (restarted after a timeout)."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None

    def _start(self) -> None:
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        self.proc = subprocess.Popen(
            [sys.executable, __file__, "--serve-native"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, text=True, env=env, bufsize=1,
        )

    def run(self, text: str, dialect: str, limit: float) -> Result:
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        assert self.proc is not None and self.proc.stdin and self.proc.stdout
        self.proc.stdin.write(json.dumps({"formula": text, "dialect": dialect,
                                          "limit": limit}) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], limit * 1.5 + 5)
        if not ready:
            self.close()
            return Result(note=f">{limit:g}s")
        line = self.proc.stdout.readline()
        if not line:
            self.close()
            return Result(note="crash")
        data = json.loads(line)
        if "error" in data:
            return Result(note=data["error"])
        return Result(data["wall"], data["cpu"], data["states"])

    def close(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


def serve_native() -> None:
    """The worker loop: one JSON request per line in, one JSON answer per line out."""
    from lgts.automata import to_dfa
    from lgts.errors import BackendTimeout
    from lgts.logic import parse

    to_dfa(parse("G(!x) & F(y & F z) & F w"))  # warm up imports and the BDD manager
    for line in sys.stdin:
        request = json.loads(line)
        formula = parse(request["formula"], dialect=request["dialect"])
        limit = request["limit"]
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            dfa = to_dfa(formula, timeout=limit)
        except BackendTimeout:
            answer = {"error": f">{limit:g}s"}
        else:
            answer = {"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu,
                      "states": dfa.num_states}
        print(json.dumps(answer), flush=True)


def run_mona(program: str, limit: float) -> Result:
    """Time the mona process alone on ``program`` (wall and CPU of the child)."""
    binary = shutil.which("mona")
    if binary is None:
        return Result(note="no mona")
    limit_bytes = MONA_MEMORY_MB * 1024 * 1024

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    with tempfile.TemporaryDirectory(prefix="bench-mona-") as folder:
        source = Path(folder, "f.mona")
        source.write_text(program)
        out = Path(folder, "out.txt").open("w")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        proc = subprocess.Popen([binary, "-q", "-u", "-w", str(source)], stdout=out,
                                stderr=subprocess.DEVNULL, cwd=folder, preexec_fn=cap,
                                start_new_session=True)
        try:
            proc.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.wait()
            out.close()
            return Result(note=f">{limit:g}s")
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        out.close()
        text = Path(folder, "out.txt").read_text()
    if proc.returncode != 0 or "Automaton has" not in text:
        return Result(note="mem" if proc.returncode != 0 else "error")
    states = int(text.split("Automaton has ")[1].split()[0]) - 1  # less MONA's dummy state
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Result(wall, cpu, states)


def run_ltlf2dfa(text: str, limit: float) -> Result:
    """ltlf2dfa's whole to_dfa in a subprocess (parse excluded from the time)."""
    code = (
        "import sys, time\n"
        "from ltlf2dfa.parser.ltlf import LTLfParser\n"
        "f = LTLfParser()(sys.argv[1])\n"
        "t, c = time.perf_counter(), time.process_time()\n"
        "dot = f.to_dfa()\n"
        "print(time.perf_counter() - t, time.process_time() - c, dot.count('->'))\n"
    )
    # The limit applies to to_dfa; interpreter and sympy start-up get 30 s on top.
    try:
        done = subprocess.run([sys.executable, "-c", code, text], capture_output=True,
                              text=True, timeout=limit + 30, start_new_session=True)
    except subprocess.TimeoutExpired:
        return Result(note=f">{limit:g}s")
    if done.returncode != 0:
        return Result(note="crash")
    wall, cpu, _ = done.stdout.split()
    if float(wall) > limit:
        return Result(note=f">{limit:g}s")
    return Result(float(wall), float(cpu))


def ltlf2dfa_program(text: str) -> str | None:
    try:
        from ltlf2dfa.base import MonaProgram
        from ltlf2dfa.parser.ltlf import LTLfParser
    except ImportError:
        return None
    return MonaProgram(LTLfParser()(text)).mona_program()


def have_ltlf2dfa() -> bool:
    try:
        import ltlf2dfa  # noqa: F401
    except ImportError:
        return False
    return True


# -- the sweep ------------------------------------------------------------------------------
def measure_family(name: str, make, ks, args, worker: NativeWorker, ltlf2dfa_max: int,
                   mona_max: int | None) -> list[Row]:
    from lgts.automata.mona import mona_program
    from lgts.logic import parse

    rows = []
    for k in ks:
        text = make(k)
        row = Row(name, k)
        row.results["native"] = worker.run(text, "default", args.limit)
        if mona_max is not None and k > mona_max:
            row.results["mona(lgts)"] = Result(note="skip")
            row.results["mona(ltlf2dfa)"] = Result(note="skip")
        else:
            row.results["mona(lgts)"] = run_mona(mona_program(parse(text))[0], args.limit)
            program = ltlf2dfa_program(text)
            row.results["mona(ltlf2dfa)"] = (run_mona(program, args.limit) if program
                                             else Result(note="n/a"))
        if args.ltlf2dfa and k <= ltlf2dfa_max:
            row.results["ltlf2dfa"] = run_ltlf2dfa(text, args.ltlf2dfa_limit)
        else:
            row.results["ltlf2dfa"] = Result(note="skip")
        rows.append(row)
        print(_line(row), flush=True)
    return rows


def _ratio(x: Result | None, y: Result | None) -> str:
    if x is None or y is None or not x.wall or not y.wall:
        return "-"
    return f"{x.wall / y.wall:.2f}"


COLUMNS = ("native", "mona(lgts)", "mona(ltlf2dfa)", "ltlf2dfa")


def _line(row: Row) -> str:
    cells = [row.results.get(c, Result()).cell() for c in COLUMNS]
    native = row.results.get("native")
    states = native.states if native and native.states is not None else "-"
    cpu = f"{native.cpu:.3f}" if native and native.cpu is not None else "-"
    bare = row.bare_mona()
    bare_cpu = f"{bare.cpu:.3f}" if bare and bare.cpu is not None else "-"
    return (f"| {row.family} | {row.k} | {states} | " + " | ".join(cells)
            + f" | {cpu} | {bare_cpu} | {_ratio(native, bare)} | "
            + f"{_ratio(row.results.get('ltlf2dfa'), native)} |")


HEADER = ("| family | k | states | native s | mona(lgts) s | mona(ltlf2dfa) s | ltlf2dfa s "
          "| native CPU s | bare MONA CPU s | native / bare MONA | ltlf2dfa / native |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|")


def measure_corpus(files: list[Path], args, worker: NativeWorker) -> list[tuple[str, Result,
                                                                                 Result]]:
    from lgts.automata.mona import mona_program
    from lgts.logic import parse

    out = []
    for path in files:
        text = path.read_text()
        native = worker.run(text, "spot", args.corpus_limit)
        mona = run_mona(mona_program(parse(text, dialect="spot"))[0], args.corpus_limit)
        out.append((str(path.relative_to(CORPUS)), native, mona))
    return out


def report_targets(rows: list[Row], corpus: list[tuple[str, Result, Result]]) -> None:
    """Print the targets, as judged from this run."""
    print("\n## targets")
    verdicts = []

    def target(text: str, ok: bool | None) -> None:
        verdicts.append(ok)
        print(f"- {text}: {'met' if ok else 'not met' if ok is not None else 'not measured'}")

    def find(family: str, k: int) -> Row | None:
        return next((r for r in rows if r.family == family and r.k == k), None)

    for family, k, bound in (("nested", 20, 1.0), ("nested", 64, 10.0), ("uright", 40, 1.0)):
        row = find(family, k)
        wall = row.results["native"].wall if row else None
        shown = "not run" if wall is None else f"{wall:.3f} s"
        target(f"native {family} k={k} under {bound:g} s ({shown})",
               None if wall is None else wall < bound)
    worst = []
    for row in rows:
        if row.family == "conj" and isinstance(row.k, int) and row.k <= 12:
            bare, native = row.bare_mona(), row.results["native"]
            if bare and native.wall:
                worst.append((native.wall / bare.wall, row.k))
    if worst:
        ratio, k = max(worst)
        target(f"conj within 3x of bare MONA up to k=12 (worst {ratio:.2f}x at k={k})",
               ratio <= 3)
    ratios = [n.wall / m.wall for _, n, m in corpus if n.wall and m.wall]
    if ratios:
        median = statistics.median(ratios)
        both = len(ratios)
        only_native = sum(1 for _, n, m in corpus if n.wall and not m.wall)
        only_mona = sum(1 for _, n, m in corpus if m.wall and not n.wall)
        native_sum = sum(n.wall for _, n, m in corpus if n.wall and m.wall)
        mona_sum = sum(m.wall for _, n, m in corpus if n.wall and m.wall)
        print(f"\ncorpus: {len(corpus)} files; both finished {both}; only native {only_native}; "
              f"only MONA {only_mona}; total wall over the common files: native "
              f"{native_sum:.2f} s, bare MONA {mona_sum:.2f} s")
        target(f"corpus median native / bare MONA within 3x (median {median:.2f}x over "
               f"{both} files)", median <= 3)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer sizes, short ltlf2dfa limits, a corpus sample (~10 min)")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per measurement")
    parser.add_argument("--ltlf2dfa-limit", type=float, default=None,
                        help="seconds per ltlf2dfa run (default: --limit; 20 with --quick)")
    parser.add_argument("--corpus-limit", type=float, default=None,
                        help="seconds per corpus measurement (default: --limit; 10 with --quick)")
    parser.add_argument("--corpus-every", type=int, default=None,
                        help="take every N-th corpus file (default 1; 8 with --quick)")
    parser.add_argument("--no-ltlf2dfa", dest="ltlf2dfa", action="store_false",
                        help="do not run ltlf2dfa's to_dfa")
    parser.add_argument("--only",
                        default="nested,conj,lava+nested,lava+conj,corpus,uright,rright",
                        help="comma-separated parts to run (default: all)")
    parser.add_argument("--serve-native", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve_native:
        serve_native()
        return 0
    quick = args.quick
    if quick and args.limit == 60.0:
        args.limit = 20.0
    args.ltlf2dfa_limit = args.ltlf2dfa_limit or (20.0 if quick else args.limit)
    args.corpus_limit = args.corpus_limit or (10.0 if quick else args.limit)
    every = args.corpus_every or (8 if quick else 1)
    if args.ltlf2dfa and not have_ltlf2dfa():
        print("ltlf2dfa is not installed (EXTRAS=dev,bench scripts/setup.sh): not run")
        args.ltlf2dfa = False

    print(f"# bench/ltlf2dfa.py {' '.join(sys.argv[1:])}")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
          f"{platform.python_version()}, mona {shutil.which('mona') or 'missing'}; limit "
          f"{args.limit:g} s per measurement, ltlf2dfa {args.ltlf2dfa_limit:g} s, corpus "
          f"{args.corpus_limit:g} s")
    print("times are wall-clock seconds of one run; '>Ns' ran past the limit, "
          "'skip' was not run")
    for key, value in ANCHORS.items():
        print(f"anchor measured before: {key}: {value}")
    worker = NativeWorker()
    try:
        nested_ks = [4, 8, 12, 16, 20, 24, 32, 48, 64] if quick else list(range(4, 65, 4))
        conj_ks = [2, 4, 6, 8, 10, 12] if quick else list(range(2, 15))
        only = set(args.only.split(","))
        print("\n" + HEADER)
        rows = []
        if "nested" in only:
            rows += measure_family("nested", nested, nested_ks, args, worker, 16,
                                   MONA_NESTED_MAX)
        if "conj" in only:
            rows += measure_family("conj", conj, conj_ks, args, worker, 6 if quick else 8,
                                   None)
        lava_nested = [8, 16, 32, 64] if quick else nested_ks
        lava_conj = [4, 8, 10, 12] if quick else conj_ks
        if "lava+nested" in only:
            rows += measure_family("lava+nested", lambda k: lava(nested(k)), lava_nested, args,
                                   worker, 12 if quick else 16, MONA_NESTED_MAX)
        if "lava+conj" in only:
            rows += measure_family("lava+conj", lambda k: lava(conj(k)), lava_conj, args,
                                   worker, 4 if quick else 8, None)
        corpus = []
        if "corpus" in only and CORPUS.is_dir():
            files = sorted(CORPUS.rglob("*.ltlf"))[::every]
            corpus = measure_corpus(files, args, worker)
        # The chains run last, in a fresh worker: the BDD levels of atoms are fixed when
        # a process first meets them, so the corpus' p1, p2, ... would otherwise set them.
        chain_ks = [10, 20, 30, 40, 60, 80] if quick else list(range(10, 101, 10))
        for op in "UR":
            name = f"{op.lower()}right"
            if name in only:
                worker.close()
                rows += measure_family(name, chain(op), chain_ks, args, worker,
                                       CHAIN_LTLF2DFA_MAX, CHAIN_MONA_MAX)
    finally:
        worker.close()

    report_targets(rows, corpus)
    return 0


if __name__ == "__main__":
    sys.exit(main())
