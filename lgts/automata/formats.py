"""Automata as text: a readable listing, Graphviz DOT, HOA v1 and JSON (read back too).

Every writer takes an :class:`~lgts.automata.Automaton` and returns a string (JSON also
as a dict with :func:`to_json`); :func:`render` picks one by name. Guards are printed as
formulas of the project's own syntax (``lgts.logic.to_string`` of
:meth:`Automaton.guard_formula`, an irredundant DNF), except in HOA, whose labels are
Boolean expressions over AP indices.

HOA is a format for omega-automata. A finite-word DFA is written the way Spot writes
finite automata: ``Acceptance: 1 Inf(0)`` with the accepting states marked ``{0}``
(state-based acceptance), read as "a non-empty trace is accepted when its run ends in a
marked state". No ``acc-name: Buchi`` line is written, since the automaton is not meant
as a Büchi automaton; a HOA comment in the header says how to read it.

JSON layout (``"format": "lgts.dfa/1"``)::

    {"format": "lgts.dfa/1", "atoms": ["a", "b"], "initial": 0, "accepting": [2],
     "states": 3, "names": null,
     "transitions": [{"src": 0, "dst": 1, "guard": "a & !b"}, ...]}

:func:`from_json` reads that back (``format`` and ``names`` are optional; letters a
state has no transition for go to a rejecting sink).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from lgts.automata.automaton import Automaton
from lgts.automata.bdd import Function, manager
from lgts.errors import InputError, UnknownNameError
from lgts.logic import formula as F
from lgts.logic.printer import to_string
from lgts.validate import check_int

JSON_FORMAT = "lgts.dfa/1"


def guard_text(automaton: Automaton, guard: Function) -> str:
    """A guard as formula text (``true``, ``a & !b | c``)."""
    return to_string(automaton.guard_formula(guard))


def format_letter(letter: Iterable[str]) -> str:
    """A letter as ``{a, b}`` (atoms sorted; ``{}`` for the empty letter)."""
    return "{" + ", ".join(sorted(letter)) + "}"


def format_trace(trace: Sequence[Iterable[str]]) -> str:
    """A trace as ``{a} ; {} ; {a, b}``.

    Examples:
        >>> format_trace([{"b", "a"}, set()])
        '{a, b} ; {}'
    """
    return " ; ".join(format_letter(letter) for letter in trace)


# -- a numbering that depends on the language only ------------------------------------------
def least_letter(guard: Function, atoms: Sequence[str]) -> int:
    """The least letter of a satisfiable guard, as a bit mask (``atoms[0]`` the top bit).

    Letters are ordered as bit vectors over ``atoms`` (false before true), so the least
    letter of a guard does not depend on how the BDD manager orders its variables.
    """
    mgr = manager()
    support = mgr.support(guard)
    mask = 0
    n = len(atoms)
    for i, atom in enumerate(atoms):
        if atom not in support:
            continue
        low = mgr.bdd.let({atom: False}, guard)
        if low != mgr.false:
            guard = low
        else:
            guard = mgr.bdd.let({atom: True}, guard)
            mask |= 1 << (n - 1 - i)
    return mask


def canonical(automaton: Automaton) -> Automaton:
    """The same automaton with its states numbered by the language alone.

    States are numbered breadth-first from the initial state, each state's successors
    in the order of the least letter of their guards. Two minimal automata of one
    language (from different backends or processes) come out identical, so printed
    state numbers are reproducible. Unreachable states are dropped.

    Examples:
        >>> from lgts.automata import to_dfa
        >>> from lgts.logic import parse
        >>> dfa = canonical(to_dfa(parse("G !lava & F goal")))
        >>> [dfa.step(0, letter) for letter in ({"goal"}, {"lava"}, set())]
        [2, 1, 0]
    """
    a = automaton
    atoms = a.atoms
    numbering = {a.initial: 0}
    order = [a.initial]
    rows = []
    i = 0
    while i < len(order):
        row = sorted(a.out[order[i]], key=lambda item: least_letter(item[1], atoms))
        new_row = []
        for dst, guard in row:
            target = numbering.get(dst)
            if target is None:
                target = numbering[dst] = len(order)
                order.append(dst)
            new_row.append((target, guard))
        rows.append(tuple(new_row))
        i += 1
    names = tuple(a.state_name(q) for q in order) if a.names is not None else None
    accepting = frozenset(numbering[q] for q in order if q in a.accepting)
    return Automaton(atoms, 0, accepting, tuple(rows), names)


# -- text --------------------------------------------------------------------------------
def to_text(automaton: Automaton) -> str:
    """A readable listing: a summary line, then each state with its guarded transitions.

    Examples:
        >>> from lgts.automata import to_dfa
        >>> from lgts.logic import parse
        >>> print(to_text(to_dfa(parse("F a"))))
        DFA: 2 states, 1 atom (a), initial state 0, accepting states {1}
        state 0 (initial)
          !a -> 0
          a -> 1
        state 1 (accepting)
          true -> 1
        <BLANKLINE>
    """
    a = automaton
    n_atoms = len(a.atoms)
    atoms = f"{n_atoms} atom{'s' if n_atoms != 1 else ''}"
    if n_atoms:
        atoms += " (" + ", ".join(a.atoms) + ")"
    accepting = "{" + ", ".join(a.state_name(q) for q in sorted(a.accepting)) + "}"
    lines = [
        f"DFA: {a.num_states} state{'s' if a.num_states != 1 else ''}, {atoms}, "
        f"initial state {a.state_name(a.initial)}, accepting states {accepting}"
    ]
    for q in a.states:
        tags = [t for t, on in (("initial", q == a.initial), ("accepting", q in a.accepting)) if on]
        lines.append(f"state {a.state_name(q)}" + (f" ({', '.join(tags)})" if tags else ""))
        for dst, guard in _sorted_row(a, q):
            lines.append(f"  {guard_text(a, guard)} -> {a.state_name(dst)}")
    return "\n".join(lines) + "\n"


def _sorted_row(automaton: Automaton, state: int) -> list[tuple[int, Function]]:
    return sorted(automaton.out[state], key=lambda item: item[0])


# -- DOT ---------------------------------------------------------------------------------
def _dot_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(automaton: Automaton, name: str = "dfa") -> str:
    """Graphviz DOT: accepting states double circles, an arrow into the initial state.

    Examples:
        >>> from lgts.automata import to_dfa
        >>> from lgts.logic import parse
        >>> print(to_dot(to_dfa(parse("F a"))))
        digraph "dfa" {
          rankdir=LR;
          node [shape=circle];
          __start [shape=point, label=""];
          __start -> 0;
          0 [label="0"];
          1 [label="1", shape=doublecircle];
          0 -> 0 [label="!a"];
          0 -> 1 [label="a"];
          1 -> 1 [label="true"];
        }
        <BLANKLINE>
    """
    a = automaton
    lines = [
        f"digraph {_dot_string(name)} {{",
        "  rankdir=LR;",
        "  node [shape=circle];",
        '  __start [shape=point, label=""];',
        f"  __start -> {a.initial};",
    ]
    for q in a.states:
        shape = ", shape=doublecircle" if q in a.accepting else ""
        lines.append(f"  {q} [label={_dot_string(a.state_name(q))}{shape}];")
    for q in a.states:
        for dst, guard in _sorted_row(a, q):
            lines.append(f"  {q} -> {dst} [label={_dot_string(guard_text(a, guard))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


# -- HOA ---------------------------------------------------------------------------------
def _hoa_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _hoa_label(automaton: Automaton, guard: Function, index: Mapping[str, int]) -> str:
    mgr = manager()
    if guard == mgr.true:
        return "t"
    if guard == mgr.false:  # pragma: no cover - rows never hold false guards
        return "f"
    terms = []
    for cube in mgr.cubes(guard):
        literals = [
            f"{'' if value else '!'}{index[var]}"
            for var, value in sorted(cube.items(), key=lambda kv: index[kv[0]])
        ]
        terms.append("&".join(literals) if literals else "t")
    return " | ".join(terms)


def to_hoa(automaton: Automaton, name: str | None = None) -> str:
    """HOA v1 with state-based acceptance ``{0}`` on accepting states (see the module doc).

    Examples:
        >>> from lgts.automata import to_dfa
        >>> from lgts.logic import parse
        >>> print(to_hoa(to_dfa(parse("F a")), name="F a"))
        HOA: v1
        name: "F a"
        States: 2
        Start: 0
        AP: 1 "a"
        Acceptance: 1 Inf(0)
        properties: trans-labels explicit-labels state-acc deterministic complete
        /* finite-word automaton: a non-empty trace is accepted iff its run ends in a
           state marked {0} */
        --BODY--
        State: 0
        [!0] 0
        [0] 1
        State: 1 {0}
        [t] 1
        --END--
        <BLANKLINE>
    """
    a = automaton
    index = {atom: i for i, atom in enumerate(a.atoms)}
    lines = ["HOA: v1"]
    if name is not None:
        lines.append(f"name: {_hoa_string(name)}")
    lines += [
        f"States: {a.num_states}",
        f"Start: {a.initial}",
        f"AP: {len(a.atoms)}" + "".join(f" {_hoa_string(atom)}" for atom in a.atoms),
        "Acceptance: 1 Inf(0)",
        "properties: trans-labels explicit-labels state-acc deterministic complete",
        "/* finite-word automaton: a non-empty trace is accepted iff its run ends in a",
        "   state marked {0} */",
        "--BODY--",
    ]
    for q in a.states:
        header = f"State: {q}"
        if a.names is not None:
            header += f" {_hoa_string(a.state_name(q))}"
        if q in a.accepting:
            header += " {0}"
        lines.append(header)
        for dst, guard in _sorted_row(a, q):
            lines.append(f"[{_hoa_label(a, guard, index)}] {dst}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


# -- JSON --------------------------------------------------------------------------------
def to_json(automaton: Automaton) -> dict[str, Any]:
    """A JSON-ready dict (layout in the module docstring); :func:`from_json` reads it back.

    Examples:
        >>> from lgts.automata import to_dfa
        >>> from lgts.logic import parse
        >>> data = to_json(to_dfa(parse("F a")))
        >>> data["accepting"], data["transitions"][1]
        ([1], {'src': 0, 'dst': 1, 'guard': 'a'})
    """
    a = automaton
    return {
        "format": JSON_FORMAT,
        "atoms": list(a.atoms),
        "initial": a.initial,
        "accepting": sorted(a.accepting),
        "states": a.num_states,
        "names": list(a.names) if a.names is not None else None,
        "transitions": [
            {"src": q, "dst": dst, "guard": guard_text(a, guard)}
            for q in a.states
            for dst, guard in _sorted_row(a, q)
        ],
    }


def to_json_text(automaton: Automaton) -> str:
    """:func:`to_json` as indented JSON text."""
    return json.dumps(to_json(automaton), indent=2) + "\n"


def from_json(data: Any, *, file: str = "<json>") -> Automaton:
    """Rebuild an automaton from :func:`to_json` output.

    Args:
        data: the decoded JSON object.
        file: the name used in error messages.

    Raises:
        InputError: a missing or malformed key, a state out of range, a guard that is not
            a propositional formula, a guard over an atom not listed in ``atoms``, or two
            transitions of one state that overlap (the automaton must be deterministic).
    """
    if not isinstance(data, Mapping):
        raise InputError(f"{file}: expected a JSON object, got {type(data).__name__}")
    fmt = data.get("format", JSON_FORMAT)
    if fmt != JSON_FORMAT:
        raise InputError(f"{file}: unknown format {fmt!r}; expected {JSON_FORMAT!r}")
    atoms = _field(data, "atoms", list, file)
    if not all(isinstance(atom, str) and atom for atom in atoms):
        raise InputError(f"{file}: 'atoms' must be a list of non-empty strings, got {atoms!r}")
    states = check_int(f"{file}: 'states'", _field(data, "states", int, file), low=1)
    initial = _state(_field(data, "initial", int, file), states, file, "initial")
    accepting = [
        _state(q, states, file, f"accepting[{i}]")
        for i, q in enumerate(_field(data, "accepting", list, file))
    ]
    names = data.get("names")
    if names is not None:
        if not isinstance(names, list) or len(names) != states or not all(
            isinstance(n, str) for n in names
        ):
            raise InputError(f"{file}: 'names' must be null or a list of {states} strings")
    known = set(atoms)
    edges = []
    for i, item in enumerate(_field(data, "transitions", list, file)):
        where = f"{file}: transitions[{i}]"
        if not isinstance(item, Mapping):
            raise InputError(f"{where}: expected an object with src, dst, guard")
        try:
            src, dst, text = item["src"], item["dst"], item["guard"]
        except KeyError as err:
            raise InputError(f"{where}: missing key {err.args[0]!r}") from None
        src = _state(src, states, file, f"transitions[{i}].src")
        dst = _state(dst, states, file, f"transitions[{i}].dst")
        guard = _guard(text, where, known)
        edges.append((src, guard, dst))
    return Automaton.build(states, initial, accepting, edges, atoms=atoms, names=names)


def _field(data: Mapping[str, Any], key: str, kind: type, file: str) -> Any:
    if key not in data:
        raise InputError(f"{file}: missing key {key!r}")
    value = data[key]
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise InputError(f"{file}: {key!r} must be {_KIND_NAMES[kind]}, got {value!r}")
    return value


_KIND_NAMES = {int: "an integer", list: "a list", str: "a string"}


def _state(value: Any, states: int, file: str, where: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < states:
        raise InputError(f"{file}: {where} must be a state 0..{states - 1}, got {value!r}")
    return value


def _guard(text: Any, where: str, known: set[str]) -> F.Formula:
    from lgts.logic import parse

    if not isinstance(text, str):
        raise InputError(f"{where}: guard must be a string, got {text!r}")
    formula = parse(text, file=f"{where}.guard")
    if not F.is_propositional(formula):
        raise InputError(f"{where}: guard {text!r} is not propositional")
    for atom in sorted(F.atoms(formula)):
        if atom not in known:
            raise UnknownNameError("atom", atom, known, where=f"{where}: guard {text!r}")
    return formula


# -- by name -----------------------------------------------------------------------------
#: format name -> writer returning text
FORMATS: dict[str, Callable[[Automaton], str]] = {
    "text": to_text,
    "dot": to_dot,
    "hoa": to_hoa,
    "json": to_json_text,
}


def render(automaton: Automaton, fmt: str = "text", *, name: str | None = None) -> str:
    """The automaton in the format named ``fmt`` (``text``, ``dot``, ``hoa`` or ``json``).

    ``name`` titles the DOT graph and the HOA automaton.

    Raises:
        UnknownNameError: ``fmt`` is not a known format.
    """
    if fmt not in FORMATS:
        raise UnknownNameError("format", fmt, FORMATS)
    if fmt == "dot":
        return to_dot(automaton, name if name is not None else "dfa")
    if fmt == "hoa":
        return to_hoa(automaton, name)
    return FORMATS[fmt](automaton)
