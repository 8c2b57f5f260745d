"""The prompt f_p(Σ, n) and the reprompt messages.

The prompt is deterministic: the same domain and n give the same text, byte for byte.
It follows the shape the paper describes: the task sentence, the entities and
predicates, the start and the goal, a request for n distinct sequences of high-level
states, and a strict output format (one ``Sequence i: [...]`` line per path). All
names are the ones shown to the LLM (synonyms applied).
"""

from __future__ import annotations

from collections.abc import Sequence

from lgts.domain import MAX_PATHS, Domain
from lgts.logic import formula as F
from lgts.validate import check_int

#: The most problems a reprompt lists; the rest are counted ("... and 9 more").
MAX_LISTED_PROBLEMS = 20


def _example_atoms(domain: Domain) -> list[str]:
    """Two atoms for the format example: not the start's, goal's or avoid's atoms."""
    used = F.atoms(domain.start) | F.atoms(domain.goal) | F.atoms(domain.avoid)
    picked: list[F.Atom] = []
    for atom in domain.atoms():
        if atom.name in used:
            continue
        if picked and atom.predicate == picked[0].predicate:
            continue
        picked.append(atom)
        if len(picked) == 2:
            break
    return [domain.show(atom) for atom in picked]


def _predicate_lines(domain: Domain) -> list[str]:
    lines = []
    for pred in domain.predicates:
        shown = domain.shown(pred)
        if pred not in domain.types:
            lines.append(f"- {shown}(x), where x is any entity")
            continue
        parts = []
        for entry in domain.type_entries[pred]:
            if entry in domain.entity_types:
                members = ", ".join(domain.shown(e) for e in domain.entity_types[entry])
                parts.append(f"a {entry} ({members})")
            else:
                parts.append(domain.shown(entry))
        lines.append(f"- {shown}(x), where x is {' or '.join(parts)}")
    return lines


def format_lines(domain: Domain, n: int) -> str:
    """The strict output format the prompt and every reprompt ask for."""
    start, goal = domain.show(domain.start), domain.show(domain.goal)
    def row(i: int) -> str:
        return f"Sequence {i}: ['{start}', 'STATE', ..., '{goal}']"

    if n > 3:
        return "\n".join([row(1), row(2), "...", row(n)])
    return "\n".join(row(i) for i in range(1, n + 1))


def build_prompt(domain: Domain, n: int | None = None) -> str:
    """Return the prompt f_p(Σ, n) for ``domain``.

    Args:
        domain: the symbolic information Σ.
        n: the number of distinct paths to ask for; the domain's n by default.

    Examples:
        >>> from lgts.domain import load_domain
        >>> text = build_prompt(load_domain("doorkey_synonyms"))
        >>> "Code_1" in text, "Key_1" in text
        (True, False)
    """
    n = domain.n if n is None else n
    check_int("n", n, low=1, high=MAX_PATHS)
    entities = ", ".join(domain.shown(e) for e in domain.entities)
    examples = _example_atoms(domain)
    sequences = "sequence" if n == 1 else f"{n} distinct sequences"
    lines = [
        "You are helping a reinforcement-learning agent plan a task as a sequence of "
        "high-level states.",
        "",
        f"Task: {' '.join(domain.sentence.split())}",
        "",
        f"Entities: {entities}",
        "Predicates:",
        *_predicate_lines(domain),
        "A ground atom applies a predicate to an entity, such as "
        f"{examples[0] if examples else domain.show(domain.start)}. A high-level state is "
        "one ground atom, or several ground atoms that hold together joined by ' & '.",
        "",
        f"Start state: {domain.show(domain.start)}",
        f"Goal state: {domain.show(domain.goal)}",
    ]
    if not isinstance(domain.avoid, F.FalseF):
        lines.append(f"Never reach a state where {domain.show(domain.avoid)} holds.")
    lines += [
        "",
        f"Give {sequences} of high-level states that lead from the start state to the "
        "goal state. Every sequence begins with the start state and ends with the goal "
        "state. Use only the entities and predicates above.",
        "",
        f"Answer with exactly {n} line{'s' if n > 1 else ''} and nothing else, one "
        "sequence per line, in this format:",
        format_lines(domain, n),
    ]
    if len(examples) == 2:
        lines.append(
            f"where each STATE is a high-level state such as '{examples[0]}' or "
            f"'{examples[0]} & {examples[1]}'."
        )
    else:
        lines.append("where each STATE is a high-level state.")
    return "\n".join(lines) + "\n"


def reprompt(domain: Domain, n: int, valid: int, problems: Sequence[str]) -> str:
    """The message sent after an answer that gave fewer than ``n`` valid distinct paths.

    It names what was wrong (the problems, in the names the LLM was shown) and asks
    again in the same strict format.

    Examples:
        >>> from lgts.domain import load_domain
        >>> print(reprompt(load_domain("doorkey"), 4, 3, ["path 2: no"]).splitlines()[1])
        - path 2: no
    """
    lines = []
    if problems:
        lines.append("Your answer had these problems:")
        lines += [f"- {problem}" for problem in list_problems(problems)]
    else:
        lines.append("Your answer had no problem I could name, but too few sequences.")
    have = "none" if valid == 0 else str(valid)
    lines += [
        "",
        f"I need {n} valid distinct sequences and have {have} so far. Answer again with "
        f"all {n} sequences, each beginning with {domain.show(domain.start)} and ending "
        f"with {domain.show(domain.goal)}, using only the entities and predicates given, "
        "one sequence per line and nothing else, in this format:",
        format_lines(domain, n),
    ]
    return "\n".join(lines) + "\n"


def list_problems(problems: Sequence[str], limit: int = MAX_LISTED_PROBLEMS) -> list[str]:
    """The first ``limit`` problems, then one line counting the others.

    Examples:
        >>> list_problems(["a", "b", "c"], limit=2)
        ['a', 'b', '... and 1 more problem']
    """
    shown = list(problems[:limit])
    rest = len(problems) - len(shown)
    if rest > 0:
        shown.append(f"... and {rest} more problem{'s' if rest != 1 else ''}")
    return shown


__all__ = ["MAX_LISTED_PROBLEMS", "build_prompt", "format_lines", "list_problems", "reprompt"]
