"""LTLf-to-DFA translation with MONA (the ``mona`` binary, ``apt-get install mona``).

The formula is written as a MONA program in M2L-Str, where a string of ``n`` letters is
exactly a trace of ``n`` positions ``0 .. max($)``: each atom is a second-order variable
(``A0``, ``A1``, ... in sorted atom order, the set of positions where it holds) and each
temporal operator is its first-order reading at a position term::

    a          t in A0
    last       t = max($)
    X f        t < max($) & f(t+1)                      (strong next)
    WX f       t = max($) | f(t+1)                      (weak next)
    f U g      ex1 v: t <= v & g(v) & all1 w: t <= w & w < v => f(w)
    f R g      all1 v: t <= v => g(v) | ex1 w: t <= w & w < v & f(w)
    f W g      all1 v: t <= v => f(v) | ex1 w: t <= w & w <= v & g(w)
    f M g      ex1 v: t <= v & f(v) & g(v) & all1 w: t <= w & w < v => g(w)

(``F`` and ``G`` are the ``U``/``R`` cases with ``true``/``false`` folded away; ``end``
is ``false``.) The program is run as ``mona -q -u -xw`` in a private temporary folder
under a time limit and an optional address-space limit, and its DFA, printed in MONA's
external format (the table of its BDD nodes), is read back. MONA's state 0 is a
pre-initial state that reads one dummy letter (it would carry the Boolean variables,
of which there are none); the state it leads to stands for the empty string. The
result gets a fresh, rejecting initial state with that state's transitions, so the
empty trace is rejected exactly as in the native translation, and the language over
non-empty traces is the formula's. The automaton is then minimised, so both backends
return the same minimal DFA.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from bisect import bisect_left
from collections.abc import Generator, Sequence
from typing import Any

from lgts.automata.automaton import Automaton
from lgts.automata.bdd import Function, manager, paused_gc
from lgts.errors import BackendError, BackendTimeout
from lgts.logic import formula as F

#: Default address-space limit for the mona process, in MiB (None: no limit).
DEFAULT_MEMORY_MB = 4096

INSTALL_HINT = "install it with `apt-get install mona` (Debian/Ubuntu) or put it on PATH"

# A position term: (first-order variable or None for the constant 0, offset).
_Term = tuple[str | None, int]


def mona_program(
    formula: F.Formula, *, order: Sequence[str] | None = None
) -> tuple[str, tuple[str, ...]]:
    """Return the MONA program of ``formula`` and the atom names, in variable order.

    Atom ``atoms[i]`` is the second-order variable ``A{i}``. The program is written
    with an explicit stack, in time linear in its length, at any nesting depth.
    ``order`` (the atoms, in any order) is the order of the ``var2`` declaration, which
    is the order in which MONA's BDDs test the variables; by default it is ``A0, A1,
    ...``. The numbering of the atoms is the sorted one either way.

    Examples:
        >>> from lgts.logic import parse
        >>> text, names = mona_program(parse("F(a & X b)"))
        >>> print(text)
        m2l-str;
        var2 A0, A1;
        (ex1 p0: ((p0 in A0) & ((p0 < max($)) & (p0+1 in A1))));
        <BLANKLINE>
        >>> names
        ('a', 'b')
    """
    names = tuple(sorted(F.atoms(formula)))
    encoder = _Encoder({name: f"A{i}" for i, name in enumerate(names)})
    body = encoder.encode(formula, (None, 0))
    lines = ["m2l-str;"]
    if order is not None:
        position = {name: i for i, name in enumerate(names)}
        if sorted(order) != list(names):
            raise ValueError(f"order {list(order)!r} is not an order of the atoms "
                             f"{list(names)!r}")
        declared = [f"A{position[name]}" for name in order]
    else:
        declared = [f"A{i}" for i in range(len(names))]
    if names:
        lines.append("var2 " + ", ".join(declared) + ";")
    lines.append(body + ";")
    return "\n".join(lines) + "\n", names


#: Program text under construction: a string, or a tuple of pieces to concatenate.
#: Joining once at the end keeps deep formulas linear (no copying of the text per level).
_Piece = str | tuple["_Piece", ...]

#: What encoding one node asks for: the text of (sub-formula, position term) pairs.
_Steps = Generator[tuple[F.Formula, _Term], _Piece, _Piece]


class _Encoder:
    """The first-order reading of a formula at a position term, with fresh variables.

    Each node's reading is a generator (:meth:`_steps`) that yields the
    (sub-formula, term) pairs it needs and is sent their text back; :meth:`encode`
    runs these generators on an explicit stack, so fresh variables are numbered in the
    same order as a recursive walk would number them, without recursion.
    """

    def __init__(self, variables: dict[str, str]) -> None:
        self.variables = variables
        self.count = 0

    def fresh(self) -> str:
        name = f"p{self.count}"
        self.count += 1
        return name

    @staticmethod
    def term(t: _Term) -> str:
        base, offset = t
        if base is None:
            return str(offset)
        return base if offset == 0 else f"{base}+{offset}"

    def after(self, t: _Term, v: str, op: str = "<=") -> str:
        """``t <= v`` (or ``t < v``); ``true`` for ``0 <= v``."""
        return "true" if t == (None, 0) and op == "<=" else f"{self.term(t)} {op} {v}"

    def encode(self, node: F.Formula, t: _Term) -> str:
        """The text of ``node`` read at position term ``t``."""
        stack = [self._steps(node, t)]
        value: _Piece | None = None
        while stack:
            try:
                request = stack[-1].send(value)  # type: ignore[arg-type]
            except StopIteration as done:
                stack.pop()
                value = done.value
                continue
            stack.append(self._steps(*request))
            value = None
        return _text(value)  # type: ignore[arg-type]

    def _steps(self, node: F.Formula, t: _Term) -> _Steps:  # noqa: C901
        if isinstance(node, (F.And, F.Or)):
            # Flatten chains so that long conjunctions are one flat MONA conjunction.
            kind = type(node)
            parts: list[F.Formula] = []
            stack: list[F.Formula] = [node]
            while stack:
                item = stack.pop()
                if isinstance(item, kind) and isinstance(item, (F.And, F.Or)):
                    stack.append(item.right)
                    stack.append(item.left)
                else:
                    parts.append(item)
            symbol = " & " if kind is F.And else " | "
            texts = []
            for part in parts:
                texts.append((yield part, t))
            return ("(", *_joined(symbol, texts), ")")
        if isinstance(node, F.Atom):
            return f"({self.term(t)} in {self.variables[node.name]})"
        if isinstance(node, F.TrueF):
            return "true"
        if isinstance(node, (F.FalseF, F.End)):
            return "false"
        if isinstance(node, F.Last):
            return f"({self.term(t)} = max($))"
        if isinstance(node, F.Not):
            return ("(~", (yield node.arg, t), ")")
        if isinstance(node, (F.Implies, F.Equiv)):
            left = yield node.left, t
            right = yield node.right, t
            return ("(", left, " => " if isinstance(node, F.Implies) else " <=> ", right, ")")
        if isinstance(node, (F.Next, F.WeakNext)):
            arg = yield node.arg, (t[0], t[1] + 1)
            if isinstance(node, F.Next):
                return (f"(({self.term(t)} < max($)) & ", arg, ")")
            return (f"(({self.term(t)} = max($)) | ", arg, ")")
        if isinstance(node, F.Eventually):
            v = self.fresh()
            return (f"(ex1 {v}: ", _and(self.after(t, v), (yield node.arg, (v, 0))), ")")
        if isinstance(node, F.Always):
            v = self.fresh()
            return (f"(all1 {v}: ", _implies(self.after(t, v), (yield node.arg, (v, 0))), ")")
        if isinstance(node, (F.Until, F.StrongRelease)):
            # f U g: g at some v >= t, f on [t, v); f M g = g U (f & g).
            v, w = self.fresh(), self.fresh()
            target = yield node.right, (v, 0)
            if isinstance(node, F.StrongRelease):
                target = _and((yield node.left, (v, 0)), target)
            hold = node.left if isinstance(node, F.Until) else node.right
            before = _implies(_and(self.after(t, w), f"{w} < {v}"), (yield hold, (w, 0)))
            prefix = "true" if before == "true" else (f"(all1 {w}: ", before, ")")
            return (f"(ex1 {v}: ", _and(self.after(t, v), target, prefix), ")")
        if not isinstance(node, (F.Release, F.WeakUntil)):
            raise TypeError(f"not a formula node: {node!r}")
        # f R g: g at every v >= t unless f at some w in [t, v);
        # f W g: f at every v >= t unless g at some w in [t, v].
        v, w = self.fresh(), self.fresh()
        if isinstance(node, F.Release):
            hold, escape, op = node.right, node.left, "<"
        else:
            hold, escape, op = node.left, node.right, "<="
        witness = _and(self.after(t, w), f"{w} {op} {v}", (yield escape, (w, 0)))
        body = ("(", (yield hold, (v, 0)), f" | (ex1 {w}: ", witness, "))")
        return (f"(all1 {v}: ", _implies(self.after(t, v), body), ")")


def _joined(separator: str, parts: Sequence[_Piece]) -> list[_Piece]:
    out: list[_Piece] = []
    for i, part in enumerate(parts):
        if i:
            out.append(separator)
        out.append(part)
    return out


def _and(*parts: _Piece) -> _Piece:
    kept = [p for p in parts if p != "true"]
    if not kept:
        return "true"
    return kept[0] if len(kept) == 1 else ("(", *_joined(" & ", kept), ")")


def _implies(condition: _Piece, conclusion: _Piece) -> _Piece:
    return conclusion if condition == "true" else ("(", condition, " => ", conclusion, ")")


def _text(piece: _Piece) -> str:
    """Concatenate a piece, left to right, with an explicit stack."""
    out: list[str] = []
    stack = [piece]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
        else:
            stack.extend(reversed(item))
    return "".join(out)


def find_mona(binary: str = "mona") -> str:
    """Return the path of the MONA binary.

    Raises:
        BackendError: it is not installed; the message names the install step.
    """
    path = shutil.which(binary)
    if path is None:
        raise BackendError(f"the MONA binary {binary!r} was not found; {INSTALL_HINT}")
    return path


def run_mona(
    program: str,
    *,
    timeout: float | None = None,
    memory_mb: int | None = DEFAULT_MEMORY_MB,
    binary: str = "mona",
    external: bool = False,
) -> str:
    """Run ``mona -q -u -w`` (or ``-xw``) on ``program`` in a private folder; return its output.

    Args:
        program: the MONA program text.
        timeout: seconds before the process (and its process group) is killed.
        memory_mb: address-space limit of the process in MiB; None for no limit.
        binary: the name or path of the MONA binary.
        external: run ``mona -q -u -xw`` instead, which prints the automaton in MONA's
            external format: its table of BDD nodes rather than every path of each
            state's BDD (27,000 lines instead of 324,000 for a 514-state arbiter).

    Raises:
        BackendError: MONA is missing, reports an error, or dies (e.g. out of memory).
        BackendTimeout: MONA ran past ``timeout``.
    """
    path = find_mona(binary)
    preexec = None
    if memory_mb is not None:
        limit = int(memory_mb) * 1024 * 1024

        def preexec() -> None:  # runs in the child, before exec
            import resource

            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    with tempfile.TemporaryDirectory(prefix="lgts-mona-") as folder:
        source = os.path.join(folder, "formula.mona")
        with open(source, "w", encoding="utf-8") as fh:
            fh.write(program)
        proc = subprocess.Popen(
            [path, "-q", "-u", "-xw" if external else "-w", source],
            cwd=folder,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
            preexec_fn=preexec,
        )
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill(proc)
            raise BackendTimeout(f"mona ran past its time limit of {timeout:g} s") from None
        except BaseException:
            _kill(proc)
            raise
    printed = "\nbdd:\n" in out if external else "Initial state:" in out
    if proc.returncode != 0 or "Execution aborted" in out or not printed:
        detail = (err.strip() or out.strip())[-600:]
        reason = f"exit status {proc.returncode}"
        if proc.returncode < 0:
            reason = f"killed by signal {-proc.returncode}"
        if _PARSER_OVERFLOW.search(detail):
            raise BackendError(
                f"mona's parser ran out of stack on the program, which nests "
                f"{_nesting(program)} parentheses deep: MONA cannot read a formula nested "
                f"this deeply")
        hint = ""
        if memory_mb is not None and (
            proc.returncode != 0 or "memory" in detail.lower() or "alloc" in detail.lower()
        ):
            hint = f" (memory limit {memory_mb} MiB; raise it with memory_mb=...)"
        raise BackendError(f"mona failed ({reason}){hint}: {detail or 'no output'}")
    return out


#: What MONA's (bison) parser says when its stack overflows on a deeply nested program.
_PARSER_OVERFLOW = re.compile(r"near line \d+: memory exhausted")


def _nesting(program: str) -> int:
    """The deepest parenthesis nesting in ``program``."""
    deepest = level = 0
    for char in program:
        if char == "(":
            level += 1
            deepest = max(deepest, level)
        elif char == ")":
            level -= 1
    return deepest


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):  # pragma: no cover - already gone
        pass
    proc.communicate()


_FREE = re.compile(r"^DFA for formula with free variables:(.*)$", re.M)
_INITIAL = re.compile(r"^Initial state:\s*(\d+)\s*$", re.M)
_ACCEPTING = re.compile(r"^Accepting states:(.*)$", re.M)
_TRANSITION = re.compile(r"^State (\d+): ([01X]*) -> state (\d+)\s*$", re.M)
_COUNT = re.compile(r"^Automaton has (\d+) states?", re.M)


def parse_output(
    text: str, names: Sequence[str], *, deadline: float | None = None
) -> Automaton:
    """Read MONA's DFA (``mona -u -w``, or ``mona -u -xw``) into an :class:`Automaton`.

    Both of MONA's formats are read: the paths of each state's BDD that ``-w`` prints,
    and the external format of ``-xw`` (:func:`run_mona` with ``external=True``, which
    :func:`translate` uses), the table of the BDD nodes themselves; the guards are the
    same BDDs either way.

    Args:
        text: MONA's standard output.
        names: the atom names; variable ``A{i}`` is ``names[i]``.
        deadline: a :func:`time.monotonic` time past which
            :class:`~lgts.errors.BackendTimeout` is raised (checked while reading).

    Returns:
        The automaton (not minimised) with a fresh rejecting initial state in place of
        MONA's pre-initial state 0, so that the empty trace is rejected.

    Raises:
        BackendError: the text is not a MONA DFA.
        BackendTimeout: the deadline passed.
    """
    with paused_gc():  # hundreds of thousands of small objects, none in a cycle
        if text.lstrip().startswith("MONA DFA"):
            return _parse_external(text, names, deadline)
        return _parse_output(text, names, deadline)


def _parse_output(text: str, names: Sequence[str], deadline: float | None) -> Automaton:
    mgr = manager()
    free = _FREE.search(text)
    initial = _INITIAL.search(text)
    accepting = _ACCEPTING.search(text)
    count = _COUNT.search(text)
    if not (free and initial and accepting and count):
        raise BackendError(f"cannot read mona's output: {text.strip()[:300]!r}")
    atoms = _atoms(free.group(1).split(), names)
    num_states = int(count.group(1))
    if int(initial.group(1)) != 0:
        raise BackendError(f"mona's initial state is {initial.group(1)}, expected 0")
    final = {int(s) for s in accepting.group(1).split()}
    width = len(atoms)
    paths = _lines_by_state(text, width, deadline)
    rows: list[dict[int, Function]] = [{} for _ in range(num_states)]
    reader = _PathReader(width, [mgr.atom(a) for a in atoms])
    for src_text, (bits_list, dsts) in paths.items():
        src = int(src_text)
        if not src < num_states:
            raise BackendError(f"mona transition {src} -> {dsts[0]} names a state outside "
                               f"0..{num_states - 1}")
        if deadline is not None and time.monotonic() > deadline:
            raise BackendTimeout("reading mona's automaton ran past the time limit")
        for dst_text, guard in reader.row(bits_list, dsts).items():
            dst = int(dst_text)
            if not dst < num_states:
                raise BackendError(f"mona transition {src} -> {dst} names a state outside "
                                   f"0..{num_states - 1}")
            seen = rows[src].get(dst)  # one state written two ways ("7", "07")
            rows[src][dst] = guard if seen is None else seen | guard
    return _automaton(names, num_states, final, rows)


def _atoms(variables: list[str], names: Sequence[str]) -> list[str]:
    """The atom of each of MONA's variables ``A{i}``."""
    index = {f"A{i}": name for i, name in enumerate(names)}
    try:
        return [index[v] for v in variables]
    except KeyError as err:
        raise BackendError(f"mona reports an unknown variable {err.args[0]!r}") from None


