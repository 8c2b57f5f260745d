"""The ``lgts`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (called with the
parsed arguments, returning the exit status). Modules import their heavy
dependencies inside ``func``, so ``lgts compare`` and ``lgts dfa`` never load torch.

Exit statuses: 0 success, 1 a negative answer (not equivalent, trace rejected, goal
not reached), 2 bad input (printed without a traceback), 3 an internal inconsistency
(``lgts check``: the DFA and the direct semantics disagree, which is a bug to report),
130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from lgts.errors import LgtsError

#: Sub-command modules, in the order ``lgts --help`` lists them.
COMMANDS = (
    "dfa",
    "equiv",
    "check",
    "prompt",
    "propose",
    "graph",
    "compare",
    "render",
    "simulate",
    "train",
    "evaluate",
    "plot",
    "experiment",
    "report",
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 as well; keep its format
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every sub-command registered."""
    parser = _Parser(
        prog="lgts",
        description="LTLf automata, LLM sub-goal graphs and teacher-student RL over their edges.",
    )
    from lgts import __version__

    parser.add_argument("--version", action="version", version=f"lgts {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        module = importlib.import_module(f"lgts.cli.{name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except LgtsError as err:
        print(f"lgts {args.command}: error: {err}", file=sys.stderr)
        return 2
    except FileNotFoundError as err:
        print(f"lgts {args.command}: error: {err.filename or err}: no such file", file=sys.stderr)
        return 2
    except IsADirectoryError as err:
        print(f"lgts {args.command}: error: {err.filename}: is a directory", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"lgts {args.command}: interrupted", file=sys.stderr)
        return 130


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
