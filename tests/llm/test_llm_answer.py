from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lgts.domain import load_domain
from lgts.errors import SpecSyntaxError
from lgts.llm.answer import parser, read_answer, read_path_text, read_state
from lgts.llm.check import judge_answer
from lgts.logic import Atom, Not, parse
from lgts.logic.printer import to_string

ANSWERS = Path(__file__).parent / "answers"

S, K1, K2, D, G = "At(OutsideRoom)", "Holding(Key_1)", "Holding(Key_2)", "Unlocked(Door)", \
    "At(Green_Goal)"
K1D, K2D = "Holding(Key_1) & At(Door)", "Holding(Key_2) & At(Door)"
SR_GOAL = "Extinguished(Fire) & Rescued(Survivor_1) & Rescued(Survivor_2)"

#: fixture -> (domain, the valid paths, the problems, in order)
EXPECTED = {
    "sequence_lists.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G], [S, D, G], [S, K2, G]], []),
    "numbered_arrows.txt": ("doorkey", [
        [S, K1, D, G], [S, K2, D, G], [S, K1, "At(Door)", D, G], [S, K2, "At(Door)", D, G]], []),
    "unicode_arrows.txt": ("doorkey", [[S, K1, D, G], [S, K2D, D, G], [S, K1D, G], [S, K2, G]],
                           []),
    "json_fence.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G], [S, K1D, D, G], [S, K2D, D, G]],
                       []),
    "bullets_commas.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G], [S, K2D, D, G], [S, D, G]],
                           []),
    "per_line_states.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G], [S, K2D, G]], []),
    "markdown_backticks.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G], [S, K1D, G]], []),
    "commas_in_arrow_states.txt": ("doorkey", [
        [S, K2D, D, G], [S, K1D, "At(Door) & Unlocked(Door)", G], [S, K1D, G]], []),
    "python_multiline.txt": ("doorkey", [[S, K1, D, G], [S, K2, G]], []),
    "nested_lists.txt": ("doorkey", [[S, K2D, D, G], [S, K1, G], [S, K1D, G], [S, K2D, G]], []),
    "crlf.txt": ("doorkey", [[S, K1, G], [S, K2, G]], []),
    "crlf_and_chatter.txt": ("doorkey", [[S, K1, D, G], [S, K2, D, G]], []),
    "unknown_names.txt": ("doorkey", [[S, K1, D, G]], [
        "path 1, state 2: unknown predicate 'Holds'; did you mean 'Holding'?",
        "path 2, state 2: unknown entity 'Key_3'; did you mean 'Key_2'?",
        "path 3, state 3: unknown predicate 'Opened'; the predicates are Holding, At, Unlocked",
    ]),
    "wrong_start_goal.txt": ("doorkey", [[S, K1, D, G]], [
        "path 1, state 1: a path must begin with the start state At(OutsideRoom); "
        "got Holding(Key_1)",
        "path 2, state 3: the last state must satisfy the goal At(Green_Goal); "
        "got Unlocked(Door)",
        "path 3, state 2: At(Lava) must be avoided (the avoid condition is At(Lava))",
        "path 5 repeats path 4; dropped",
        "path 6: a path needs at least two states, the start and the goal; got 1",
        "path 7: cannot read \"['At(OutsideRoom)', 'Holding(Key_2' 'At(Green_Goal)']\" "
        "(line 7): unexpected token \"'\" at column 47",
    ]),
    "synonyms.txt": ("doorkey_synonyms", [[S, K1, D, G], [S, K2D, D, G]], [
        "path 3, state 2: unknown entity 'Code_3'; did you mean 'Code_2'?",
        "path 3, state 3: unknown entity 'Gates'; did you mean 'Gate'?",
    ]),
    "search_rescue.txt": ("search_rescue", [[
        S, "Holding(Key)", "Unlocked(Door)", "Holding(Extinguisher)", "Extinguished(Fire)",
        "Rescued(Survivor_1)", SR_GOAL]], [
        f"path 2, state 7: the last state must satisfy the goal {SR_GOAL}; "
        "got Rescued(Survivor_2)",
        "path 3, state 4: Holding(Door) is not an atom of this domain: Holding takes Key, "
        "Extinguisher",
        "path 4, state 4: At(Fire) must be avoided (the avoid condition is At(Fire))",
    ]),
}


