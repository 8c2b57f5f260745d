from __future__ import annotations

import random
import shutil
import time

import pytest

from lgts.automata import equivalent, to_dfa
from lgts.automata.bdd import manager
from lgts.automata.mona import (
    manager_order,
    mona_program,
    parse_output,
    run_mona,
    translate,
)
from lgts.errors import BackendError, BackendTimeout
from lgts.logic import conjunction, parse
from lgts.logic import formula as F
from tests.automata.ltlf_random import random_formula

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")

# What `mona -q -u -w` printed for the program of "a U b" (mona_program below).
A_U_B_OUTPUT = """
DFA for formula with free variables: A0 A1 
Initial state: 0
Accepting states: 3 
Rejecting states: 0 1 2 

Automaton has 4 states and 6 BDD-nodes
Transitions:
State 0: XX -> state 1
State 1: 00 -> state 2
State 1: 01 -> state 3
State 1: 10 -> state 1
State 1: 11 -> state 3
State 2: XX -> state 2
State 3: XX -> state 3
A counter-example of least length (1) is:
A0              X 0
A1              X 0
"""  # noqa: W291


# What `mona -q -u -xw` printed for the same program: MONA's external format, the table
# of the BDD nodes (variable position, low, high; -1 and a state for a leaf).
A_U_B_EXTERNAL = """MONA DFA
number of variables: 2
variables: A0 A1
orders: 2 2
states: 4
initial: 0
bdd nodes: 6
final: -1 -1 -1 1
behaviour: 0 1 5 3
bdd:
 -1 1 0
 0 4 2
 1 0 3
 -1 3 0
 1 5 3
 -1 2 0
end
"""


def test_program_maps_atoms_to_safe_names():
    text, names = mona_program(parse('Holding(Key_1) U "odd name" & last'))
    assert names == ("Holding(Key_1)", "odd name")
    assert text.startswith("m2l-str;\nvar2 A0, A1;\n")
    assert "Holding" not in text and "odd" not in text
    assert "max($)" in text


def test_program_declares_the_atoms_in_the_order_asked():
    text, names = mona_program(parse("F(a & X b) & G c"), order=("c", "a", "b"))
    assert names == ("a", "b", "c") and "var2 A2, A0, A1;\n" in text
    with pytest.raises(ValueError, match="not an order of the atoms"):
        mona_program(parse("a & b"), order=("a", "c"))


def test_manager_order_follows_the_shared_manager():
    formula = parse("G(zz_mona_order_1 -> F zz_mona_order_0)")
    order = manager_order(formula)  # declared here in the order they occur
    assert order == ["zz_mona_order_1", "zz_mona_order_0"]
    assert manager_order(parse("zz_mona_order_0 U zz_mona_order_1")) == order


def test_program_without_atoms_declares_none():
    text, names = mona_program(parse("F last"))
    assert names == () and "var2" not in text


def test_program_of_every_operator():
    text, _ = mona_program(parse("X a & WX b & (a R b) & (a W b) & (a M b) & G a & end"))
    assert text.count("ex1") == 3 and text.count("all1") == 4
    assert "false" in text


def test_parse_output_skips_the_dummy_state_and_rejects_the_empty_trace():
    dfa = parse_output(A_U_B_OUTPUT, ("a", "b"))
    assert dfa.initial == 4 and dfa.initial not in dfa.accepting
    assert dfa.accepts([{"b"}]) and dfa.accepts([{"a"}, {"a"}, {"b"}])
    assert not dfa.accepts([{"a"}]) and not dfa.accepts([set(), {"b"}])
    small = dfa.minimize()
    assert small.num_states == 3
    assert equivalent(small, to_dfa(parse("a U b"))) == (True, None)


