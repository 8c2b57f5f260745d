"""The node-level helpers that keep deep specs linear, against CUDD's own operations."""

from __future__ import annotations

import random

import pytest

from lgts.automata import equivalent, to_dfa
from lgts.automata.bdd import manager
from lgts.automata.native import _cofactor, _compose, _small_support
from lgts.logic import holds, parse


def _random_bdd(rng: random.Random, names: list[str], depth: int):
    mgr = manager()
    if depth == 0:
        x = mgr.atom(rng.choice(names))
        return x if rng.random() < 0.5 else ~x
    left, right = _random_bdd(rng, names, depth - 1), _random_bdd(rng, names, depth - 1)
    return rng.choice([left & right, left | right, ~(left & right), left.equiv(right)])


@pytest.mark.parametrize("seed", range(20))
def test_helpers_agree_with_let_and_support(seed):
    rng = random.Random(seed)
    names = [f"s{i}" for i in range(6)]
    bdd = manager().bdd
    for name in names:
        manager().atom(name)
    for _ in range(40):
        u = _random_bdd(rng, names, 3)
        var = rng.choice(names)
        for value in (True, False):
            assert _cofactor(bdd, u, var, bdd.level_of_var(var), value) == bdd.let(
                {var: value}, u)
        support = _small_support(u)
        assert support is None or support == set(bdd.support(u))
        substitution = {v: _random_bdd(rng, names, 2) for v in rng.sample(names, 2)}
        assert _compose(bdd, u, substitution) == bdd.let(substitution, u)
        one = dict(list(substitution.items())[:1])
        assert _compose(bdd, u, one) == bdd.let(one, u)


@pytest.mark.parametrize(("op", "states"), [("X", 1003), ("F", 2), ("G", 3), ("WX", 1003)])
def test_a_thousand_levels(op, states):
    spec = parse(f"{op} " * 1000 + "a")
    dfa = to_dfa(spec, timeout=120)
    assert dfa.num_states == states
    trace = [frozenset({"a"})] * 1001
    assert dfa.accepts(trace) == holds(spec, trace)


def test_nested_eventually_and_always_collapse():
    for op in ("F", "G"):
        assert equivalent(to_dfa(parse(f"{op} {op} {op} (a U b)")),
                          to_dfa(parse(f"{op} (a U b)"))) == (True, None)
