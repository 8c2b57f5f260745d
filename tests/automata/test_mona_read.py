"""``parse_output`` against the reader it replaced, on MONA's own output and on shuffled lines.

The reference is the previous reader: one cube per distinct bit string, ORed into its
row. The new reader keeps the cube of the prefix a line shares with the previous one;
both must build the very same automaton (the same guards, which are canonical BDDs).
"""

from __future__ import annotations

import random
import re
import shutil
from collections.abc import Sequence

import pytest
from ltlf_random import random_formula

from lgts.automata import Automaton
from lgts.automata.bdd import Function, manager
from lgts.automata.mona import mona_program, parse_output, run_mona
from lgts.errors import BackendError
from lgts.logic import parse

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")

_FREE = re.compile(r"^DFA for formula with free variables:(.*)$", re.M)
_INITIAL = re.compile(r"^Initial state:\s*(\d+)\s*$", re.M)
_ACCEPTING = re.compile(r"^Accepting states:(.*)$", re.M)
_TRANSITION = re.compile(r"^State (\d+): ([01X]*) -> state (\d+)\s*$", re.M)
_COUNT = re.compile(r"^Automaton has (\d+) states?", re.M)


def reference(text: str, names: Sequence[str]) -> Automaton:
    """The previous reader of ``mona -u -w`` output (errors left out)."""
    mgr = manager()
    variables = _FREE.search(text).group(1).split()
    index = {f"A{i}": name for i, name in enumerate(names)}
    atoms = [index[v] for v in variables]
    num_states = int(_COUNT.search(text).group(1))
    final = {int(s) for s in _ACCEPTING.search(text).group(1).split()}
    literals = [(mgr.atom(a), ~mgr.atom(a)) for a in atoms]
    cubes: dict[str, Function] = {}
    rows: list[dict[int, Function]] = [{} for _ in range(num_states)]
    for src_text, bits, dst_text in _TRANSITION.findall(text):
        guard = cubes.get(bits)
        if guard is None:
            guard = mgr.true
            for (pos, neg), bit in zip(literals, bits):
                if bit == "1":
                    guard = guard & pos
                elif bit == "0":
                    guard = guard & neg
            cubes[bits] = guard
        row = rows[int(src_text)]
        dst = int(dst_text)
        seen = row.get(dst)
        row[dst] = guard if seen is None else seen | guard
    (start,) = rows[0]
    rows.append(dict(rows[start]))
    return Automaton(
        tuple(sorted(names)), num_states, frozenset(final),
        tuple(tuple(sorted(row.items(), key=lambda pair: pair[0])) for row in rows),
    )


def same(a: Automaton, b: Automaton) -> bool:
    return (a.atoms, a.initial, a.accepting, a.out) == (b.atoms, b.initial, b.accepting, b.out)


def shuffled(text: str, rng: random.Random) -> str:
    """The same output with its transition lines in a random order."""
    lines = text.split("\n")
    spots = [i for i, line in enumerate(lines) if _TRANSITION.fullmatch(line)]
    moved = [lines[i] for i in spots]
    rng.shuffle(moved)
    for i, line in zip(spots, moved):
        lines[i] = line
    return "\n".join(lines)


SPECS = [
    "a U b",
    "G(r1 -> F g1) & G(r2 -> F g2) & G(r3 -> F g3) & G !(g1 & g2) & G !(g1 & g3)",
    "G(a -> X(b | c)) & F(d & X !a) & G(c -> WX d)",
    'G !"At(Lava)" & F(Holding(Key_1) & F At(Door))',
]


@pytest.mark.mona
@needs_mona
@pytest.mark.parametrize("spec", SPECS)
def test_reads_monas_output_as_the_reference_does(spec):
    program, names = mona_program(parse(spec))
    text = run_mona(program, timeout=60)
    assert same(parse_output(text, names), reference(text, names))
    rng = random.Random(5)
    for _ in range(3):  # lines out of MONA's order are read on their own
        other = shuffled(text, rng)
        assert same(parse_output(other, names), reference(other, names))


@pytest.mark.mona
@needs_mona
def test_random_formulas_read_as_the_reference_does():
    rng = random.Random(21)
    for _ in range(60):
        formula = random_formula(rng, rng.randint(2, 8), atoms=("a", "b", "c", "d", "e"))
        program, names = mona_program(formula)
        text = run_mona(program, timeout=60)
        assert same(parse_output(text, names), reference(text, names))


def _output(lines: list[str], atoms: int = 3, states: int = 4) -> str:
    variables = " ".join(f"A{i}" for i in range(atoms))
    return "\n".join([
        f"DFA for formula with free variables: {variables} ",
        "Initial state: 0",
        "Accepting states: 2 ",
        f"Automaton has {states} states and 9 BDD-nodes",
        "Transitions:",
        f"State 0: {'X' * atoms} -> state 1",
        *lines,
        f"State 2: {'X' * atoms} -> state 2",
        f"State 3: {'X' * atoms} -> state 3",
    ]) + "\n"


@pytest.mark.parametrize("seed", range(30))
def test_synthetic_paths_in_any_order(seed):
    # Random BDD-like path sets of state 1 (prefix-free, covering every letter).
    rng = random.Random(seed)

    def paths(depth: int, prefix: str) -> list[str]:
        if depth == 3:
            return [prefix]
        choice = rng.random()
        if choice < 0.25:
            return paths(depth + 1, prefix + "X")
        return paths(depth + 1, prefix + "0") + paths(depth + 1, prefix + "1")

    lines = [f"State 1: {bits} -> state {rng.choice([1, 2, 3])}" for bits in paths(0, "")]
    if rng.random() < 0.5:
        rng.shuffle(lines)
    text = _output(lines)
    names = ("x", "y", "z")
    assert same(parse_output(text, names), reference(text, names))


def test_state_numbers_are_checked():
    text = _output(["State 1: XXX -> state 7"])
    with pytest.raises(BackendError, match="1 -> 7 names a state outside 0..3"):
        parse_output(text, ("x", "y", "z"))
    text = _output(["State 9: XXX -> state 1", "State 1: XXX -> state 2"])
    with pytest.raises(BackendError, match="9 -> 1 names a state outside 0..3"):
        parse_output(text, ("x", "y", "z"))