def test_parse_output_reads_the_external_format_as_the_paths():
    paths, table = parse_output(A_U_B_OUTPUT, ("a", "b")), parse_output(A_U_B_EXTERNAL,
                                                                         ("a", "b"))
    assert table.out == paths.out and table.accepting == paths.accepting
    assert (table.initial, table.atoms) == (paths.initial, paths.atoms)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (A_U_B_EXTERNAL.replace("A1\n", "A1 A7\n"), "unknown variable 'A7'"),
        (A_U_B_EXTERNAL.replace("orders", "order"), "expected 'orders'"),
        (A_U_B_EXTERNAL.replace("bdd nodes: 6", "bdd nodes: 7"), "does not hold the 7 nodes"),
        (A_U_B_EXTERNAL.replace("final: -1 -1 -1 1", "final: -1 -1 1"), "3 final flags"),
        (A_U_B_EXTERNAL.replace("initial: 0", "initial: 2"), "initial state is 2"),
        (A_U_B_EXTERNAL.replace(" -1 3 0\n", " -1 9 0\n"), "node 3 leads to state 9"),
        (A_U_B_EXTERNAL.replace(" 1 0 3\n", " 0 0 3\n"), "is not a node of an ordered BDD"),
        (A_U_B_EXTERNAL.replace(" 1 0 3\n", " 1 0 8\n"), r"node 2 \(1 0 8\) is not a node"),
        (A_U_B_EXTERNAL.replace("behaviour: 0 1 5 3", "behaviour: 0 1 5 6"),
         "root outside its 6 BDD nodes"),
        (A_U_B_EXTERNAL.replace("states: 4", "states: x"), "invalid literal"),
        (A_U_B_EXTERNAL.replace("behaviour: 0 1 5 3", "behaviour: 1 1 5 3"),
         "state 0 leads to"),
    ],
    ids=["variable", "field", "count", "final", "initial", "leaf", "order", "child",
         "root", "number", "dummy"],
)
def test_parse_output_external_errors(text, message):
    with pytest.raises(BackendError, match=message):
        parse_output(text, ("a", "b"))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("nonsense", "cannot read mona's output"),
        (A_U_B_OUTPUT.replace("A1 \n", "A1 A7 \n"), "unknown variable 'A7'"),
        (A_U_B_OUTPUT.replace("State 1: 11", "State 1: 1"), "has 1 bits, expected 2"),
        (A_U_B_OUTPUT.replace("State 0: XX -> state 1", "State 0: 0X -> state 1\n"
                                                        "State 0: 1X -> state 2"),
         "state 0 leads to"),
    ],
    ids=["garbage", "variable", "bits", "dummy"],
)
def test_parse_output_errors(text, message):
    with pytest.raises(BackendError, match=message):
        parse_output(text, ("a", "b"))


def test_missing_binary_names_the_install_step():
    with pytest.raises(BackendError, match="apt-get install mona"):
        translate(parse("F a"), binary="lgts-no-such-mona")
    with pytest.raises(BackendError, match="apt-get install mona"):
        to_dfa(parse("F a"), backend="mona", binary="lgts-no-such-mona")


@pytest.mark.parametrize(
    "spec",
    ["F(a & X b)", "G a", "a U b", "a R b", "a W b", "a M b", "F last", "X[!] a", "WX a",
     "true", "false", "end", "last", "G(a -> X b)", "!a <-> b", "G F a", "F G a",
     "X X X last", 'G !"At(Lava)" & F(Holding(Key_1) & F At(Door))'],
)
@pytest.mark.mona
@needs_mona
def test_mona_matches_native(spec):
    formula = parse(spec)
    native, mona = to_dfa(formula), to_dfa(formula, backend="mona")
    assert equivalent(native, mona) == (True, None)
    assert mona.num_states == native.num_states  # both minimal, empty trace rejected
    assert mona.atoms == native.atoms


@pytest.mark.mona
@needs_mona
def test_timeout_kills_mona():
    spec = conjunction(F.Eventually(F.Atom(f"a{i}")) for i in range(18))
    start = time.monotonic()
    with pytest.raises(BackendTimeout, match="time limit of 0.3 s"):
        translate(spec, timeout=0.3)
    assert time.monotonic() - start < 5


