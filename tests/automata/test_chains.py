"""Nested Until/Release chains: the native translation stays small and fast on them.

``p1 U (p2 U (... U pk))`` (the corpus' Uright family) took 3 to 6 s at k = 20 and more
than 5 minutes at k = 30: the step of the chain is a disjunction of ``pi & S(pi U ...)``,
exponential with the atoms above the obligations unless the implications between the
obligations are applied while the step is built. Its minimal DFA has k + 1 states.
Expected automata are built here by hand, from the residuals of the chain, and checked
for equivalence; the sizes are checked against MONA at small k and the semantics on
random traces.
"""

from __future__ import annotations

import random
import shutil

import pytest

from lgts.automata import Automaton, equivalent, to_dfa
from lgts.logic import conjunction, holds, parse
from lgts.logic import formula as F

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")


def right_chain(op: str, k: int) -> str:
    """``p1 op (p2 op (... op pk))``."""
    text = f"p{k}"
    for i in range(k - 1, 0, -1):
        text = f"p{i} {op} ({text})"
    return text


def left_chain(op: str, k: int) -> str:
    """``((p1 op p2) op p3) ... op pk``."""
    text = "p1"
    for i in range(2, k + 1):
        text = f"({text}) {op} p{i}"
    return text


def _p(i: int) -> F.Formula:
    return F.Atom(f"p{i}")


def _first_true(i: int, j: int) -> F.Formula:
    """``!pi & ... & !p(j-1) & pj``: pj is the first of pi, pi+1, ... that holds."""
    return conjunction([F.Not(_p(m)) for m in range(i, j)] + [_p(j)])


def until_chain_dfa(k: int) -> Automaton:
    """The minimal DFA of ``p1 U (... U pk)``, from its residuals.

    With ``phi_i = pi U phi_(i+1)`` and ``phi_k = pk``, reading a letter from ``phi_i``
    leaves ``true`` when pk holds, else ``phi_j`` for the first j >= i with pj (each
    ``phi_j`` implies ``phi_(j-1)``, so the disjunction of them is the first), else
    ``false``. States: 0 .. k-2 for ``phi_1 .. phi_(k-1)``, then accept, then sink.
    """
    accept, sink = k - 1, k
    edges = []
    for i in range(1, k):
        src = i - 1
        edges.append((src, _p(k), accept))
        for j in range(i, k):
            edges.append((src, F.And(F.Not(_p(k)), _first_true(i, j)), j - 1))
        edges.append((src, conjunction(F.Not(_p(m)) for m in range(i, k + 1)), sink))
    edges += [(accept, F.TRUE, accept), (sink, F.TRUE, sink)]
    return Automaton.build(k + 1, 0, [accept], edges)


def release_chain_dfa(k: int) -> Automaton:
    """The minimal DFA of ``p1 R (... R pk)``, from its residuals.

    With ``psi_i = pi R psi_(i+1)`` and ``psi_k = pk``, reading a letter from ``psi_i``
    leaves ``false`` unless pk holds, else ``WX psi_j`` for the first j >= i with !pj
    (``psi_j`` implies ``psi_(j+1)``, so the conjunction of them is the first), else
    ``true``. States: 0 initial, 1 .. k-1 for ``WX psi_1 .. WX psi_(k-1)`` (accepting:
    the trace may end), then accept, then sink.
    """
    accept, sink = k, k + 1
    edges = []
    for src, i in [(0, 1)] + [(i, i) for i in range(1, k)]:
        edges.append((src, F.Not(_p(k)), sink))
        for j in range(i, k):
            first_false = conjunction([_p(m) for m in range(i, j)] + [F.Not(_p(j))])
            edges.append((src, F.And(_p(k), first_false), j))
        edges.append((src, conjunction(_p(m) for m in range(i, k + 1)), accept))
    edges += [(accept, F.TRUE, accept), (sink, F.TRUE, sink)]
    return Automaton.build(k + 2, 0, range(1, k + 1), edges)


