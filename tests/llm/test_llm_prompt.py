from __future__ import annotations

import re

import pytest

from lgts.domain import list_domains, load_domain
from lgts.llm.answer import read_answer
from lgts.llm.prompt import build_prompt, format_lines, reprompt


@pytest.mark.parametrize("name", list_domains())
def test_prompt_is_deterministic_and_complete(name):
    domain = load_domain(name)
    text = build_prompt(domain)
    assert text == build_prompt(load_domain(name))
    assert f"Give {domain.n} distinct sequences" in text
    assert f"Answer with exactly {domain.n} lines" in text
    for entity in domain.entities:
        assert domain.shown(entity) in text
    for predicate in domain.predicates:
        assert f"- {domain.shown(predicate)}(x)" in text
    assert f"Start state: {domain.show(domain.start)}\n" in text
    assert f"Goal state: {domain.show(domain.goal)}\n" in text
    assert f"Never reach a state where {domain.show(domain.avoid)} holds." in text


def test_doorkey_prompt_text():
    text = build_prompt(load_domain("doorkey"), 2)
    assert "Entities: Key_1, Key_2, Door, OutsideRoom, Green_Goal, Lava\n" in text
    assert text.endswith(
        "Sequence 1: ['At(OutsideRoom)', 'STATE', ..., 'At(Green_Goal)']\n"
        "Sequence 2: ['At(OutsideRoom)', 'STATE', ..., 'At(Green_Goal)']\n"
        "where each STATE is a high-level state such as 'Holding(Key_1)' or "
        "'Holding(Key_1) & At(Key_1)'.\n")


def test_synonyms_prompt_hides_canonical_names():
    text = build_prompt(load_domain("doorkey_synonyms"))
    assert "Code_1, Code_2, Gate" in text
    assert not re.search(r"\bKey|\bDoor\b", text)


def test_types_in_prompt():
    text = build_prompt(load_domain("search_rescue"))
    assert "- Holding(x), where x is a tool (Key, Extinguisher)\n" in text
    assert "- Rescued(x), where x is a person (Survivor_1, Survivor_2)\n" in text


def test_n_override_and_long_format():
    text = build_prompt(load_domain("doorkey"), 6)
    assert "Give 6 distinct sequences" in text and "Sequence 6:" in text
    assert "Sequence 3:" not in text  # the middle rows are elided
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 1000\], got 0"):
        build_prompt(load_domain("doorkey"), 0)
    with pytest.raises(ValueError, match="got an integer of 23 digits"):
        build_prompt(load_domain("doorkey"), 99999999999999999999999)


def test_format_example_rows_are_readable_by_the_grammar():
    # The template rows hold placeholders, not atoms, except for start and goal.
    read = read_answer(format_lines(load_domain("doorkey"), 2))
    assert read.paths == [] and len(read.problems) == 2


def test_reprompt_names_problems():
    text = reprompt(load_domain("doorkey_synonyms"), 4, 0, ["path 1, state 2: bad"])
    assert text.startswith("Your answer had these problems:\n- path 1, state 2: bad\n")
    assert "I need 4 valid distinct sequences and have none so far" in text
    assert "beginning with At(OutsideRoom) and ending with At(Green_Goal)" in text
    assert reprompt(load_domain("doorkey"), 4, 3, []).startswith("Your answer had no problem")


def test_a_reprompt_lists_a_bounded_number_of_problems():
    from lgts.llm.prompt import MAX_LISTED_PROBLEMS

    problems = [f"path {i} repeats path 1; dropped" for i in range(2, 200_001)]
    text = reprompt(load_domain("doorkey"), 4, 1, problems)
    listed = [line for line in text.splitlines() if line.startswith("- ")]
    assert len(listed) == MAX_LISTED_PROBLEMS + 1
    assert listed[-1] == f"- ... and {len(problems) - MAX_LISTED_PROBLEMS} more problems"


def test_the_bounds_the_cli_repeats_are_the_librarys():
    import lgts.cli.propose as cli_propose
    from lgts.domain import MAX_PATHS
    from lgts.llm import openai_compat
    from lgts.llm.propose import MAX_ATTEMPTS, MAX_TEMPERATURE

    assert cli_propose.MAX_PATHS == MAX_PATHS
    assert cli_propose.MAX_ATTEMPTS == MAX_ATTEMPTS
    assert cli_propose.MAX_TEMPERATURE == MAX_TEMPERATURE
    assert cli_propose.MAX_RETRIES == openai_compat.MAX_RETRIES
    assert cli_propose.MAX_TOKENS == openai_compat.MAX_TOKENS
    from lgts.cli.render import MAX_SIZE
    from lgts.rl.validate import MAX_SIZE as TRAIN_MAX_SIZE

    assert MAX_SIZE == TRAIN_MAX_SIZE
