"""``equivalent`` and ``includes`` against the algorithm they replaced.

The reference is the one ``equivalent``/``includes`` used before they searched the
product on the fly: build the whole product, then ``shortest_accepted``. The new search
must return the very same answer (the same trace, letter for letter), which is also a
shortest one (checked against the explicit-letter BFS of ``explicit.py``).
"""

from __future__ import annotations

import random

import pytest

from lgts.automata import Automaton, equivalent, includes, to_dfa
from lgts.automata.bdd import manager
from lgts.logic import formula as F
from lgts.logic import parse
from tests.automata.explicit import random_dfa, shortest_difference
from tests.automata.ltlf_random import random_formula


def reference(a: Automaton, b: Automaton, op: str):
    """The previous implementation: the whole product, then its shortest accepted trace."""
    return a.product(b, op).shortest_accepted()


def check(a: Automaton, b: Automaton, *, explicit: bool = False) -> None:
    for op, function in (("xor", equivalent), ("diff", includes)):
        expected = reference(a, b, op)
        answer = function(a, b)
        assert answer == (expected is None, expected), op
        if expected is not None:  # the trace witnesses the difference
            assert a.accepts(expected) != b.accepts(expected)
            assert op == "xor" or a.accepts(expected)
        if explicit:
            brute = shortest_difference(a, b, op)
            assert (expected is None) == (brute is None)
            if brute is not None:
                assert len(expected) == len(brute)


@pytest.mark.parametrize("seed", range(60))
def test_random_automata_match_the_reference(seed):
    rng = random.Random(7000 + seed)
    atoms = ("a", "b", "c")[: rng.randint(1, 3)]
    a = random_dfa(rng, atoms=atoms, max_states=rng.randint(1, 6))
    b = random_dfa(rng, atoms=rng.choice([atoms, ("a", "c"), ("b",)]),
                   max_states=rng.randint(1, 6))
    check(a, b, explicit=True)
    check(b, a)
    # Minimised copies share guards with each other state for state: the matched path.
    check(a.minimize(), a)
    check(a, a.minimize())
    check(a.minimize(), b.minimize(), explicit=True)


def _formula(rng: random.Random) -> F.Formula:
    return random_formula(rng, rng.randint(1, 7), atoms=("a", "b", "c", "d"))


@pytest.mark.parametrize("seed", range(40))
def test_random_formulas_match_the_reference(seed):
    rng = random.Random(8000 + seed)
    f, g = _formula(rng), _formula(rng)
    pairs = [
        (to_dfa(f), to_dfa(g)),
        (to_dfa(F.And(f, g)), to_dfa(f)),  # a subset
        (to_dfa(f), to_dfa(F.Or(f, g))),
        (to_dfa(f, minimize=False), to_dfa(f)),  # the same language, finer rows
        (to_dfa(F.Or(f, g), minimize=False), to_dfa(F.And(g, f), minimize=False)),
    ]
    for a, b in pairs:
        check(a, b)
        check(b, a)


def test_counterexample_is_letter_for_letter_the_old_one():
    spec = parse("G(r1 -> F g1) & G(r2 -> F g2) & G !(g1 & g2)")
    weaker = parse("G(r1 -> F g1) & G(r2 -> F g2)")
    a, b = to_dfa(spec), to_dfa(weaker)
    assert includes(a, b) == (True, None)
    same, trace = includes(b, a)
    assert not same and trace == reference(b, a, "diff")
    assert len(trace) == 1 and {"g1", "g2"} <= trace[0]
    same, trace = equivalent(a, b)
    assert not same and trace == reference(a, b, "xor")


def _arbiter(clients: int, extra: str = "") -> F.Formula:
    parts = [f"G(r{i} -> F g{i})" for i in range(clients)]
    parts += [f"G !(g{i} & g{j})" for i in range(clients) for j in range(i + 1, clients)]
    return parse(" & ".join(parts + ([extra] if extra else [])))


@pytest.mark.parametrize("extra", ["G(r0 -> WX !r0)", "G(g1 -> WX (r2 | !g0))",
                                   "F(r0 & X g2)", "G F !r1"])
def test_rows_that_refine_each_other(extra):
    # Every guard of the stronger spec lies inside a guard of the arbiter, cut by
    # further atoms, so no row of one matches a row of the other: the cofactor walk.
    a, b = to_dfa(_arbiter(3)), to_dfa(_arbiter(3, extra))
    check(a, b)
    check(b, a)
    weaker = to_dfa(parse("G(r0 -> F g0) & G(r1 -> F g1) & G !(g0 & g2)"))
    check(b, weaker)
    check(weaker, b)


def test_rows_with_an_empty_guard():
    # Guards are disjoint and cover every letter; an empty one is tolerated.
    mgr = manager()
    x = mgr.atom("a")
    a = Automaton(("a",), 0, frozenset({1}), (((1, x), (0, ~x), (1, mgr.false)),
                                              ((1, mgr.true),)))
    b = Automaton(("a",), 0, frozenset({1}), (((1, mgr.false), (0, mgr.true)),
                                              ((1, mgr.true),)))
    check(a, b, explicit=True)
    check(b, a, explicit=True)
    assert equivalent(a, a) == (True, None)