def test_every_fixture_has_an_expectation():
    assert sorted(p.name for p in ANSWERS.glob("*.txt")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED), ids=sorted(EXPECTED))
def test_answer_fixture(name):
    domain_name, paths, problems = EXPECTED[name]
    text = (ANSWERS / name).read_bytes().decode("utf-8")
    result = judge_answer(text, load_domain(domain_name))
    assert [[to_string(s) for s in p] for p in result.valid] == paths
    assert result.problems == problems


def test_atoms_are_the_ltlf_atoms():
    read = read_answer("Sequence 1: ['At(OutsideRoom)', 'Holding(Key_1) & !At(Lava)']")
    first, second = read.paths[0].states
    assert first == (parse("At(OutsideRoom)"),)
    assert second == (Atom("Holding(Key_1)"), Not(Atom("At(Lava)")))
    assert second[0] is not None and second[0] == parse("Holding(Key_1)")


def test_grammar_imports_ltlf_terminals():
    names = {t.name for t in parser().terminals}
    assert {"NAME", "AND", "NOT", "IMPLIES"} <= names
    assert any(rule.origin.name.startswith("ltlf__") for rule in parser().rules)


@pytest.mark.parametrize("text,states", [
    ("['A(x)', 'B(y)']", [["A(x)"], ["B(y)"]]),
    ("[A(x), B(y) & C(z)]", [["A(x)"], ["B(y)", "C(z)"]]),
    ("A(x) -> B(y), C(z)", [["A(x)"], ["B(y)", "C(z)"]]),
    ("A(x), B(y), C(z)", [["A(x)"], ["B(y)"], ["C(z)"]]),
    ("'A(x), B(y)' -> C(z)", [["A(x)", "B(y)"], ["C(z)"]]),
    ("[\"A(x) ∧ B(y)\", 'C(z)']", [["A(x)", "B(y)"], ["C(z)"]]),
    ("A(x) and not B(y) → C(z)", [["A(x)", "!B(y)"], ["C(z)"]]),
    ("A(x) AND NOT B(y) -> C(z)", [["A(x)", "!B(y)"], ["C(z)"]]),
    ("[A(x) -> B(y) -> C(z)]", [["A(x)"], ["B(y)"], ["C(z)"]]),
    ("{A(x), B(y)} ⟶ {C(z)}", [["A(x)", "B(y)"], ["C(z)"]]),
    ("A(x) & A(x) -> B(y)", [["A(x)"], ["B(y)"]]),
    ("Near(a, b) -> C(z)", [["Near(a, b)"], ["C(z)"]]),
    ("‘A(x)’ → “B(y)”", [["A(x)"], ["B(y)"]]),
], ids=["quoted-list", "bare-list", "arrow-commas", "bare-commas", "quoted-commas",
        "unicode-and", "not-word", "caps-words", "arrows-in-list", "sets", "dedup-literal",
        "binary", "smart-quotes"])
def test_path_shapes(text, states):
    got = read_path_text(text)
    assert [[to_string(lit) for lit in state] for state in got] == states


def test_read_state():
    assert read_state("Holding(Key_2) & At(Door)") == (Atom("Holding(Key_2)"), Atom("At(Door)"))
    with pytest.raises(SpecSyntaxError, match="x.json: key 'paths':1:"):
        read_state("Holding(Key_2) ->", file="x.json: key 'paths'")


def test_chatter_only_answer_has_no_paths():
    read = read_answer("I cannot help with that.\nThe goal is At(Green_Goal).\n")
    assert read.paths == [] and read.problems == []


def test_lone_states_join_only_after_list_markers():
    text = "Start: At(OutsideRoom)\nGoal: At(Green_Goal)\n"
    assert read_answer(text).paths == []
    text = "- At(OutsideRoom)\n- Holding(Key_1)\n- At(Green_Goal)\n"
    (path,) = read_answer(text).paths
    assert (path.line, path.index, len(path.states)) == (1, 1, 3)


