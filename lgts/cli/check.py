"""``lgts check``: does a trace satisfy an LTLf spec? Asked of the DFA and of the semantics."""

from __future__ import annotations

import argparse
import sys
from typing import Any

#: exit status when the DFA and the direct semantics disagree (a bug, never bad input)
DISAGREE = 3


def register(sub: Any) -> None:
    """Add the ``check`` sub-command to the ``lgts`` parser."""
    from lgts.cli.dfa import add_backend_options

    p = sub.add_parser(
        "check",
        help="check whether a trace satisfies an LTLf spec",
        description=(
            "Decide whether TRACE.json (a JSON list of letters, each a list of the atoms "
            "true at that step, e.g. [[\"a\"], [], [\"a\", \"b\"]]; non-empty) satisfies "
            "SPEC (a .ltlf file), twice: by running the spec's DFA and by evaluating the "
            "finite-trace semantics directly. Prints the run and both verdicts."
        ),
        epilog=f"Exit status: 0 satisfied, 1 not satisfied, 2 bad input, {DISAGREE} the DFA "
               "and the semantics disagree (a bug: please report it).",
    )
    p.add_argument("spec", metavar="SPEC", help="an LTLf spec file (.ltlf)")
    p.add_argument("trace", metavar="TRACE.json", help="the trace: a JSON list of lists of atoms")
    add_backend_options(p)
    p.set_defaults(func=_run)


def load_trace(path: str) -> list[frozenset[str]]:
    """Read a trace file: a non-empty JSON list of lists of atom names.

    Raises:
        FileNotFoundError: no such file.
        InputError: invalid JSON (with line and column), or not a non-empty list of lists
            of strings (naming the offending letter).
    """
    import json
    from pathlib import Path

    from lgts.errors import InputError
    from lgts.io import read_json

    file = Path(path)
    if not file.exists():
        raise FileNotFoundError(2, "no such file", path)
    try:
        data = read_json(file)
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not a UTF-8 text file ({err.reason})") from None
    if not isinstance(data, list):
        raise InputError(f"{path}: a trace is a JSON list of letters (lists of atom names), "
                         f"got {type(data).__name__}")
    if not data:
        raise InputError(f"{path}: traces are non-empty: got a trace with no letters")
    trace = []
    for i, item in enumerate(data):
        if not isinstance(item, list) or not all(isinstance(a, str) and a for a in item):
            shown = json.dumps(item)  # as the file spells it: null, not None
            raise InputError(f"{path}: letter {i} must be a list of atom names (non-empty "
                             f"strings), got {shown if len(shown) <= 80 else shown[:77] + '...'}")
        trace.append(frozenset(item))
    return trace


def _run(args: argparse.Namespace) -> int:
    from lgts.automata.formats import format_letter
    from lgts.cli._common import write_output
    from lgts.cli.dfa import load_spec, translate
    from lgts.errors import suggest
    from lgts.logic import atoms, holds

    formula = load_spec(args.spec, args.timeout)
    trace = load_trace(args.trace)
    dfa = translate(formula, args, args.spec)
    names = atoms(formula)
    unknown = sorted({a for letter in trace for a in letter} - names)
    for name in unknown:
        close = suggest(name, names)
        hint = f"; did you mean {close!r}?" if close else ""
        print(f"lgts check: warning: atom {name!r} does not occur in {args.spec} and is "
              f"ignored{hint}", file=sys.stderr)
    states = dfa.run(trace)
    by_dfa = states[-1] in dfa.accepting
    by_semantics = holds(formula, trace)
    steps = [dfa.state_name(states[0])]
    for letter, state in zip(trace, states[1:]):
        steps.append(f"-{format_letter(letter)}-> {dfa.state_name(state)}")
    final = dfa.state_name(states[-1])
    lines = [
        f"trace: {len(trace)} letter{'s' if len(trace) != 1 else ''}",
        f"run ({args.backend} DFA, {dfa.num_states} states): " + " ".join(steps),
        f"DFA: {'accepted' if by_dfa else 'rejected'} (state {final} is "
        f"{'' if by_dfa else 'not '}accepting)",
        f"semantics: the formula {'holds' if by_semantics else 'does not hold'} on the trace",
    ]
    if by_dfa != by_semantics:
        write_output("\n".join(lines), None)
        print(f"lgts check: internal error: the DFA and the semantics disagree on "
              f"{args.trace}; please report this", file=sys.stderr)
        return DISAGREE
    lines.append(f"verdict: {'satisfied' if by_dfa else 'not satisfied'}")
    write_output("\n".join(lines), None)
    return 0 if by_dfa else 1