def _automaton(
    names: Sequence[str], num_states: int, final: set[int], rows: list[dict[int, Function]]
) -> Automaton:
    """The automaton of MONA's rows, with a fresh initial state in place of state 0."""
    if len(rows[0]) != 1:
        raise BackendError(f"mona's state 0 leads to {sorted(rows[0])}; expected one state")
    (start,) = rows[0]
    rows.append(dict(rows[start]))  # the fresh initial state, number num_states
    for q, row in enumerate(rows):
        if not row:
            raise BackendError(f"mona lists no transition for state {q}")
    # MONA's automaton is complete and deterministic: each state's lines are the paths
    # of one BDD over the variables, so the merged guards partition the letters.
    return Automaton(
        tuple(sorted(names)), num_states, frozenset(final),
        tuple(tuple(sorted(row.items(), key=_first)) for row in rows),
    )


#: The header of MONA's external format, field by field, before the table of nodes.
_EXTERNAL_FIELDS = ("MONA DFA", "number of variables", "variables", "orders", "states",
                    "initial", "bdd nodes", "final", "behaviour")


def _parse_external(text: str, names: Sequence[str], deadline: float | None) -> Automaton:
    """Read MONA's external format (``mona -u -xw``): a header, then the BDD nodes.

    Each node line is ``index low high``, the variable's position among the free
    variables and the numbers of the two children, or ``-1 state 0`` for a leaf; the
    ``behaviour`` line gives the root node of each state. The guards are built from
    this table by :func:`_node_guards`, as from the diagram rebuilt out of ``-w``'s
    paths, without reading a line per path.
    """
    atoms, num_states, final, roots, numbers = _external_header(text, names)
    count = len(numbers) // 3
    nodes, position = _external_nodes(numbers, num_states, len(atoms))
    if any(not 0 <= r < count for r in roots):
        raise BackendError(f"mona names a root outside its {count} BDD nodes")
    variables = [manager().atom(a) for a in atoms]
    # How often each node's guards are still to be read: by its parents, and as a root.
    uses = [0] * count
    for k, lo, hi in nodes:
        if k >= 0:
            uses[lo] += 1
            uses[hi] += 1
    for r in roots:
        uses[position[r]] += count + 1  # never let go
    guards: list[dict[int, Function]] = []
    _node_guards(nodes, variables, [~x for x in variables], guards, deadline, uses)
    rows = [dict(guards[position[r]]) for r in roots]
    return _automaton(names, num_states, {q for q, f in enumerate(final) if f == 1}, rows)


