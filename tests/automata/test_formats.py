from __future__ import annotations

import json
import random
import re

import pytest

from lgts.automata import Automaton, equivalent, to_dfa
from lgts.automata.formats import (
    FORMATS,
    canonical,
    format_trace,
    from_json,
    render,
    to_dot,
    to_hoa,
    to_json,
    to_json_text,
    to_text,
)
from lgts.errors import InputError, SpecSyntaxError, UnknownNameError
from lgts.logic import parse
from tests.automata.explicit import letters, random_dfa, words

SPECS = [
    "G !lava & F goal",
    "F(a & X b)",
    "a U b | G c",
    'G !"At(Lava)" & F Holding(Key_1)',
    "true",
    "false",
]


def _same_structure(a: Automaton, b: Automaton) -> bool:
    if (a.atoms, a.initial, a.accepting, a.num_states) != (b.atoms, b.initial, b.accepting,
                                                           b.num_states):
        return False
    return all(sorted(a.out[q], key=lambda x: x[0]) == sorted(b.out[q], key=lambda x: x[0])
               for q in a.states)


@pytest.mark.parametrize("spec", SPECS, ids=SPECS)
def test_json_round_trip(spec):
    dfa = to_dfa(parse(spec))
    data = json.loads(to_json_text(dfa))
    back = from_json(data)
    assert _same_structure(dfa, back)
    assert equivalent(dfa, back) == (True, None)
    assert to_json(back) == data


@pytest.mark.parametrize("seed", range(10))
def test_json_round_trip_random(seed):
    dfa = random_dfa(random.Random(seed), atoms=("a", "Holding(Key_1)"))
    back = from_json(json.loads(json.dumps(to_json(dfa))))
    assert _same_structure(dfa, back)


def test_json_keeps_names_and_completes_with_a_sink():
    data = {"atoms": ["a"], "initial": 0, "accepting": [1], "states": 2,
            "names": ["start", "done"],
            "transitions": [{"src": 0, "dst": 1, "guard": "a"},
                            {"src": 1, "dst": 1, "guard": "true"}]}
    dfa = from_json(data)
    assert dfa.num_states == 3 and dfa.names == ("start", "done", "sink")
    assert dfa.accepts([{"a"}]) and not dfa.accepts([set()])
    assert to_json(dfa)["names"] == ["start", "done", "sink"]


def _good():
    return to_json(to_dfa(parse("F a")))


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        (lambda d: d.pop("initial"), InputError, "missing key 'initial'"),
        (lambda d: d.update(format="other/2"), InputError, "unknown format 'other/2'"),
        (lambda d: d.update(states=0), InputError, "'states' must be an integer >= 1"),
        (lambda d: d.update(states="2"), InputError, "'states' must be an integer"),
        (lambda d: d.update(initial=7), InputError, r"initial must be a state 0\.\.1, got 7"),
        (lambda d: d.update(accepting=[True]), InputError, "accepting\\[0\\]"),
        (lambda d: d["transitions"][0].update(dst=-1), InputError, r"transitions\[0\]\.dst"),
        (lambda d: d["transitions"][1].pop("guard"), InputError, "missing key 'guard'"),
        (lambda d: d["transitions"][1].update(guard="a &"), SpecSyntaxError,
         r"transitions\[1\]\.guard:1:4"),
        (lambda d: d["transitions"][1].update(guard="F a"), InputError, "not propositional"),
        (lambda d: d["transitions"][1].update(guard="aa"), UnknownNameError,
         "unknown atom 'aa'; did you mean 'a'"),
        (lambda d: d["transitions"].append({"src": 0, "dst": 0, "guard": "a"}), InputError,
         "not deterministic"),
        (lambda d: d.update(names=["x"]), InputError, "'names' must be null or a list of 2"),
        (lambda d: d.update(atoms=[1]), InputError, "'atoms' must be a list of non-empty"),
    ],
    ids=["missing", "format", "no-states", "states-type", "initial", "accepting", "dst",
         "guard-key", "guard-syntax", "temporal", "unknown-atom", "overlap", "names", "atoms"],
)
def test_json_errors(change, error, message):
    data = _good()
    change(data)
    with pytest.raises(error, match=message):
        from_json(data, file="dfa.json")


def test_json_not_an_object():
    with pytest.raises(InputError, match="expected a JSON object, got list"):
        from_json([1, 2])


def test_text():
    text = to_text(to_dfa(parse("G !lava & F goal")))
    assert text.splitlines()[0] == ("DFA: 3 states, 2 atoms (goal, lava), initial state 0, "
                                    "accepting states {2}")
    assert "state 0 (initial)" in text and "state 2 (accepting)" in text
    assert "  goal & !lava -> 2" in text