def test_labelled_one_state_path_is_reported():
    result = judge_answer("Sequence 1: At(OutsideRoom)\n", load_domain("doorkey"))
    assert result.problems == [
        "path 1: a path needs at least two states, the start and the goal; got 1"]


def test_empty_and_pathless_answers():
    domain = load_domain("doorkey")
    assert judge_answer("  \n", domain).problems == ["the answer was empty"]
    (problem,) = judge_answer("Sorry, I do not know.", domain).problems
    assert problem.startswith("no sequence found in the answer")


# -- property: every rendering the grammar claims to read reads back ------------------
_ATOMS = [a.name for a in load_domain("doorkey_distractors").atoms()]
_states = st.lists(st.sampled_from(_ATOMS), min_size=1, max_size=3, unique=True)
_paths = st.lists(_states, min_size=2, max_size=6)


def _render(path, style, join, arrow, quote):
    if style == "quoted-list":
        return "[" + ", ".join(quote + join.join(s) + quote for s in path) + "]"
    if style == "bare-list":
        return "[" + ", ".join((" & " if join == ", " else join).join(s) for s in path) + "]"
    if style == "nested":
        return "[" + ", ".join("[" + ", ".join(f"{quote}{a}{quote}" for a in s) + "]"
                               for s in path) + "]"
    if style == "commas":
        return ", ".join((" & " if join == ", " else join).join(s) for s in path)
    return arrow.join(join.join(s) for s in path)


@settings(max_examples=150, deadline=None)
@given(
    paths=st.lists(_paths, min_size=1, max_size=4),
    style=st.sampled_from(["quoted-list", "bare-list", "nested", "commas", "arrows"]),
    join=st.sampled_from([" & ", " and ", " ∧ ", ", ", " && "]),
    arrow=st.sampled_from([" -> ", " → ", " => ", " --> ", " ⇒ "]),
    quote=st.sampled_from(["'", '"', "`"]),
    marker=st.sampled_from(["Sequence {i}: ", "{i}. ", "- ", "Path {i} - ", ""]),
)
def test_renderings_read_back(paths, style, join, arrow, quote, marker):
    lines = ["Here are the sequences:", ""]
    lines += [marker.format(i=i) + _render(p, style, join, arrow, quote)
              for i, p in enumerate(paths, 1)]
    read = read_answer("\n".join(lines) + "\n")
    assert read.problems == []
    got = [[[to_string(lit) for lit in state] for state in p.states] for p in read.paths]
    assert got == paths


def test_deeply_negated_state_reads_without_recursion():
    from lgts.logic import formula as F

    state = read_state("!" * 3000 + "a")
    depth, node = 0, state[0]
    while isinstance(node, F.Not):
        depth, node = depth + 1, node.arg
    assert depth == 3000 and node == F.Atom("a")


# -- bounded work ------------------------------------------------------------------------

def test_an_answer_over_the_size_limit_is_an_error():
    from lgts.errors import InputError
    from lgts.llm.answer import MAX_ANSWER_CHARS

    with pytest.raises(InputError, match="more than the limit of 200,000"):
        read_answer("x" * (MAX_ANSWER_CHARS + 1))


def test_a_long_unreadable_line_is_parsed_a_bounded_number_of_times(monkeypatch):
    # Before the bound, every later atom of a line that did not parse started another
    # parse of the rest of the line: quadratic in its length.
    import lgts.llm.answer as answer

    calls = []
    real = answer._parse
    monkeypatch.setattr(answer, "_parse", lambda text, *a, **k: (calls.append(len(text)),
                                                                 real(text, *a, **k))[1])
    line = "At(A) x " * 5000
    read = read_answer(line)
    assert len(read.problems) == 1 and len(calls) <= 1 + answer.MAX_RESCUES
    assert sum(calls) <= 3 * len(line)
    assert len(read.problems[0]) < 300  # the segment is quoted shortened


def test_chatter_before_a_path_is_still_rescued():
    read = read_answer("Key_2 works too, e.g. At(A) -> Holding(K) -> At(G) (")
    assert [len(p.states) for p in read.paths] == [3]