def _external_header(
    text: str, names: Sequence[str]
) -> tuple[list[str], int, list[int], list[int], list[int]]:
    """The atoms, state count, final flags, roots and node numbers of the external format."""
    head, sep, table = text.strip().partition("\nbdd:\n")
    lines = head.split("\n")
    if not sep or len(lines) != len(_EXTERNAL_FIELDS):
        raise BackendError(f"cannot read mona's output: {text.strip()[:300]!r}")
    fields: dict[str, str] = {}
    for line, name in zip(lines, _EXTERNAL_FIELDS):
        key, _, value = line.partition(":")
        if key.strip() != name:
            raise BackendError(f"cannot read mona's output: expected {name!r}, got "
                               f"{line[:80]!r}")
        fields[name] = value
    atoms = _atoms(fields["variables"].split(), names)
    try:
        num_states = int(fields["states"])
        initial = int(fields["initial"])
        count = int(fields["bdd nodes"])
        final = [int(v) for v in fields["final"].split()]
        roots = [int(v) for v in fields["behaviour"].split()]
        numbers = [int(v) for v in table.split()[:-1]]
    except ValueError as err:
        raise BackendError(f"cannot read mona's output: {err}") from None
    if initial != 0:
        raise BackendError(f"mona's initial state is {initial}, expected 0")
    if not table.endswith("end") or len(numbers) != 3 * count:
        raise BackendError(f"mona's table of BDD nodes does not hold the {count} nodes "
                           f"it announces")
    if len(final) != num_states or len(roots) != num_states:
        raise BackendError(f"mona lists {len(final)} final flags and {len(roots)} roots "
                           f"for {num_states} states")
    return atoms, num_states, final, roots, numbers