def _check_semantics(text: str, dfa: Automaton, seed: int, count: int = 60) -> None:
    formula = parse(text)
    names = tuple(sorted(F.atoms(formula)))
    rng = random.Random(seed)
    for _ in range(count):
        # Mostly-true letters, so that traces get deep into the chain.
        trace = [frozenset(a for a in names if rng.random() < 0.8)
                 for _ in range(rng.randint(1, 12))]
        assert dfa.accepts(trace) == holds(formula, trace), trace


@pytest.mark.parametrize(
    ("op", "k", "states"),
    [("U", 30, 31), ("R", 30, 32), ("W", 30, 32), ("M", 30, 31)],
    ids=["U-30", "R-30", "W-30", "M-30"],
)
@pytest.mark.timeout(120, method="thread")
def test_right_chains_are_linear(op, k, states):
    # These took minutes at k = 30 before, within single BDD operations, where neither
    # the translation's own timeout nor a signal gets through: the thread method of
    # pytest-timeout ends the run instead of letting it hang. Now: milliseconds.
    dfa = to_dfa(parse(right_chain(op, k)), timeout=20)
    assert dfa.num_states == states
    if op == "U":
        assert equivalent(dfa, until_chain_dfa(k)) == (True, None)
    if op == "R":
        assert equivalent(dfa, release_chain_dfa(k)) == (True, None)
    _check_semantics(right_chain(op, k), dfa, seed=k)


def f_of_gs(k: int) -> str:
    """``F(G p1 | ... | G pk)``: on finite traces, some pi at the last letter."""
    return "F(" + " | ".join(f"G p{i}" for i in range(1, k + 1)) + ")"


def g_of_fs(k: int) -> str:
    """``G(F p1 & ... & F pk)``: on finite traces, every pi at the last letter."""
    return "G(" + " & ".join(f"F p{i}" for i in range(1, k + 1)) + ")"


@pytest.mark.parametrize("make", [f_of_gs, g_of_fs], ids=["F-of-Gs", "G-of-Fs"])
@pytest.mark.timeout(120, method="thread")
def test_long_recurrence_mixtures_have_two_states(make):
    # Each W(G pi) implies S(F(...)) on non-empty suffixes, and both accept the empty
    # one: the 2^k combinations of them are two states. These took 4 to 8 s at k = 10.
    text = make(40)
    dfa = to_dfa(parse(text), timeout=20)
    assert dfa.num_states == 2
    _check_semantics(text, dfa, seed=40)
    one, every, none = {"p7"}, {f"p{i}" for i in range(1, 41)}, set()
    assert dfa.accepts([every, one]) == (make is f_of_gs)
    assert dfa.accepts([one, none, every])
    assert not dfa.accepts([every, none])


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_hand_built_chain_automata_are_the_translations(k):
    assert equivalent(to_dfa(parse(right_chain("U", k))), until_chain_dfa(k)) == (True, None)
    assert equivalent(to_dfa(parse(right_chain("R", k))), release_chain_dfa(k)) == (True, None)
    assert until_chain_dfa(k).minimize().num_states == k + 1
    assert release_chain_dfa(k).minimize().num_states == k + 2


@pytest.mark.mona
@needs_mona
@pytest.mark.parametrize(
    "text",
    [right_chain(op, k) for op in "URWM" for k in (2, 4, 7)]
    + [left_chain(op, k) for op in "UR" for k in (3, 6)]
    + [make(k) for make in (f_of_gs, g_of_fs) for k in (2, 5)],
)
def test_chains_agree_with_mona(text):
    native, mona = to_dfa(parse(text)), to_dfa(parse(text), backend="mona", timeout=30)
    assert equivalent(native, mona) == (True, None)
    assert native.num_states == mona.num_states
    _check_semantics(text, native, seed=len(text), count=30)
