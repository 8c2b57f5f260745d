"""The ``lgts`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (called with the
parsed arguments, returning the exit status). Modules import their heavy
dependencies inside ``func``, so ``lgts compare`` and ``lgts dfa`` never load torch.

Exit statuses: 0 success, 1 a negative answer (not equivalent, trace rejected, goal
not reached), 2 bad input (printed without a traceback), 3 an internal inconsistency
(``lgts check``: the DFA and the direct semantics disagree, which is a bug to report),
130 interrupted.

Anything a command raises that is not one of lgts' own errors is still printed as one
line (its type and message) with exit status 2; ``--debug`` (before or after the
sub-command) prints the traceback instead. Standard output is flushed before the exit
status is decided, so output lost to a full device or a closed pipe is an error too.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence
from typing import NoReturn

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
    "run",
)


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that ends each option's text with its default, read from the code.

    The default is the parser's (``%(default)s``); for an option whose parser default is
    None because the value is settled later (``lgts train`` leaves every run setting
    None so that ``--resume`` can tell which were given), it is the default of the field
    of the same name of the settings class the sub-command names in ``defaults_from``
    (``"module:Class"``, imported only when help is printed). Flags, options without a
    default and options whose help already says what the default is are left as written.
    """

    settings: str | None = None

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if ("%(default)" in text or "default" in text.lower() or not action.option_strings
                or action.default is False or action.default is argparse.SUPPRESS):
            return action.help
        if action.default is not None:
            return f"{text} (default: %(default)s)"
        value = self._settings_default(action.dest)
        if value is None:
            return action.help
        return f"{text} (default: {value})".replace("%", "%%")

    def _settings_default(self, name: str) -> object:
        if not self.settings:
            return None
        import dataclasses

        module, _, cls = self.settings.partition(":")
        for item in dataclasses.fields(getattr(importlib.import_module(module), cls)):
            if item.name == name and item.default is not dataclasses.MISSING:
                return item.default
        return None


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]

    def _get_formatter(self) -> argparse.HelpFormatter:
        formatter = super()._get_formatter()
        if isinstance(formatter, DefaultsFormatter):
            formatter.settings = getattr(self, "defaults_from", None)
        return formatter

    def error(self, message: str) -> NoReturn:  # exit 2 with one line, as every other error
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every sub-command registered."""
    parser = _Parser(
        prog="lgts",
        description="LTLf automata, LLM sub-goal graphs and teacher-student RL over their edges.",
    )
    from lgts import __version__

    parser.add_argument("--version", action="version", version=f"lgts {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="print the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        module = importlib.import_module(f"lgts.cli.{name}")
        module.register(sub)
    for command in sub.choices.values():
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                             help="print the traceback of an unexpected error")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # a bad option (status 2), --help or --version (0)
        return done.code if isinstance(done.code, int) else 0 if done.code is None else 2
    name = f"lgts {args.command}"
    try:
        status = int(args.func(args) or 0)
        _flush_stdout()
        return status
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    except Exception as err:
        if args.debug and not isinstance(err, LgtsError):
            traceback.print_exc()
        _quiet_stdout()
        print(f"{name}: error: {describe_error(err)}", file=sys.stderr)
        if args.debug and isinstance(err, LgtsError):
            traceback.print_exc()
        return 2


def describe_error(err: BaseException) -> str:
    """One line (or, for a syntax error, its caret context) saying what went wrong.

    lgts' own errors print as they are; the standard errors a command may meet on bad
    input (a missing or unreadable file, text that is not UTF-8, input nested too
    deeply, a full device) get a message naming what they name; anything else is
    printed with its type, as an unexpected error.
    """
    if isinstance(err, LgtsError):
        return str(err)
    if isinstance(err, OSError):
        if isinstance(err, BrokenPipeError) and err.filename is None:
            return "standard output: the reader closed the pipe"
        if err.filename is None:
            return f"{type(err).__name__}: {err.strerror or err}"
        where = err.filename
        if isinstance(err, FileNotFoundError):
            return f"{where}: no such file"
        if isinstance(err, IsADirectoryError):
            return f"{where}: is a directory"
        if isinstance(err, FileExistsError):  # lgts makes folders with exist_ok=True
            return f"{where}: exists and is not a folder"
        return f"{where}: {err.strerror or type(err).__name__}"
    if isinstance(err, UnicodeDecodeError):
        return f"the input is not UTF-8 text ({err.reason} at byte {err.start})"
    if isinstance(err, RecursionError):
        return "the input is nested too deeply (Python's recursion limit ran out)"
    if isinstance(err, MemoryError):
        return "out of memory"
    text = " ".join(str(err).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return (f"unexpected {type(err).__name__}: {text or '(no message)'} "
            "(run with --debug for the traceback)")


def _flush_stdout() -> None:
    """Flush standard output.

    Raises:
        OutputError: it cannot take what was written (a full device, a closed pipe).
    """
    try:
        sys.stdout.flush()
    except OSError as err:
        from lgts.errors import OutputError

        raise OutputError(f"standard output: cannot write: {err.strerror or err}") from None


def _quiet_stdout() -> None:
    """Drop what standard output cannot take, so that the exit adds no second error."""
    try:
        sys.stdout.flush()
    except OSError:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError, AttributeError):  # not a real file (a test's capture)
            pass


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