def _external_nodes(
    numbers: list[int], num_states: int, width: int
) -> tuple[list[tuple[int, int, int]], list[int]]:
    """The nodes, children first (as :func:`_node_guards` takes them), and their positions.

    ``position[i]`` is where node ``i`` of MONA's table comes in that order.
    """
    index, low, high = numbers[0::3], numbers[1::3], numbers[2::3]
    count = len(index)
    # Children sit at deeper variables than their parent (MONA's BDDs are ordered), so
    # the leaves first, then the nodes from the last variable up, is an order in which
    # every node comes after its children.
    order = sorted(range(count), key=lambda i: width if index[i] < 0 else index[i],
                   reverse=True)
    position = [0] * count
    for rank, i in enumerate(order):
        position[i] = rank
    nodes: list[tuple[int, int, int]] = []
    for rank, i in enumerate(order):
        k = index[i]
        if k < 0:
            if not 0 <= low[i] < num_states:
                raise BackendError(f"mona's BDD node {i} leads to state {low[i]}, outside "
                                   f"0..{num_states - 1}")
            nodes.append((-1, low[i], -1))
            continue
        lo, hi = low[i], high[i]
        if not (k < width and 0 <= lo < count and 0 <= hi < count
                and position[lo] < rank and position[hi] < rank):
            raise BackendError(f"mona's BDD node {i} ({k} {lo} {hi}) is not a node of an "
                               f"ordered BDD over {width} variables")
        nodes.append((k, position[lo], position[hi]))
    return nodes, position


