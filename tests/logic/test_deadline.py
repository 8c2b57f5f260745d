"""``parse(..., deadline=...)``: the same formulas, and a clean timeout past the deadline."""

from __future__ import annotations

import time

import pytest

from lgts.automata import to_dfa
from lgts.errors import BackendTimeout, SpecSyntaxError
from lgts.logic import parse

SPECS = ["G !At(Lava)", "X a", "F(a & X b) U c -> d", "a | b & c", "%dialect spot\nX a"]


@pytest.mark.parametrize("text", SPECS)
def test_same_formula_with_a_deadline(text):
    assert parse(text, deadline=time.monotonic() + 60) == parse(text)


def test_syntax_errors_are_the_same_with_a_deadline():
    for text in ("a & (b", "a & & b", "F"):
        with pytest.raises(SpecSyntaxError) as plain:
            parse(text)
        with pytest.raises(SpecSyntaxError) as timed:
            parse(text, deadline=time.monotonic() + 60)
        assert str(plain.value) == str(timed.value)


def test_a_passed_deadline_stops_a_long_parse():
    text = " & ".join(f"F(a{i} U b{i})" for i in range(5000))
    with pytest.raises(BackendTimeout, match="parsing ran past the time limit"):
        parse(text, deadline=time.monotonic() - 1)


def test_the_native_translation_stops_on_a_deep_spec():
    spec = parse("X " * 20000 + "a")
    with pytest.raises(BackendTimeout, match="native translation ran past its time limit"):
        to_dfa(spec, timeout=0.2)