def test_guards_met_in_one_row_are_remembered_for_the_next():
    # a's guard `x` comes back in a second row paired with the same row of b, where it
    # meets two guards (kept as a tuple); `~x & y` lies inside one (kept as ~j); the
    # guards to a's rejecting sink are not paired at all under "diff".
    mgr = manager()
    x, y = mgr.atom("a"), mgr.atom("b")
    a = Automaton(("a", "b"), 0, frozenset({1}),
                  (((1, x), (2, ~x)), ((1, x), (3, ~x & y), (2, ~x & ~y)), ((2, mgr.true),),
                   ((0, x & y), (3, x & ~y), (2, ~x))))
    b = Automaton(("a", "b"), 0, frozenset({1}),
                  (((0, x & y), (1, x & ~y), (0, ~x)), ((0, x & y), (1, x & ~y), (0, ~x))))
    check(a, b, explicit=True)
    check(b, a, explicit=True)
    # the pairing itself, against intersecting every two guards
    from lgts.automata.automaton import _SEVERAL, _Row, _successors

    def pairs(p_row, row, skip=frozenset(), seen=None, several=None):
        found = _successors(p_row, row, seen or {}, mgr.false, skip,
                            [] if several is None else several)
        assert all(key == (p_row[i][0], row.out[j][0]) for i, j, key in found)
        return [(i, j) for i, j, _ in found]

    row = _Row(b.out[0], mgr.false)
    several: list = []
    brute = [[(i, j) for i, (_, g) in enumerate(p_row) for j, (_, h) in enumerate(b.out[0])
              if (g & h) != mgr.false] for p_row in a.out[:2]]
    for _ in range(2):  # the second time from what the first kept
        for p_row, expected in zip(a.out[:2], brute):
            assert pairs(p_row, row, several=several) == expected
    assert several == [(0, 1)] and row.index[x] == -_SEVERAL
    assert row.index[~x & y] == ~2 and row.index[~x] == 2
    # a guard to a state of skip is not paired unless it is one of the row's guards
    assert pairs(a.out[3], _Row(b.out[0], mgr.false), frozenset({2})) == [
        (0, 0), (1, 1), (2, 2)]
    assert pairs(((0, x), (2, ~x)), _Row(b.out[0], mgr.false), frozenset({0})) == [(1, 2)]
    assert pairs(((0, x), (2, ~x)), _Row(b.out[0], mgr.false)) == [(0, 0), (0, 1), (1, 2)]
    # the pairs of destinations already seen are left out
    assert pairs(a.out[1], row, seen={(1, 0): None}, several=several) == [
        (0, 1), (1, 2), (2, 2)]


@pytest.mark.parametrize("seed", range(30))
def test_rows_met_again_match_the_reference(seed):
    # Products where each state of b is paired with several states of a (a is b times
    # a small monitor), so guards of a come back in rows paired with the same row of b.
    rng = random.Random(9000 + seed)
    f = _formula(rng)
    monitor = random_formula(rng, rng.randint(1, 4), atoms=("a", "b"))
    for a, b in ((to_dfa(F.And(f, monitor)), to_dfa(f)),
                 (to_dfa(F.And(f, F.Always(F.Implies(F.Atom("a"),
                                                       F.WeakNext(F.Not(F.Atom("a"))))))),
                  to_dfa(f))):
        check(a, b)
        check(b, a)


def _refining_pairs(rng):
    """``(finer, coarser)`` and ``(coarser, finer)``: DFAs of ``f & g`` and of ``f``."""
    f, g = _formula(rng), _formula(rng)
    finer = to_dfa(F.And(f, g), minimize=rng.random() < 0.5)
    coarser = to_dfa(f, minimize=rng.random() < 0.5)
    return (finer, coarser), (coarser, finer)


@pytest.mark.parametrize("seed", range(40))
def test_pairing_matches_intersecting_every_two_guards(seed):
    # The pairing alone, on rows met in any order: each row of b keeps its trie and what
    # the guards paired with it met, across rows of a that share guards with it (the
    # trie is reused) or lack some of those it left out (the trie is built again).
    from lgts.automata.automaton import _Row, _successors

    rng = random.Random(9500 + seed)
    mgr = manager()
    for a, b in _refining_pairs(rng):
        rows = [_Row(row, mgr.false) for row in b.out]
        several: list = []
        for _ in range(40):
            p_row, q = rng.choice(a.out), rng.randrange(b.num_states)
            found = _successors(p_row, rows[q], {}, mgr.false, frozenset(), several)
            assert [(i, j) for i, j, _ in found] == [
                (i, j) for i, (_, g) in enumerate(p_row) for j, (_, h) in enumerate(b.out[q])
                if (g & h) != mgr.false]


@pytest.mark.parametrize("seed", range(40))
def test_guards_inside_a_partners_guard_are_skipped_exactly(seed):
    # A guard whose destination is in a pair seen (partner) and that lies inside the
    # guard of the row to that partner leads to a pair seen: skipping it before the
    # look-up leaves the pairing otherwise unchanged (the trie and what the guards met
    # are kept across rows as in the search), against intersecting every two guards.
    from lgts.automata.automaton import _Row, _successors

    rng = random.Random(9700 + seed)
    mgr = manager()
    for a, b in _refining_pairs(rng):
        rows = [_Row(row, mgr.false) for row in b.out]
        several: list = []
        for _ in range(40):
            p_row, q = rng.choice(a.out), rng.randrange(b.num_states)
            partner = {p: rng.randrange(b.num_states) for p in a.states if rng.random() < 0.7}
            seen = dict.fromkeys(partner.items())
            seen.update(dict.fromkeys(
                (rng.randrange(a.num_states), rng.randrange(b.num_states)) for _ in range(3)))
            found = _successors(p_row, rows[q], seen, mgr.false, frozenset(), several, partner)
            assert all(key == (p_row[i][0], b.out[q][j][0]) for i, j, key in found)
            assert [(i, j) for i, j, _ in found] == [
                (i, j) for i, (p, g) in enumerate(p_row) for j, (d, h) in enumerate(b.out[q])
                if (g & h) != mgr.false and (p, d) not in seen]