def _lines_by_state(
    text: str, width: int, deadline: float | None
) -> dict[str, tuple[list[str], list[str]]]:
    """Per source state (as written), the bits and the targets of its lines, in order."""
    paths: dict[str, tuple[list[str], list[str]]] = {}
    for number, (src_text, bits, dst_text) in enumerate(_TRANSITION.findall(text)):
        if deadline is not None and number % 8192 == 0 and time.monotonic() > deadline:
            raise BackendTimeout("reading mona's automaton ran past the time limit")
        if len(bits) != width:
            raise BackendError(f"mona transition 'State {src_text}: {bits} -> state "
                               f"{dst_text}' has {len(bits)} bits, expected {width}")
        lines = paths.get(src_text)
        if lines is None:
            lines = paths[src_text] = ([], [])
        lines[0].append(bits)
        lines[1].append(dst_text)
    return paths


class _NotATree(Exception):
    """A state's lines are not the paths of one decision tree, in MONA's order."""


class _PathReader:
    """The guards of a state's lines, read as the paths of MONA's BDD of that state.

    MONA prints the paths of each state's BDD depth first, the low branch first, with
    ``X`` for a variable the path skips: the lines of a node are a run of consecutive
    lines that agree up to its variable, those of its low child before those of its
    high child. The lines are rebuilt into that decision diagram, with the nodes that
    occur more than once (the output shares them, within a state and across states)
    numbered once; the guard of each target below a node is then one ``ite`` on the
    node's variable of its children's guards, computed once per node and target. This
    builds the nodes of the guards themselves, where uniting the cubes of the lines
    costs one conjunction per literal and one union per line (about 3.5 million
    conjunctions for the 177,000 distinct cubes of 324,476 lines of a 514-state
    arbiter). Lines that are not such paths (out of order, repeated) are read as the
    union of their cubes instead, which gives the same guards.
    """

    def __init__(self, width: int, variables: list[Function]) -> None:
        self.width = width
        self.variables = variables
        self.negated = [~x for x in variables]
        #: node number -> (variable position, low node, high node), or (-1, target, -1)
        self.nodes: list[tuple[int, int | str, int]] = []
        self.numbers: dict[tuple[int, int | str, int], int] = {}
        #: node number -> the guard of each target below it
        self.guards: list[dict[str, Function]] = []

    def row(self, lines: list[str], dsts: list[str]) -> dict[str, Function]:
        """The guard of each target of one state, from its lines and their targets."""
        try:
            if any(a >= b for a, b in zip(lines, lines[1:])):
                raise _NotATree
            root = self._node(lines, dsts, 0, len(lines), 0)
        except (_NotATree, RecursionError):  # one level of recursion a variable
            return self._cubes(lines, dsts)
        self._guards()
        return self.guards[root]

    def _node(self, lines: list[str], dsts: list[str], lo: int, hi: int, k: int) -> int:
        # The lines lo..hi-1 (sorted, distinct) agree on their first k bits.
        first, last = lines[lo], lines[hi - 1]
        width = self.width
        while k < width and first[k] == "X":
            k += 1
        if k == width:
            if hi - lo != 1:
                raise _NotATree
            key: tuple[int, int | str, int] = (-1, dsts[lo], -1)
        else:
            if first[k] != "0" or last[k] != "1":
                raise _NotATree
            mid = bisect_left(lines, first[:k] + "1", lo, hi)
            key = (k, self._node(lines, dsts, lo, mid, k + 1),
                   self._node(lines, dsts, mid, hi, k + 1))
        number = self.numbers.get(key)
        if number is None:
            number = self.numbers[key] = len(self.nodes)
            self.nodes.append(key)
        return number

    def _guards(self) -> None:
        """The guards of the nodes numbered since the last call (children come first)."""
        _node_guards(self.nodes[len(self.guards):], self.variables, self.negated,
                     self.guards, None)

    def _cubes(self, lines: list[str], dsts: list[str]) -> dict[str, Function]:
        """The guard of each target as the union of the cubes of its lines."""
        true = manager().true
        row: dict[str, Function] = {}
        for bits, dst in zip(lines, dsts):
            guard = true
            for x, not_x, bit in zip(self.variables, self.negated, bits):
                if bit == "1":
                    guard = guard & x
                elif bit == "0":
                    guard = guard & not_x
            seen = row.get(dst)
            row[dst] = guard if seen is None else seen | guard
        return row