def test_dot():
    dot = to_dot(to_dfa(parse('F "say \\"hi\\""')), name='my "spec"')
    assert dot.startswith('digraph "my \\"spec\\"" {')
    assert "shape=doublecircle" in dot
    assert '[label="\\"say \\\\\\"hi\\\\\\"\\""]' in dot
    assert dot.rstrip().endswith("}")


def _hoa_eval(label: str, letter: frozenset[str], aps: list[str]) -> bool:
    if label == "t":
        return True
    for cube in label.split(" | "):
        ok = True
        for literal in cube.split("&"):
            negated = literal.startswith("!")
            value = aps[int(literal.lstrip("!"))] in letter
            ok = ok and (value != negated)
        if ok:
            return True
    return False


def _read_hoa(text: str):
    """A tiny reader of what to_hoa writes: header fields, marks and labelled edges."""
    header, body = text.split("--BODY--\n")
    assert body.rstrip().endswith("--END--")
    aps = re.findall(r'"((?:[^"\\]|\\.)*)"', re.search(r"^AP: .*$", header, re.M).group(0))
    aps = [a.replace('\\"', '"').replace("\\\\", "\\") for a in aps]
    start = int(re.search(r"^Start: (\d+)$", header, re.M).group(1))
    states = int(re.search(r"^States: (\d+)$", header, re.M).group(1))
    marked, edges, current = set(), {}, None
    for line in body.splitlines():
        if line.startswith("State: "):
            current = int(line.split()[1])
            edges[current] = []
            if line.endswith("{0}"):
                marked.add(current)
        elif line.startswith("["):
            label, dst = line[1:].split("] ")
            edges[current].append((label, int(dst)))
    return aps, start, states, marked, edges


@pytest.mark.parametrize("spec", SPECS, ids=SPECS)
def test_hoa(spec):
    dfa = to_dfa(parse(spec))
    text = to_hoa(dfa, name=spec)
    assert text.startswith("HOA: v1\n")
    assert "Acceptance: 1 Inf(0)" in text and "acc-name" not in text
    aps, start, states, marked, edges = _read_hoa(text)
    assert aps == list(dfa.atoms) and start == dfa.initial and states == dfa.num_states
    assert marked == set(dfa.accepting)

    def run(trace):
        q = start
        for letter in trace:
            (q,) = [dst for label, dst in edges[q] if _hoa_eval(label, letter, aps)]
        return q in marked

    for trace in words(dfa.atoms, 2):
        assert run(trace) == dfa.accepts(trace)
    for q in range(states):  # labels of a state are disjoint and cover every letter
        for letter in letters(dfa.atoms):
            assert sum(_hoa_eval(lab, letter, aps) for lab, _ in edges[q]) == 1


def test_render_by_name():
    dfa = to_dfa(parse("F a"))
    assert set(FORMATS) == {"text", "dot", "hoa", "json"}
    assert render(dfa, "text") == to_text(dfa)
    assert render(dfa, "dot", name="x").startswith('digraph "x"')
    assert 'name: "x"' in render(dfa, "hoa", name="x")
    assert json.loads(render(dfa, "json"))["states"] == 2
    with pytest.raises(UnknownNameError, match="unknown format 'hao'; did you mean 'hoa'"):
        render(dfa, "hao")


def test_format_trace():
    assert format_trace([{"b", "a"}, set(), {"c"}]) == "{a, b} ; {} ; {c}"


def _permuted(dfa: Automaton, rng: random.Random) -> Automaton:
    order = list(dfa.states)
    rng.shuffle(order)
    new = {q: i for i, q in enumerate(order)}
    out = [None] * dfa.num_states
    for q in dfa.states:
        row = [(new[d], g) for d, g in dfa.out[q]]
        rng.shuffle(row)
        out[new[q]] = tuple(row)
    return Automaton(dfa.atoms, new[dfa.initial], frozenset(new[q] for q in dfa.accepting),
                     tuple(out))


@pytest.mark.parametrize("seed", range(10))
def test_canonical_numbering_ignores_state_order(seed):
    rng = random.Random(seed)
    dfa = random_dfa(rng, atoms=("a", "b", "c")).minimize()
    shuffled = _permuted(dfa, rng)
    assert to_text(canonical(shuffled)) == to_text(canonical(dfa))
    assert equivalent(canonical(dfa), dfa) == (True, None)
    assert canonical(dfa).initial == 0


def test_canonical_orders_successors_by_least_letter():
    dfa = canonical(to_dfa(parse("G !lava & F goal")))
    assert [dfa.step(0, letter) for letter in (set(), {"lava"}, {"goal"})] == [0, 1, 2]
