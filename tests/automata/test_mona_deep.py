"""The MONA program writer on formulas nested deeper than Python's recursion limit."""

from __future__ import annotations

import shutil
import sys

import pytest

from lgts.automata.mona import mona_program, translate
from lgts.errors import BackendError
from lgts.logic import formula as F
from lgts.logic import parse

needs_mona = pytest.mark.skipif(shutil.which("mona") is None,
                                reason="the mona binary is not installed")

N = 10_000
a = F.Atom("a")


def _nest(unary: type, depth: int) -> F.Formula:
    node: F.Formula = a
    for _ in range(depth):
        node = unary(node)
    return node


def test_program_of_a_deep_next_chain():
    assert N > sys.getrecursionlimit()
    text, names = mona_program(_nest(F.Next, N))
    body = "".join(f"(({i} < max($)) & " for i in range(N)) + f"({N} in A0)" + ")" * N
    assert names == ("a",)
    assert text == f"m2l-str;\nvar2 A0;\n{body};\n"


def test_program_of_a_deep_eventually_chain_numbers_variables_outside_in():
    text, _ = mona_program(_nest(F.Eventually, N))
    body = text.splitlines()[2]
    assert body.startswith("(ex1 p0: (ex1 p1: (p0 <= p1 & (ex1 p2: (p1 <= p2 & ")
    assert body.endswith(f"(p{N - 1} in A0)" + ")" * (2 * N - 1) + ";")


def test_program_of_a_long_conjunction_is_flat():
    text, _ = mona_program(F.conjunction([F.Atom(f"x{i:04d}") for i in range(5000)]))
    body = text.splitlines()[-1]
    assert body == "(" + " & ".join(f"(0 in A{i})" for i in range(5000)) + ");"


def test_program_of_every_operator_is_unchanged():
    # What the recursive writer (before the explicit stack) printed for this formula.
    formula = parse("(a U X b) & (a R WX b) & (b W !a) & (a M F b) & G(a -> last) "
                    "& (a <-> end) & X X a")
    assert mona_program(formula)[0] == (
        "m2l-str;\nvar2 A0, A1;\n"
        "((ex1 p0: (((p0 < max($)) & (p0+1 in A1)) & (all1 p1: (p1 < p0 => (p1 in A0))))) & "
        "(all1 p2: (((p2 = max($)) | (p2+1 in A1)) | (ex1 p3: (p3 < p2 & (p3 in A0))))) & "
        "(all1 p4: ((p4 in A1) | (ex1 p5: (p5 <= p4 & (~(p5 in A0)))))) & "
        "(ex1 p6: (((p6 in A0) & (ex1 p8: (p6 <= p8 & (p8 in A1)))) & "
        "(all1 p7: (p7 < p6 => (ex1 p9: (p7 <= p9 & (p9 in A1))))))) & "
        "(all1 p10: ((p10 in A0) => (p10 = max($)))) & ((0 in A0) <=> false) & "
        "((0 < max($)) & ((1 < max($)) & (2 in A0))));\n"
    )


@pytest.mark.mona
@needs_mona
def test_mona_translates_a_formula_deeper_than_the_recursion_limit():
    assert translate(_nest(F.Not, 3000)).num_states == 3  # the DFA of `a`


@pytest.mark.mona
@needs_mona
def test_a_program_too_deep_for_monas_parser_is_a_clear_error():
    with pytest.raises(BackendError, match="mona's parser ran out of stack on the program, "
                                           "which nests 6001 parentheses deep"):
        translate(_nest(F.Not, 6000))
