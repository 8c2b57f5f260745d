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
from collections.abc import Iterable, Iterator, Sequence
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
    :func:`_row_pairs`, which never intersects two guards it can match by identity, nor
    pairs again a guard it paired with the same row of ``b`` before, and pairs the rest
    by a walk over their BDD nodes; guards are intersected for the letters of the
    returned trace alone. Two minimal automata of one language have the same guards
    state for state (guards are canonical BDDs of one manager), so checking them costs
    about one dictionary look-up per transition.
    """
    accept = _OPS[op]
    a_accepting, b_accepting = a.accepting, b.accepting
    dead = _dead_pairs(a, b, op)
    a_out, b_out = a.out, b.out
    false = manager().false
    b_index: dict[int, dict[Function, int]] = {}
    several: list[tuple[int, ...]] = []
    skip = _skipped(a, op)
    start = (a.initial, b.initial)
    #: pair -> (the pair it was reached from, None for the start's row; i; j)
    parent: dict[tuple[int, int], tuple[tuple[int, int] | None, int, int]] = {}
    queue: deque[tuple[int, int]] = deque([start])
    first = True
    with paused_gc():
        while queue:
            pair = queue.popleft()
            p, q = pair
            p_row, q_row = a_out[p], b_out[q]
            index = b_index.get(q)
            if index is None:
                index = b_index[q] = {g: j for j, (_, g) in enumerate(q_row) if g != false}
            source = None if first else pair
            first = False
            for i, j in _row_pairs(p_row, q_row, index, false, skip, several):
                key = (p_row[i][0], q_row[j][0])
                if key in parent or dead(key):
                    continue
                parent[key] = (source, i, j)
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


_SEVERAL = 2**40  #: see :func:`_row_pairs`


def _row_pairs(
    p_row: Sequence[tuple[int, Function]],
    q_row: Sequence[tuple[int, Function]],
    q_index: dict[Function, int],
    false: Function,
    skip: frozenset[int] | set[int],
    several: list[tuple[int, ...]],
) -> list[tuple[int, int]]:
    """The index pairs ``(i, j)`` whose guards ``p_row[i]`` and ``q_row[j]`` meet, sorted.

    Both rows partition the letters (the invariant of :class:`Automaton`), so a guard
    of ``p_row`` that also is a guard of ``q_row`` (``q_index`` maps ``q_row``'s guards to
    their positions) meets that one alone. ``q_index`` also keeps what a guard of
    another row paired with ``q_row`` was found to meet (``~j`` for the guard at ``j``
    alone, else ``-_SEVERAL - k`` for the positions ``several[k]``): the guard meets the
    same ones here. The guards of ``p_row`` to a state of ``skip`` are not paired (the
    search drops what they lead to). The guards left over are paired with those of
    ``q_row`` by :func:`_split_pairs`, and what they met is kept in ``q_index``.
    """
    if len(p_row) == 1:
        return [(0, j) for j, (_, g) in enumerate(q_row) if g != false]
    if len(q_row) == 1:
        return [(i, 0) for i, (_, g) in enumerate(p_row) if g != false]
    pairs: list[tuple[int, int]] = []
    rest: list[tuple[int, Function]] = []
    matched: set[int] = set()
    whole = True  # whether the guards left over cover what those of q_row left over do
    get, append = q_index.get, pairs.append
    for i, (dst, g) in enumerate(p_row):
        j = get(g)
        if j is None:
            if g != false:
                if dst in skip:
                    whole = False
                else:
                    rest.append((i, g))
        elif j >= 0:  # g is q_row[j]'s guard
            append((i, j))
            matched.add(j)
        elif j > -_SEVERAL:  # g was found inside q_row[~j]'s guard
            whole = False
            append((i, ~j))
        else:  # g was found to meet several guards of q_row
            whole = False
            pairs.extend([(i, k) for k in several[-j - _SEVERAL]])
    if rest:
        others = [(j, g) for j, (_, g) in enumerate(q_row)
                  if j not in matched and g != false]
        found = sorted(_split_pairs(rest, others, false, whole))
        _learn(found, p_row, q_index, several)
        pairs.extend(found)
        pairs.sort()
    return pairs


def _learn(
    found: list[tuple[int, int]],
    p_row: Sequence[tuple[int, Function]],
    q_index: dict[Function, int],
    several: list[tuple[int, ...]],
) -> None:
    """Keep in ``q_index`` what each guard of ``p_row`` met (``found``, sorted)."""
    n, k = len(found), 0
    while k < n:
        i, j = found[k]
        m = k + 1
        while m < n and found[m][0] == i:
            m += 1
        if m == k + 1:
            q_index[p_row[i][1]] = ~j
        else:
            q_index[p_row[i][1]] = -_SEVERAL - len(several)
            several.append(tuple(j for _, j in found[k:m]))
        k = m


def _split_pairs(
    ps: list[tuple[int, Function]],
    qs: list[tuple[int, Function]],
    false: Function,
    whole: bool = True,
) -> set[tuple[int, int]]:
    """The intersecting ``(i, j)`` of two lists of disjoint guards.

    The guards of ``qs`` cover the letters that those of ``ps`` cover (and all of them
    when ``whole``). Both lists are cut by the topmost variable any of their guards
    tests, into the cofactors of its two values (read off the BDD nodes, so no BDD is
    built), and each half is paired the same way, depth first. Within a half, a
    cofactor of one side equal to a cofactor of the other meets that one alone, a side
    left with a single guard that covers the half meets every guard of the other (one
    of ``qs`` always does; one of ``ps`` does when ``whole``, else when it is true):
    when one row refines the other (a guard of one inside one guard of the other), the
    walk stops about as deep as the refinement goes, where intersecting the guards
    pairwise costs the product of their numbers.
    """
    true = ~false
    found: set[tuple[int, int]] = set()
    stack = [(ps, qs, False)]  # the caller matched equal guards of the lists it passes
    while stack:
        ps, qs, cut = stack.pop()
        if cut and len(ps) > 1 and len(qs) > 1:
            ps, qs = _match(ps, qs, found)
        if not ps or not qs:
            continue
        if len(ps) == 1 and (whole or ps[0][1] == true):
            i = ps[0][0]
            found.update((i, j) for j, _ in qs)
            continue
        if len(qs) == 1:
            j = qs[0][0]
            found.update((i, j) for i, _ in ps)
            continue
        p_levels = [g.level for _, g in ps]
        q_levels = [g.level for _, g in qs]
        level = min(min(p_levels), min(q_levels))
        p0, p1 = _cofactors(ps, p_levels, level, false)
        q0, q1 = _cofactors(qs, q_levels, level, false)
        stack.append((p1, q1, True))
        stack.append((p0, q0, True))
    return found


def _match(
    ps: list[tuple[int, Function]], qs: list[tuple[int, Function]], found: set[tuple[int, int]]
) -> tuple[list[tuple[int, Function]], list[tuple[int, Function]]]:
    """Record the pairs of equal guards (each meets the other alone); return the rest."""
    by_guard = {g: j for j, g in qs}
    rest: list[tuple[int, Function]] = []
    for i, g in ps:
        j = by_guard.pop(g, None)
        if j is None:
            rest.append((i, g))
        else:
            found.add((i, j))
    if len(rest) == len(ps):
        return ps, qs
    return rest, [(j, g) for g, j in by_guard.items()]


def _cofactors(
    guards: list[tuple[int, Function]], levels: list[int], level: int, false: Function
) -> tuple[list[tuple[int, Function]], list[tuple[int, Function]]]:
    """The non-false cofactors of ``guards`` (at ``levels``) by the variable at ``level``."""
    low: list[tuple[int, Function]] = []
    high: list[tuple[int, Function]] = []
    for item, at in zip(guards, levels):
        if at != level:
            low.append(item)
            high.append(item)
            continue
        k, g = item
        g0, g1 = g.low, g.high
        if g.negated:
            g0, g1 = ~g0, ~g1
        if g0 != false:
            low.append((k, g0))
        if g1 != false:
            high.append((k, g1))
    return low, high