def _node_guards(
    nodes: Sequence[tuple[int, Any, int]],
    variables: list[Function],
    negated: list[Function],
    guards: list[dict[Any, Function]],
    deadline: float | None,
    uses: list[int] | None = None,
) -> None:
    """Append to ``guards`` the guard of each target below each of ``nodes``.

    A node is ``(variable position, low, high)``, its children numbered as positions in
    ``guards`` (so they come first), or ``(-1, target, -1)`` for a leaf. The guard of a
    target below a node is one ``ite`` on the node's variable of its children's guards.
    With ``uses`` (how many times each node's guards are read: by its parents, or more
    for a root), a node's guards are dropped after their last reading, which keeps the
    hundreds of thousands of guard wrappers below the roots from piling up.
    """
    true = manager().true
    ite = manager().bdd.ite
    for number, (k, low, high) in enumerate(nodes):
        if k < 0:
            guards.append({low: true})
            continue
        if deadline is not None and number % 4096 == 0 and time.monotonic() > deadline:
            raise BackendTimeout("reading mona's automaton ran past the time limit")
        x, not_x = variables[k], negated[k]
        below_low, below_high = guards[low], guards[high]
        out: dict[Any, Function] = {}
        for dst, h in below_high.items():
            g = below_low.get(dst)
            if g is None:
                out[dst] = x if h is true else x & h
            else:
                out[dst] = g if g == h else ite(x, h, g)
        for dst, g in below_low.items():
            if dst not in out:
                out[dst] = not_x if g is true else not_x & g
        guards.append(out)
        if uses is not None:
            for child in (low, high):
                uses[child] -= 1
                if not uses[child]:
                    guards[child] = {}