@pytest.mark.mona
@needs_mona
def test_memory_limit_is_a_backend_error():
    spec = conjunction(F.Eventually(F.Atom(f"a{i}")) for i in range(18))
    with pytest.raises(BackendError, match="memory limit 8 MiB"):
        translate(spec, memory_mb=8, timeout=60)


@pytest.mark.mona
@needs_mona
def test_mona_error_is_a_backend_error():
    with pytest.raises(BackendError, match="mona failed"):
        run_mona("m2l-str;\nthis is not mona;\n")
    with pytest.raises(BackendError, match="mona failed"):
        run_mona("m2l-str;\nthis is not mona;\n", external=True)


def _union_of_cubes(text: str, names: tuple[str, ...]) -> list[dict[int, object]]:
    """MONA's transitions read the way ``parse_output`` read them before: per line, the
    conjunction of its literals, united per target (the reference of the tests below)."""
    import re

    mgr = manager()
    free = re.search(r"^DFA for formula with free variables:(.*)$", text, re.M).group(1)
    atoms = [names[int(v[1:])] for v in free.split()]
    rows: dict[int, dict[int, object]] = {}
    for src, bits, dst in re.findall(r"^State (\d+): ([01X]*) -> state (\d+)\s*$", text,
                                     re.M):
        guard = mgr.true
        for atom, bit in zip(atoms, bits):
            if bit != "X":
                guard = guard & (mgr.atom(atom) if bit == "1" else ~mgr.atom(atom))
        row = rows.setdefault(int(src), {})
        row[int(dst)] = row[int(dst)] | guard if int(dst) in row else guard
    return [rows[q] for q in sorted(rows)]


def _rows(dfa) -> list[dict[int, object]]:
    return [dict(row) for row in dfa.out[:-1]]  # the last state is the fresh initial one


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.mona
@needs_mona
def test_parse_output_builds_the_guards_of_the_union_of_cubes(seed):
    # The decision diagram rebuilt from the paths gives the very guards (canonical BDDs)
    # that uniting the cubes of the lines gives, on MONA's output of random formulas.
    rng = random.Random(9100 + seed)
    formula = random_formula(rng, rng.randint(3, 9), atoms=("a", "b", "c", "d", "e"))
    program, names = mona_program(formula)
    text = run_mona(program, timeout=60)
    paths = parse_output(text, names)
    assert _rows(paths) == _union_of_cubes(text, names)
    # MONA's external format (the table of BDD nodes) gives the very same automaton.
    table = parse_output(run_mona(program, timeout=60, external=True), names)
    assert table.out == paths.out and table.accepting == paths.accepting
    # Declared in another order, MONA's BDDs test the variables in another order (and
    # number the states otherwise): the same language, with the very same guards.
    program, _ = mona_program(formula, order=names[::-1])
    small = paths.minimize()
    for external in (False, True):
        other = parse_output(run_mona(program, timeout=60, external=external), names)
        other = other.minimize()
        assert equivalent(other, small) == (True, None)
        assert {g for _, g, _ in other.transitions()} == {g for _, g, _ in small.transitions()}


def test_parse_output_reads_lines_out_of_order_as_cubes():
    # Lines that are not the paths of a decision tree in MONA's order (shuffled,
    # overlapping or repeated) still give the union of their cubes.
    shuffled = A_U_B_OUTPUT.replace("State 1: 00 -> state 2\nState 1: 01 -> state 3\n",
                                    "State 1: 01 -> state 3\nState 1: 00 -> state 2\n")
    assert shuffled != A_U_B_OUTPUT
    repeated = A_U_B_OUTPUT.replace("State 2: XX -> state 2",
                                    "State 2: XX -> state 2\nState 2: 0X -> state 2")
    two_spellings = A_U_B_OUTPUT.replace("State 1: 11 -> state 3", "State 1: 11 -> state 03")
    for text in (shuffled, repeated, two_spellings):
        dfa = parse_output(text, ("a", "b"))
        assert _rows(dfa) == _union_of_cubes(text, ("a", "b"))
        assert equivalent(dfa.minimize(), to_dfa(parse("a U b"))) == (True, None)
