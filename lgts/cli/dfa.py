"""``lgts dfa``: translate an LTLf spec into its minimal DFA and print it.

Also holds the helpers that ``lgts equiv`` and ``lgts check`` share: reading a spec
file, checking ``--timeout`` and translating with the chosen backend.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from lgts.names import BACKEND_NAMES

if TYPE_CHECKING:
    from lgts.automata import Automaton
    from lgts.logic import Formula

FORMAT_NAMES = ("text", "dot", "hoa", "json")
#: The format an ``-o`` suffix picks when ``--format`` is not given (else ``text``).
_SUFFIX_FORMAT = {".dot": "dot", ".gv": "dot", ".hoa": "hoa", ".json": "json", ".txt": "text"}


def add_backend_options(p: argparse.ArgumentParser) -> None:
    """Add ``--backend`` and ``--timeout`` to a sub-command parser."""
    p.add_argument("--backend", default="native", metavar="{" + ",".join(BACKEND_NAMES) + "}",
                   help="LTLf-to-DFA translation: native (default, no external binary), "
                        "mona (needs the mona binary) or spot (needs Spot's Python bindings)")
    from lgts.cli._common import timeout_option

    p.add_argument("--timeout", type=timeout_option(), default=None, metavar="S",
                   help="time limit of each translation in seconds (default: none)")


def register(sub: Any) -> None:
    """Add the ``dfa`` sub-command to the ``lgts`` parser."""
    p = sub.add_parser(
        "dfa",
        help="translate an LTLf spec into its minimal DFA",
        description=(
            "Translate the LTLf formula of SPEC (a .ltlf file) into its minimal complete "
            "DFA over non-empty traces and print it as readable text, Graphviz DOT, HOA "
            "(v1, accepting states marked {0}) or JSON."
        ),
        epilog="Exit status: 0 success, 2 bad input (syntax error, missing file, unknown "
               "backend or format, backend missing or past its time limit).",
    )
    p.add_argument("spec", metavar="SPEC", help="an LTLf spec file (.ltlf)")
    add_backend_options(p)
    p.add_argument("--format", default=None, metavar="{" + ",".join(FORMAT_NAMES) + "}",
                   help="output format (default: from the -o suffix: .dot/.gv, .hoa, .json; "
                        "else text)")
    p.add_argument("-o", "--output", metavar="FILE", default=None,
                   help="where to write (default: standard output)")
    p.set_defaults(func=_run)


def load_spec(path: str, timeout: float | None = None) -> Formula:
    """Parse the spec file at ``path`` (its ``%dialect`` line is honoured).

    A positive ``timeout`` (seconds, ``--timeout``) bounds the parsing too.

    Raises:
        FileNotFoundError: no such file (the CLI prints it and exits 2).
        SpecSyntaxError: the formula does not parse.
        InputError: the file is not UTF-8 text.
        BackendTimeout: parsing ran past ``timeout``.
    """
    from pathlib import Path

    from lgts.errors import InputError
    from lgts.logic import parse_file

    spec = Path(path)
    if not spec.exists():
        raise FileNotFoundError(2, "no such file", path)
    deadline = None
    if timeout is not None and timeout > 0:
        import time

        deadline = time.monotonic() + timeout
    try:
        return parse_file(spec, deadline=deadline)
    except UnicodeDecodeError as err:
        raise InputError(f"{path}: not a UTF-8 text file ({err.reason} at byte "
                         f"{err.start})") from None


def translate(
    formula: Formula, args: argparse.Namespace, source: str = "<formula>"
) -> Automaton:
    """Translate ``formula`` with ``args.backend`` under ``args.timeout``.

    States are numbered canonically (:func:`lgts.automata.formats.canonical`), so every
    backend prints the same automaton with the same state numbers.

    Args:
        formula: the formula.
        args: the parsed options (``backend``, ``timeout``).
        source: the file the formula came from, named in errors.

    Raises:
        UnknownNameError: the backend is not known (with the nearest name).
        InputError: the timeout is not positive, or the formula is nested too deeply
            for the backend (it ran out of Python's recursion depth; names the depth).
        BackendError: the backend is missing or failed (BackendTimeout: too slow).
    """
    from lgts.automata import to_dfa
    from lgts.automata.formats import canonical
    from lgts.cli._common import nesting_guard
    from lgts.errors import UnknownNameError
    from lgts.validate import check_float

    if args.backend not in BACKEND_NAMES:
        raise UnknownNameError("backend", args.backend, BACKEND_NAMES)
    options: dict[str, Any] = {}
    if args.timeout is not None:
        options["timeout"] = check_float("--timeout", args.timeout, low=0, low_open=True)
    others = " or ".join(f"--backend {b}" for b in BACKEND_NAMES if b != args.backend)
    with nesting_guard(source, formula, step=f"translate with the {args.backend} backend",
                       hint=f"nest fewer levels, or try {others}"):
        return canonical(to_dfa(formula, backend=args.backend, **options))


def _run(args: argparse.Namespace) -> int:
    from lgts.automata.formats import FORMATS, render
    from lgts.cli._common import nesting_guard, output_format, refuse_overwriting, write_output
    from lgts.errors import UnknownNameError

    if args.format is not None and args.format not in FORMATS:
        raise UnknownNameError("format", args.format, FORMATS)
    refuse_overwriting({"-o": args.output}, [args.spec])
    fmt = output_format(args.output, args.format, _SUFFIX_FORMAT, "text",
                        name=lambda f: f"{f} (--format {f})")
    formula = load_spec(args.spec, args.timeout)
    dfa = translate(formula, args, args.spec)
    with nesting_guard(args.spec, formula, step=f"print its DFA as {fmt}"):
        text = render(dfa, fmt, name=args.spec)
    write_output(text, args.output)
    if args.output not in (None, "-"):
        print(f"wrote {args.output} ({dfa.num_states} states, {fmt})")
    return 0