def _first(pair: tuple[int, Function]) -> int:
    return pair[0]


def manager_order(formula: F.Formula) -> list[str]:
    """The atoms of ``formula`` in the order of the shared BDD manager's variables.

    The atoms the manager does not know yet are declared first, in the order in which
    they occur in the formula. MONA run on a program declared in this order
    (:func:`mona_program` with ``order=``) prints BDDs that test the variables in the
    order of the guards built from them, so each node of its BDDs becomes one node of
    the guards (no BDD operation has to reorder anything); occurrence order also keeps
    atoms that constrain each other side by side, which tends to keep MONA's BDDs
    small (the 20-atom arbiter of ``bench/dfa_ops.py``: 14,340 nodes, against 26,882
    in sorted order, and a quarter of MONA's time).
    """
    mgr = manager()
    for node in F.subformulas(formula):  # children first, left to right
        if isinstance(node, F.Atom):
            mgr.atom(node.name)
    return sorted(F.atoms(formula), key=mgr.bdd.level_of_var)


def translate(
    formula: F.Formula,
    *,
    timeout: float | None = None,
    minimize: bool = True,
    memory_mb: int | None = DEFAULT_MEMORY_MB,
    binary: str = "mona",
) -> Automaton:
    """Translate an LTLf formula into its minimal complete DFA with MONA.

    Args:
        formula: the formula (any operators of :mod:`lgts.logic.formula`).
        timeout: seconds for MONA and for reading its automaton back; past it MONA is
            killed and :class:`~lgts.errors.BackendTimeout` is raised (the final
            minimisation is not interrupted).
        minimize: minimise the automaton read back (on by default).
        memory_mb: address-space limit of the mona process in MiB (None: none).
        binary: the name or path of the MONA binary.

    Raises:
        BackendError: MONA is not installed (the message names ``apt-get install mona``)
            or failed.
        BackendTimeout: MONA ran past ``timeout``.
    """
    deadline = None if timeout is None else time.monotonic() + timeout
    program, names = mona_program(formula, order=manager_order(formula))
    text = run_mona(program, timeout=timeout, memory_mb=memory_mb, binary=binary,
                    external=True)
    with paused_gc():
        dfa = parse_output(text, names, deadline=deadline)
        return dfa.minimize() if minimize else dfa
