"""The Automaton IR: a complete DFA over named atoms with BDD guards.

A letter is the set of atoms true at one step. Each state has a list of outgoing
``(dst, guard)`` pairs whose guards are pairwise disjoint and together cover every
letter (the automaton is complete). Guards live in the shared manager of
:mod:`lgts.automata.bdd`, so a state with 30+ atoms still has a handful of guards.

Languages are sets of non-empty traces: acceptance of the initial state before any
letter is read plays no role, and every operation here (emptiness, equivalence,
inclusion, counterexamples) ignores the empty trace.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Container, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from operator import itemgetter

from lgts.automata.bdd import Function, Manager, manager, paused_gc
from lgts.errors import BackendTimeout, InputError
from lgts.logic import formula as F
from lgts.names import ProductOp

Trace = list[frozenset[str]]


@dataclass(frozen=True, eq=False)
class Automaton:
    """A complete deterministic finite automaton over named atoms.

    Attributes:
        atoms: the atom names the automaton reads, sorted.
        initial: the initial state.
        accepting: the accepting states.
        out: per state, its ``(dst, guard)`` pairs (disjoint guards covering true).
        names: optional human names of the states (for printing).
    """

    atoms: tuple[str, ...]
    initial: int
    accepting: frozenset[int]
    out: tuple[tuple[tuple[int, Function], ...], ...]
    names: tuple[str, ...] | None = None

    # -- construction -------------------------------------------------------------
    @classmethod
    def build(
        cls,
        num_states: int,
        initial: int,
        accepting: Iterable[int],
        edges: Iterable[tuple[int, Function | F.Formula, int]],
        *,
        atoms: Iterable[str] = (),
        names: Sequence[str] | None = None,
    ) -> Automaton:
        """Build an automaton from ``(src, guard, dst)`` edges.

        Guards may be BDDs of the shared manager or propositional Formulas. Guards of
        parallel edges are merged; letters a state has no edge for go to a new
        rejecting sink. Overlapping guards to different targets are an error (the
        automaton must be deterministic).
        """
        mgr = manager()
        table: list[dict[int, Function]] = [{} for _ in range(num_states)]
        atom_names = set(atoms)
        for src, guard, dst in edges:
            if not (0 <= src < num_states and 0 <= dst < num_states):
                raise InputError(f"edge {src} -> {dst} names a state outside 0..{num_states - 1}")
            g = mgr.from_formula(guard) if isinstance(guard, F.Formula) else guard
            if g == mgr.false:
                continue
            atom_names |= mgr.support(g)
            row = table[src]
            row[dst] = row[dst] | g if dst in row else g
        sink = None
        out = []
        for src, row in enumerate(table):
            covered = mgr.false
            items = list(row.items())
            for dst, guard in items:
                overlap = covered & guard
                if overlap != mgr.false:
                    letter = sorted(mgr.pick_letter(overlap))
                    others = [d for d, g in items if d != dst and (g & overlap) != mgr.false]
                    raise InputError(
                        f"not deterministic: state {src} reads {letter} to both "
                        f"{others[0]} and {dst}"
                    )
                covered = covered | guard
            if covered != mgr.true:
                if sink is None:
                    sink = num_states
                items.append((sink, ~covered))
            out.append(tuple(items))
        if sink is not None:
            out.append(((sink, mgr.true),))
            if names is not None:
                names = list(names) + ["sink"]
        return cls(
            tuple(sorted(atom_names)), initial, frozenset(accepting), tuple(out),
            tuple(names) if names is not None else None,
        )

    # -- basic queries --------------------------------------------------------------
    @property
    def num_states(self) -> int:
        """The number of states."""
        return len(self.out)

    @property
    def states(self) -> range:
        """The states ``0 .. num_states - 1``."""
        return range(len(self.out))

    @property
    def manager(self) -> Manager:
        """The BDD manager of the guards."""
        return manager()

    def transitions(self) -> Iterator[tuple[int, Function, int]]:
        """Every transition as ``(src, guard, dst)``."""
        for src, row in enumerate(self.out):
            for dst, guard in row:
                yield src, guard, dst

    def num_transitions(self) -> int:
        """The number of ``(src, dst)`` pairs with a non-empty guard."""
        return sum(len(row) for row in self.out)

    def guard_formula(self, guard: Function) -> F.Formula:
        """A guard as a readable propositional formula."""
        return manager().to_formula(guard)

    def state_name(self, state: int) -> str:
        """The name of ``state`` (its number unless names were given)."""
        return self.names[state] if self.names is not None else str(state)

    def step(self, state: int, letter: Iterable[str]) -> int:
        """The successor of ``state`` on ``letter`` (atoms outside ``atoms`` are ignored)."""
        names = set(letter)
        mgr = manager()
        for dst, guard in self.out[state]:
            if mgr.evaluate(guard, names):
                return dst
        raise AssertionError("automaton is not complete")  # pragma: no cover

    def run(self, trace: Iterable[Iterable[str]]) -> list[int]:
        """The states visited on ``trace``, the initial state first."""
        states = [self.initial]
        for item in trace:
            states.append(self.step(states[-1], _names(item)))
        return states

    def accepts(self, trace: Sequence[Iterable[str]]) -> bool:
        """Whether the non-empty ``trace`` is accepted.

        Examples:
            >>> from lgts import parse, to_dfa
            >>> dfa = to_dfa(parse("F(a & X b)"))
            >>> dfa.accepts([{"a"}, {"b"}]), dfa.accepts([{"b"}, {"a"}])
            (True, False)
        """
        if len(trace) == 0:
            raise InputError("traces are non-empty: got a trace with no letters")
        return self.run(trace)[-1] in self.accepting

    def reachable(self) -> list[int]:
        """States reachable from the initial state, in breadth-first order."""
        seen = {self.initial: None}
        queue = deque([self.initial])
        while queue:
            src = queue.popleft()
            for dst, _ in self.out[src]:
                if dst not in seen:
                    seen[dst] = None
                    queue.append(dst)
        return list(seen)

    def live_states(self) -> set[int]:
        """States from which an accepting state is reachable (in zero or more steps)."""
        preds: list[set[int]] = [set() for _ in self.states]
        for src, _, dst in self.transitions():
            preds[dst].add(src)
        live = set(self.accepting)
        queue = deque(live)
        while queue:
            node = queue.popleft()
            for src in preds[node]:
                if src not in live:
                    live.add(src)
                    queue.append(src)
        return live

    # -- language operations ---------------------------------------------------------
    def shortest_accepted(self) -> Trace | None:
        """A shortest non-empty accepted trace, or None when the language is empty."""
        mgr = manager()
        parent: dict[int, tuple[int, Function] | None] = {}
        queue: deque[int] = deque()
        for dst, guard in self.out[self.initial]:
            if dst not in parent:
                parent[dst] = (-1, guard)
                queue.append(dst)
        while queue:
            state = queue.popleft()
            if state in self.accepting:
                trace: Trace = []
                node = state
                while True:
                    src, guard = parent[node]  # type: ignore[misc]
                    trace.append(mgr.pick_letter(guard))
                    if src == -1:
                        break
                    node = src
                return trace[::-1]
            for dst, guard in self.out[state]:
                if dst not in parent:
                    parent[dst] = (state, guard)
                    queue.append(dst)
        return None

    def is_empty(self) -> bool:
        """Whether no non-empty trace is accepted."""
        return self.shortest_accepted() is None

    def complement(self) -> Automaton:
        """The automaton of the complement language (over non-empty traces)."""
        accepting = frozenset(self.states) - self.accepting
        return Automaton(self.atoms, self.initial, accepting, self.out, self.names)

    def product(
        self, other: Automaton, op: ProductOp = "and", *, deadline: float | None = None
    ) -> Automaton:
        """The synchronous product, accepting by ``op``: and, or, xor, diff (self and not other).

        ``deadline`` (a :func:`time.monotonic` time) raises
        :class:`~lgts.errors.BackendTimeout` when passed during the construction.
        """
        accept = _OPS.get(op)
        if accept is None:
            from lgts.errors import UnknownNameError

            raise UnknownNameError("product operation", op, _OPS)
        with paused_gc():
            return self._product(other, accept, deadline)

    def _product(self, other: Automaton, accept, deadline: float | None) -> Automaton:
        false = manager().false
        index: dict[tuple[int, int], int] = {(self.initial, other.initial): 0}
        pairs = [(self.initial, other.initial)]
        out: list[tuple[tuple[int, Function], ...]] = []
        i = 0
        while i < len(pairs):
            if deadline is not None:
                _check_deadline(deadline, "the product")
            p, q = pairs[i]
            row = []
            right = other.out[q]
            for dp, gp in self.out[p]:
                for dq, gq in right:
                    g = gp & gq
                    if g == false:
                        continue
                    key = (dp, dq)
                    target = index.get(key)
                    if target is None:
                        target = index[key] = len(pairs)
                        pairs.append(key)
                    row.append((target, g))
            out.append(tuple(row))
            i += 1
        accepting = frozenset(
            n for n, (p, q) in enumerate(pairs)
            if accept(p in self.accepting, q in other.accepting)
        )
        return Automaton(tuple(sorted(set(self.atoms) | set(other.atoms))), 0, accepting,
                         tuple(out))

    def intersection(self, other: Automaton) -> Automaton:
        """The product accepting both languages."""
        return self.product(other, "and")

    def union(self, other: Automaton) -> Automaton:
        """The product accepting either language."""
        return self.product(other, "or")

    def minimize(self, *, deadline: float | None = None) -> Automaton:
        """The minimal complete DFA of the same language (over non-empty traces).

        Unreachable states are dropped, then states are merged by partition refinement
        on the symbolic transitions (:func:`_coarsest_partition`); states are numbered
        breadth-first.
        ``deadline`` (a :func:`time.monotonic` time) raises
        :class:`~lgts.errors.BackendTimeout` when passed during the refinement.
        """
        with paused_gc():
            return self._minimize(deadline)

    def _minimize(self, deadline: float | None = None) -> Automaton:
        order = self.reachable()
        out, accepting = self.out, self.accepting
        block = _coarsest_partition(out, order, accepting, deadline)
        # Renumber blocks breadth-first from the initial block.
        rep: dict[int, int] = {}
        for q in order:
            rep.setdefault(block[q], q)
        numbering = {block[self.initial]: 0}
        queue = deque([block[self.initial]])
        rows: list[tuple[tuple[int, Function], ...]] = []
        while queue:
            b = queue.popleft()
            merged: dict[int, Function] = {}
            for dst, guard in out[rep[b]]:
                db = block[dst]
                t = numbering.get(db)
                if t is None:
                    t = numbering[db] = len(numbering)
                    queue.append(db)
                seen = merged.get(t)
                merged[t] = guard if seen is None else seen | guard
            rows.append(tuple(sorted(merged.items(), key=_first)))
        final = frozenset(numbering[block[q]] for q in order if q in accepting)
        return Automaton(self.atoms, 0, final, tuple(rows))

    # -- conversions --------------------------------------------------------------------
    def to_networkx(self):
        """A networkx MultiDiGraph-free view: a DiGraph with ``guard`` (Formula) on edges.

        Node attributes: ``accepting``, ``initial``, ``name``.
        """
        import networkx as nx

        graph = nx.DiGraph(atoms=self.atoms, initial=self.initial)
        for q in self.states:
            graph.add_node(q, accepting=q in self.accepting, initial=q == self.initial,
                           name=self.state_name(q))
        for src, guard, dst in self.transitions():
            graph.add_edge(src, dst, guard=self.guard_formula(guard), bdd=guard)
        return graph


def _coarsest_partition(
    out: tuple[tuple[tuple[int, Function], ...], ...],
    order: list[int],
    accepting: frozenset[int],
    deadline: float | None,
) -> list[int]:
    """The block of each state in ``order``: the coarsest partition stable under ``out``.

    Moore's refinement with a work list: a round recomputes the signature (the guards
    into each block) of only those states with a successor whose block changed in the
    round before, and compares them within their block with one state whose signature
    cannot have changed. The part of a split block that keeps its number is that state's
    group or, when every state of the block was recomputed, the largest group. A chain
    of n states splits one state a round, as in Moore's refinement, but each round costs
    its predecessors alone instead of all n states; the partition is the same (there is
    one coarsest stable partition).
    """
    block = [0] * len(out)
    for q in order:
        block[q] = 0 if q in accepting else 1
    members: dict[int, set[int]] = {}
    for q in order:
        members.setdefault(block[q], set()).add(q)
    preds: list[list[int]] = [[] for _ in out]
    for q in order:
        for dst, _ in out[q]:
            preds[dst].append(q)
    dirty: set[int] = set(order)
    fresh = 2
    checked = 0
    while dirty:
        by_block: dict[int, list[int]] = {}
        for q in dirty:
            by_block.setdefault(block[q], []).append(q)
        changed: list[int] = []
        for number, states in by_block.items():
            checked += len(states)
            if deadline is not None and checked > 64:
                checked = 0
                _check_deadline(deadline, "the minimisation")
            moved, fresh = _split_block(out, block, members, number, states, fresh)
            changed.extend(moved)
        dirty = {p for q in changed for p in preds[q]}
    return block


def _split_block(
    out: tuple[tuple[tuple[int, Function], ...], ...],
    block: list[int],
    members: dict[int, set[int]],
    number: int,
    states: list[int],
    fresh: int,
) -> tuple[list[int], int]:
    """Regroup the recomputed ``states`` of block ``number``; return those that moved."""
    groups: dict[frozenset, list[int]] = {}
    for q in states:
        groups.setdefault(_signature(out[q], block), []).append(q)
    inside = members[number]
    stay: frozenset | None = None
    if len(states) < len(inside):
        recomputed = set(states)
        witness = next(q for q in inside if q not in recomputed)
        stay = _signature(out[witness], block)
    elif len(groups) > 1:
        stay = max(groups, key=lambda key: len(groups[key]))
    moved: list[int] = []
    for signature, group in groups.items():
        if signature == stay or (stay is None and len(groups) == 1):
            continue
        members[fresh] = set(group)
        inside.difference_update(group)
        for q in group:
            block[q] = fresh
        moved.extend(group)
        fresh += 1
    return moved, fresh


def _signature(row: tuple[tuple[int, Function], ...], block: list[int]) -> frozenset:
    """The guards of ``row`` merged by the block of their target, as a hashable key."""
    merged: dict[int, Function] = {}
    for dst, guard in row:
        b = block[dst]
        seen = merged.get(b)
        merged[b] = guard if seen is None else seen | guard
    # The guards themselves, not int(guard): an OR computed for one state and then
    # dropped may be garbage-collected by CUDD, and the same function rebuilt for another
    # state gets another node address. Holding the Functions in the keys keeps them alive
    # while they are compared.
    return frozenset(merged.items())


_first = itemgetter(0)  #: sort key of (state, guard) pairs


def _check_deadline(deadline: float, what: str) -> None:
    if time.monotonic() > deadline:
        raise BackendTimeout(f"{what} ran past the time limit")


def _names(item: Iterable[str | F.Atom]) -> set[str]:
    if isinstance(item, str):
        raise TypeError(f"a letter is a set of atom names, not the string {item!r}")
    return {x.name if isinstance(x, F.Atom) else str(x) for x in item}


_OPS = {
    "and": lambda a, b: a and b,
    "or": lambda a, b: a or b,
    "xor": lambda a, b: a != b,
    "diff": lambda a, b: a and not b,
}


def equivalent(a: Automaton, b: Automaton) -> tuple[bool, Trace | None]:
    """Whether two automata accept the same non-empty traces.

    The product is explored breadth-first on the fly and the search stops at the first
    pair of states that tells the languages apart; see :func:`_shortest_difference` for
    what makes each step cheap.

    Returns:
        ``(True, None)``, or ``(False, trace)`` with a shortest trace that exactly one
        of them accepts.

    Examples:
        >>> from lgts import parse, to_dfa
        >>> equivalent(to_dfa(parse("G !lava & F goal")), to_dfa(parse("!F lava & F goal")))
        (True, None)
        >>> same, trace = equivalent(to_dfa(parse("F goal")), to_dfa(parse("G !lava & F goal")))
        >>> same, [sorted(letter) for letter in trace]
        (False, [['goal', 'lava']])
    """
    trace = _shortest_difference(a, b, "xor")
    return trace is None, trace


def includes(a: Automaton, b: Automaton) -> tuple[bool, Trace | None]:
    """Whether ``L(a)`` is a subset of ``L(b)``.

    Returns:
        ``(True, None)``, or ``(False, trace)`` with a shortest trace in ``L(a) - L(b)``.
    """
    trace = _shortest_difference(a, b, "diff")
    return trace is None, trace


def _shortest_difference(a: Automaton, b: Automaton, op: ProductOp) -> Trace | None:
    """The trace that ``a.product(b, op).shortest_accepted()`` returns, without the product.

    The same breadth-first search over pairs of states, in the same order (each row in
    the order of ``a``'s guards, then ``b``'s), so the same trace comes out; but only
    the pairs it visits are built, it stops at the first accepting pair, and it skips
    the pairs from which no accepting pair is reachable (a rejecting sink of ``a``, or,
    for ``diff``, an accepting sink of ``b``). The successors of a pair come from
    :func:`_successors`, which skips with one conjunction a guard that leads to a pair
    already reached (it lies inside the guard of ``b``'s row to the state of ``b`` its
    destination was last reached with), never intersects two guards it can match by
    identity, nor pairs again a guard it paired with the same row of ``b`` before, and
    pairs the rest by walking each down a trie of the row of ``b`` (:func:`_descend`);
    it returns only the successors not reached yet, in the order of the row, and the
    search takes them in that order, so each pair gets the parent the row-by-row scan
    would give it. Guards are intersected for those checks and for the letters of the
    returned trace alone. Two minimal automata of one language have the same guards
    state for state (guards are canonical BDDs of one manager), so checking them costs
    about two dictionary look-ups and the conjunction of a guard with itself per
    transition.
    """
    with paused_gc():
        # the search's structures die with its frame, before the collector is back on,
        # so it does not scan them on its way out
        return _search(a, b, op)


def _search(a: Automaton, b: Automaton, op: ProductOp) -> Trace | None:
    """The search of :func:`_shortest_difference` (run with the collector paused)."""
    accept = _OPS[op]
    a_accepting, b_accepting = a.accepting, b.accepting
    dead = _dead_pairs(a, b, op)
    a_out, b_out = a.out, b.out
    false = manager().false
    rows: dict[int, _Row] = {}
    several: list[tuple[int, ...]] = []
    skip = _skipped(a, op)
    start = (a.initial, b.initial)
    #: pair -> (the pair it was reached from, None for the start's row; i; j)
    parent: dict[tuple[int, int], tuple[tuple[int, int] | None, int, int]] = {}
    queue: deque[tuple[int, int]] = deque([start])
    #: state of a -> the state of b it was last reached with (a pair of parent)
    partner: dict[int, int] = {}
    first = True
    while queue:
        pair = queue.popleft()
        p, q = pair
        p_row, q_row = a_out[p], b_out[q]
        row = rows.get(q)
        if row is None:
            row = rows[q] = _Row(q_row, false)
        source = None if first else pair
        first = False
        for i, j, key in _successors(p_row, row, parent, false, skip, several, partner):
            if key in parent or dead(key):  # reached earlier in this row, or dead
                continue
            parent[key] = (source, i, j)
            partner[key[0]] = key[1]
            if accept(key[0] in a_accepting, key[1] in b_accepting):
                return _trace(parent, key, a_out, b_out, start)
            queue.append(key)
    return None


def _dead_pairs(a: Automaton, b: Automaton, op: ProductOp):
    """A test for pairs of states that no accepting pair of the product is reachable from.

    Only sinks are looked at (a state whose one transition loops on itself): in a
    minimal automaton every state that can never accept, or never reject, is one.
    """
    a_sinks, b_sinks = _sinks(a), _sinks(b)
    if op == "diff":  # a must still accept and b still reject
        a_dead = {q for q, accepting in a_sinks.items() if not accepting}
        b_dead = {q for q, accepting in b_sinks.items() if accepting}
        return lambda key: key[0] in a_dead or key[1] in b_dead
    # xor: two sinks that agree stay agreeing
    return lambda key: a_sinks.get(key[0], "a") == b_sinks.get(key[1], "b")


def _skipped(a: Automaton, op: ProductOp) -> frozenset[int]:
    """The states of ``a`` that make every pair they are in dead (see :func:`_dead_pairs`)."""
    if op != "diff":
        return frozenset()
    return frozenset(q for q, accepting in _sinks(a).items() if not accepting)


def _sinks(automaton: Automaton) -> dict[int, bool]:
    """The states whose only transition is a loop, each with whether it accepts."""
    return {
        q: q in automaton.accepting
        for q, row in enumerate(automaton.out) if len(row) == 1 and row[0][0] == q
    }


def _trace(parent, key, a_out, b_out, start) -> Trace:
    """The letters of the path that ``parent`` records from the start to ``key``."""
    mgr = manager()
    trace: Trace = []
    node: tuple[int, int] | None = key
    while node is not None:
        source, i, j = parent[node]
        p, q = start if source is None else source
        trace.append(mgr.pick_letter(a_out[p][i][1] & b_out[q][j][1]))
        node = source
    return trace[::-1]


_SEVERAL = 2**40  #: see :func:`_successors`


class _Row:
    """What the search keeps about one row of ``b`` (the right operand).

    Attributes:
        out: the row, as in :attr:`Automaton.out`.
        index: its non-false guards mapped to their positions, and the guards of rows
            of ``a`` paired with it before mapped to what they met (see
            :func:`_successors`).
        trie: the cuts of its guards (:class:`_Cut`), built when a row of ``a`` first
            needs them; None before.
        left_out: the positions of the guards the trie leaves out (see :func:`_successors`).
        guard_to: a guard of the row to each of its destinations (the last one, where
            several lead to one destination).
    """

    __slots__ = ("out", "index", "trie", "left_out", "guard_to")

    def __init__(self, out: Sequence[tuple[int, Function]], false: Function) -> None:
        self.out = out
        self.index: dict[Function, int] = dict(zip(map(itemgetter(1), out), range(len(out))))
        self.index.pop(false, None)  # distinct guards but for false ones
        self.trie: _Cut | None = None
        self.left_out: frozenset[int] = frozenset()
        self.guard_to: dict[int, Function] = dict(out)


class _Cut:
    """The guards of a row restricted to a cube of letters: one node of the row's trie.

    ``guards`` maps the non-false cofactors of the guards by the cube to the guards'
    positions. The guards are disjoint, so are their cofactors, so no two non-false
    ones are equal and the map is one to one. ``level`` is the topmost variable any
    of them tests; ``low`` and ``high`` are the cuts of the two values of that
    variable, built by :meth:`halves` when first needed (and then shared by every row
    of ``a`` paired with this row). ``only`` is the position of the one guard left,
    when there is one, and -1 when none is (a cut that only rows breaking the invariant
    of :class:`Automaton` reach: what reaches it meets nothing).
    """

    __slots__ = ("guards", "level", "only", "low", "high")

    def __init__(self, guards: dict[Function, int]) -> None:
        self.guards = guards
        self.level = min([g.level for g in guards]) if guards else 0
        self.only = (next(iter(guards.values())) if len(guards) == 1
                     else None if guards else -1)
        self.low: _Cut | None = None
        self.high: _Cut | None = None

    def halves(self, false: Function) -> tuple[_Cut, _Cut]:
        """The cuts of the two values of the variable at ``level``, built on first use.

        The cofactors are read off the BDD nodes: no BDD is built.
        """
        if self.low is not None and self.high is not None:
            return self.low, self.high
        true = ~false
        level = self.level
        low: dict[Function, int] = {}
        high: dict[Function, int] = {}
        for g, j in self.guards.items():
            if g.level != level:
                low[g] = high[g] = j
                continue
            g0, g1 = g.low, g.high
            if g.negated:  # the node's children are those of the complement
                if g0 != true:
                    low[~g0] = j
                if g1 != true:
                    high[~g1] = j
            else:
                if g0 != false:
                    low[g0] = j
                if g1 != false:
                    high[g1] = j
        self.low, self.high = _Cut(low), _Cut(high)
        return self.low, self.high


def _successors(
    p_row: Sequence[tuple[int, Function]],
    row: _Row,
    seen: Container[tuple[int, int]],
    false: Function,
    skip: frozenset[int] | set[int],
    several: list[tuple[int, ...]],
    partner: Mapping[int, int] | None = None,
) -> list[tuple[int, int, tuple[int, int]]]:
    """The ``(i, j, (dst_i, dst_j))`` whose guards ``p_row[i]``, ``row.out[j]`` meet, sorted.

    Only the pairs of destinations not in ``seen`` are returned: the search skips
    the others, and most pairs of a search are met again and again.

    Both rows partition the letters (the invariant of :class:`Automaton`), so a guard
    of ``p_row`` that lies inside a guard of ``row`` meets that one alone. That is
    checked first, with one conjunction, against the guard of ``row`` to
    ``partner[dst]``, for a guard to ``dst``: ``partner`` maps states of ``a`` to
    states of ``b`` they are in a pair of ``seen`` with, so a guard inside that one
    leads to a pair seen and is skipped (the conjunction of a guard with itself, the
    case of two rows with the same guards, costs CUDD no recursion). Where each state of
    ``a`` is reached with one state of ``b`` (as when the rows of ``a`` refine those of
    ``b``), that is nearly every guard; only the others are looked at below.

    A guard of ``p_row`` that also is a guard of ``row`` (``row.index`` maps ``row``'s guards
    to their positions) meets that one alone. ``row.index`` also keeps what a guard of
    another row paired with ``row`` was found to meet (``~j`` for the guard at ``j``
    alone, else ``-_SEVERAL - k`` for the positions ``several[k]``): the guard meets the
    same ones here. The guards of ``p_row`` to a state of ``skip`` are not paired (the
    search drops what they lead to). The guards left over are paired by
    :func:`_descend` through the trie of ``row``'s guards, and what they met is kept in
    ``row.index``.

    The trie leaves out the guards of ``row`` that the look-up found equal to guards of
    the row of ``a`` it was built for (they meet nothing else there, and ``row`` is
    often paired with rows that share them). It serves any later row of ``a`` whose
    look-up finds those guards too:
    the guards left over are disjoint from the guards of their own row, so from the
    ones left out, and meet only guards of the trie; otherwise the trie is built
    again, without leaving out what that row lacks.
    """
    out = row.out
    found: list[tuple[int, int, tuple[int, int]]] = []
    add = found.append
    if len(p_row) == 1 or len(out) == 1:  # one row's single guard meets every guard
        pairs = ([(0, j) for j, (_, h) in enumerate(out) if h != false] if len(p_row) == 1
                 else [(i, 0) for i, (_, g) in enumerate(p_row) if g != false])
        for i, k in pairs:
            key = (p_row[i][0], out[k][0])
            if key not in seen:
                add((i, k, key))
        return found
    rest: list[tuple[int, Function]] = []
    matched: list[int] = []
    get = row.index.get
    partner_of, guard_to = (partner or {}).get, row.guard_to.get
    for i, (dst, g) in enumerate(p_row):
        h = guard_to(partner_of(dst, -1))
        if h is not None and (g & h) == g:  # inside h: it leads to a pair seen
            continue
        j = get(g)
        if j is None:
            if g != false and dst not in skip:
                rest.append((i, g))
            continue
        if j >= 0:  # g is out[j]'s guard
            matched.append(j)
        elif j > -_SEVERAL:  # g was found inside out[~j]'s guard
            j = ~j
        else:  # g was found to meet several guards of out
            for k in several[-j - _SEVERAL]:
                key = (dst, out[k][0])
                if key not in seen:
                    add((i, k, key))
            continue
        key = (dst, out[j][0])
        if key not in seen:
            add((i, j, key))
    if rest:
        _pair_rest(p_row, row, rest, matched, seen, false, several, found)
        found.sort()
    return found


def _pair_rest(
    p_row: Sequence[tuple[int, Function]],
    row: _Row,
    rest: list[tuple[int, Function]],
    matched: list[int],
    seen: Container[tuple[int, int]],
    false: Function,
    several: list[tuple[int, ...]],
    found: list[tuple[int, int, tuple[int, int]]],
) -> None:
    """Pair the guards ``rest`` of ``p_row`` through the trie of ``row``, as :func:`_successors`.

    ``matched`` holds the positions of guards of ``row`` that are guards of ``p_row``
    (those the look-up found, not those skipped before it: that can only make the trie
    be built again, or keep in it guards of ``row`` that no guard of ``rest`` meets, as
    it keeps others). What each guard met is kept in ``row.index``; ``found`` gets the
    successors not in ``seen``.
    """
    out, index = row.out, row.index
    trie = row.trie
    if trie is None or not row.left_out <= set(matched):
        # the row's own guards: the whole index, until it keeps what other guards met
        guards = dict(index) if trie is None else {g: j for g, j in index.items() if j >= 0}
        for j in matched:
            del guards[out[j][1]]
        trie = row.trie = _Cut(guards)
        row.left_out = frozenset(matched)
    add = found.append
    for (i, g), met in zip(rest, _descend([g for _, g in rest], trie, false)):
        dst = p_row[i][0]
        if isinstance(met, int):
            index[g] = ~met
            key = (dst, out[met][0])
            if key not in seen:
                add((i, met, key))
        else:
            index[g] = -_SEVERAL - len(several)
            several.append(met)
            for j in met:
                key = (dst, out[j][0])
                if key not in seen:
                    add((i, j, key))


def _descend(  # noqa: C901 - one loop kept whole: it runs once per BDD node visited
    guards: list[Function], trie: _Cut, false: Function
) -> list[int | tuple[int, ...]]:
    """The positions of the guards of ``trie`` that each of ``guards`` meets.

    One entry per guard: the position when it meets one guard, else the sorted tuple
    of them. Each guard comes down the trie along its own BDD, one cut at a time: at
    a cut, a cofactor of the guard equal to one of the cut's guards meets that one
    alone (the cut's guards are disjoint), one that is true meets them all, and any
    cofactor meets the cut's only guard when one is left (the guards of the trie
    cover what the guard covers). Otherwise the cofactor goes on by its top variable:
    when the cut's guards do not test it (it lies above their levels), into its two
    cofactors, the cut unchanged; else into the cut's halves. That is where this
    gains over cutting both sides in step: a guard that refines the row's guards by
    an atom they do not test (``g & r`` inside ``h``) is cut by that atom alone, and
    the row's guards, cut once for every row of ``a`` paired with the row, are
    neither cut again nor copied. ``guards`` must not hold guards of ``trie`` itself
    (the top cut is not looked up).

    A cofactor is carried as a BDD node and a flag saying to complement it, so that
    only the node finally looked up is complemented. The loop is kept whole (it runs
    once per BDD node visited, where a call would cost about as much as the visit).
    """
    if trie.only is not None:
        return [trie.only if trie.only >= 0 else ()] * len(guards)
    true = ~false
    met: list[int | tuple[int, ...]] = []
    stack: list[tuple[Function, bool, _Cut]] = []
    push, pop = stack.append, stack.pop
    top = trie.level
    top_low, top_high = trie.halves(false)
    for n in guards:
        # At the top cut n is none of its guards: unless the top cut's guards do not
        # test n's top variable, straight into its halves.
        flip = False
        cut = top_low
        at = n.level
        if at < top:
            cut = trie
        elif at == top:
            lo, hi = n.low, n.high
            flip = n.negated
            zero = true if flip else false  # the node of the false cofactor
            if lo == zero:
                n, cut = hi, top_high
            else:
                if hi != zero:
                    push((hi, flip, top_high))
                n = lo
        else:
            push((n, False, top_high))
        first: int | None = None
        more: list[int] = []
        while True:
            j = cut.only
            if j is None:
                at, level = n.level, cut.level
                if at < level:  # the cut's guards do not test n's top variable
                    lo, hi = n.low, n.high
                    if n.negated:
                        flip = not flip
                    zero = true if flip else false
                    if lo == zero:
                        n = hi
                        continue
                    if hi != zero:
                        push((hi, flip, cut))
                    n = lo
                    continue
                g = ~n if flip else n
                j = cut.guards.get(g)
                if j is None:
                    if g == true:
                        more.extend(cut.guards.values())
                    else:
                        low, high = cut.halves(false)
                        if at != level:  # n does not test the cut's variable
                            push((n, flip, high))
                            cut = low
                            continue
                        lo, hi = n.low, n.high
                        if n.negated:
                            flip = not flip
                        zero = true if flip else false
                        if lo == zero:
                            n, cut = hi, high
                            continue
                        if hi != zero:
                            push((hi, flip, high))
                        n, cut = lo, low
                        continue
            if j is not None and j >= 0:
                if first is None:
                    first = j
                else:
                    more.append(j)
            if not stack:
                break
            n, flip, cut = pop()
        if first is not None and not more:
            met.append(first)
        else:  # a guard meets one guard of the row in as many cubes as it may
            if first is not None:
                more.append(first)
            meets = sorted(set(more))
            met.append(meets[0] if len(meets) == 1 else tuple(meets))
    return met
