"""Helpers shared by the sub-command modules."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from typing import TYPE_CHECKING

from lgts.io import write_output

if TYPE_CHECKING:
    from typing import TextIO

    from lgts.graphs.subgoal import SubgoalGraph
    from lgts.logic import Formula

__all__ = ["DEEP", "add_run_options", "add_teacher_options", "continue_hint", "float_option",
           "int_option", "nesting_guard", "output_format", "refuse_on_resume",
           "refuse_overwriting", "refuse_wrong_suffix", "seed_option", "timeout_option",
           "write_output"]


#: A formula at least this deep, or with at least this many atoms, may exhaust Python's
#: recursion limit in a step that recurses on its structure (or on the atoms of one
#: guard); a RecursionError on a smaller formula is a bug and is not masked.
DEEP = 100


def warn_graph(graph: SubgoalGraph, *, notes: bool = False, file: TextIO | None = None) -> int:
    """Warn on standard error about every edge of ``graph`` that can never succeed.

    Args:
        graph: the sub-goal graph.
        notes: also list the pairs of successors for which one letter counts for
            neither edge or for both (:meth:`SubgoalGraph.ambiguous_successors`).
        file: where to write (default standard error).

    Returns:
        The number of edges that can never succeed.
    """
    from lgts.graphs.subgoal import edge_name
    from lgts.logic.printer import to_string

    out = sys.stderr if file is None else file
    empty = graph.empty_edges()
    for edge in empty:
        print(f"warning: edge {edge_name(edge)} can never succeed: its task "
              f"{to_string(graph.edge_task(*edge))} is unsatisfiable", file=out)
    if notes:
        for problem in graph.problems():
            if problem.startswith("successors "):
                print(f"note: {problem}", file=out)
    return len(empty)


def refuse_overwriting(outputs: Mapping[str, str | None],
                       inputs: Iterable[str | os.PathLike[str] | None]) -> None:
    """Refuse an output path that is one of the command's input files.

    Writing it would replace the input (``lgts dfa spec.ltlf -o spec.ltlf``) before anything
    could read it again.

    Args:
        outputs: flag -> the path given (None or ``-``: standard output).
        inputs: the files the command reads (None: not given).

    Raises:
        OutputError: an output and an input are the same file; names both.
    """
    from lgts.errors import OutputError

    for flag, out in outputs.items():
        if out is None or out == "-":
            continue
        for source in inputs:
            if source is None or not os.path.isfile(source):  # /dev/stdout is no input
                continue
            try:
                same = os.path.samefile(out, source)
            except OSError:  # the output does not exist yet
                continue
            if same:
                raise OutputError(f"{out}: {flag} names the input {os.fspath(source)}, which "
                                  "writing would replace; choose another file")


#: Suffixes (lower case, with the dot) that name a file format, image or text: an output
#: named with one of them must hold that format (:func:`refuse_wrong_suffix`).
FORMAT_SUFFIXES = (".png", ".jpg", ".jpeg", ".gif", ".bmp", ".tif", ".tiff", ".webp", ".svg",
                   ".pdf", ".eps", ".ps", ".json", ".dot", ".gv", ".hoa", ".csv", ".toml")


def refuse_wrong_suffix(output: str | None, writes: str, fits: tuple[str, ...],
                        flag: str = "-o") -> None:
    """Refuse an output file whose suffix names a format other than the one written.

    ``lgts render -o map.jpg`` would write PNG bytes under a JPEG name, and
    ``lgts graph --format dot -o g.png`` DOT text under a PNG name; both are files that
    other programs refuse or misread. A suffix outside :data:`FORMAT_SUFFIXES` (``.txt``,
    none) is taken as the user's choice.

    Args:
        output: the path given (None or ``-``: standard output).
        writes: the format written, as the message names it (``PNG``, ``DOT``).
        fits: the suffixes that fit it; the first is the one suggested.
        flag: the option that named the file.

    Raises:
        InputError: the suffix names another format; suggests the fitting name.
    """
    from pathlib import PurePath

    from lgts.errors import InputError

    if output is None or output == "-":
        return
    suffix = PurePath(output).suffix.lower()
    if suffix in FORMAT_SUFFIXES and suffix not in fits:
        name = PurePath(output).with_suffix(fits[0]) if fits else None
        hint = f"; name it {name}" if name is not None else ""
        raise InputError(f"{output}: {flag} names a {suffix} file, but this writes "
                         f"{writes}{hint}")


def output_format(output: str | None, given: str | None, suffixes: Mapping[str, str],
                  default: str, name: Callable[[str], str] = str.upper) -> str:
    """The format a command writes: ``--format``, else the one ``-o``'s suffix names.

    Args:
        output: the ``-o`` path (None or ``-``: standard output).
        given: the ``--format`` value (None: not given).
        suffixes: file suffix (lower case, with the dot) -> the format it names.
        default: the format when neither says one.
        name: the format as a refusal names it.

    Raises:
        InputError: ``-o``'s suffix names another format than the one chosen
            (:func:`refuse_wrong_suffix`).
    """
    from pathlib import PurePath

    fmt = given
    if fmt is None:
        suffix = PurePath(output).suffix.lower() if output not in (None, "-") else ""
        fmt = suffixes.get(suffix, default)
    refuse_wrong_suffix(output, name(fmt),
                        tuple(suffix for suffix, f in suffixes.items() if f == fmt))
    return fmt


def add_teacher_options(p: argparse._ActionsContainer, *, default: str | None,
                        note: str = "") -> None:
    """Add ``--teacher`` and ``--teacher-set`` (``lgts simulate``, ``lgts train``).

    ``--teacher`` is checked when the strategy is made, not by argparse, so a misspelt
    name gets the nearest one (:func:`lgts.curriculum.strategies.make_strategy`).

    Args:
        p: the sub-command's parser, or one of its argument groups.
        default: the default strategy (None: the run's own default).
        note: appended to the help of ``--teacher``.
    """
    from lgts.names import STRATEGY_NAMES

    first, *others = STRATEGY_NAMES
    names = f"{first} (default, the paper's), {', '.join(others[:-1])} or {others[-1]}"
    p.add_argument("--teacher", metavar="NAME", default=default, help=names + note)
    p.add_argument("--teacher-set", metavar="KEY=VALUE", nargs="+", action="extend",
                   default=None,
                   help="teacher settings: epsilon, alpha, eta, mu, convergence (paper or "
                        "robust), q_init (zero, max or a number), ...")


def add_run_options(p: argparse._ActionsContainer, *, out: str, budget: str,
                    progress: str) -> None:
    """Add ``--out``, ``--budget`` and ``--no-progress`` (``train``, ``run``, ``experiment``).

    Args:
        p: the sub-command's parser, or one of its argument groups.
        out: the help of ``--out DIR`` (what the folder holds, its default).
        budget: the help of ``--budget N`` (an integer >= 0).
        progress: the help of ``--no-progress``.
    """
    p.add_argument("--out", metavar="DIR", default=None, help=out)
    p.add_argument("--budget", type=int_option(0), default=None, metavar="N", help=budget)
    p.add_argument("--no-progress", action="store_true", help=progress)


def refuse_on_resume(args: argparse.Namespace, flags: Mapping[str, str], settings: str,
                     others: Iterable[tuple[str, object]] = ()) -> None:
    """Refuse the setting flags given beside ``--resume DIR`` (it continues as saved).

    Args:
        args: the parsed flags.
        flags: flag -> attribute of ``args``, the settings the saved run holds.
        settings: the file in DIR that holds them (``run.json``).
        others: more (flag, value) pairs to refuse when the value is not None.

    Raises:
        InputError: some were given; names them all.
    """
    from lgts.errors import InputError

    given = [flag for flag, name in flags.items() if getattr(args, name) is not None]
    given += [flag for flag, value in others if value is not None]
    if given:
        raise InputError(f"--resume continues with the settings in {args.resume}/{settings}; "
                         f"do not pass {', '.join(given)}")


@contextmanager
def continue_hint(message: str) -> Iterator[None]:
    """On Ctrl-C, print how to continue (``message``) on standard error, then re-raise.

    :func:`lgts.cli.main` turns the KeyboardInterrupt into exit status 130.
    """
    try:
        yield
    except KeyboardInterrupt:
        print(message, file=sys.stderr)
        raise


@contextmanager
def nesting_guard(
    source: str, formula: Formula | None = None, *, step: str = "translate", hint: str = ""
) -> Iterator[None]:
    """Turn a RecursionError on a deeply nested or very wide input into an InputError.

    Parsing, printing and evaluating formulas never recurse on their depth; this guards
    the steps that still may: a backend's translation of nested Boolean connectives, and
    the prime-implicant cover of a guard over very many atoms (printing an automaton,
    building an oracle graph).

    Args:
        source: the file the input came from, named in the message.
        formula: the formula being processed, whose nesting depth (or number of atoms)
            the message gives; None when the input is not one formula (an LLM answer).
        step: what was being done, for the message ("translate").
        hint: a sentence appended to the message (what to try instead).

    Raises:
        InputError: the block raised RecursionError on a formula at least :data:`DEEP`
            levels deep or with at least :data:`DEEP` atoms, or on an input that is not
            one formula.
        RecursionError: the block raised it on a smaller formula (a bug, not bad input).
    """
    try:
        yield
    except RecursionError:
        from lgts.errors import InputError
        from lgts.logic.formula import atoms, depth

        limit = f"Python's recursion limit of {sys.getrecursionlimit()} ran out"
        tail = f"; {hint}" if hint else ""
        if formula is None:
            raise InputError(f"{source}: nested too deeply to {step} ({limit}){tail}") from None
        levels, names = depth(formula), len(atoms(formula))
        sizes = [f"is nested {levels} levels deep"] if levels >= DEEP else []
        sizes += [f"has {names} atoms"] if names >= DEEP else []
        if not sizes:
            raise
        raise InputError(f"{source}: the formula {' and '.join(sizes)}, too large to {step} "
                         f"({limit}){tail}") from None


def int_option(low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an integer in ``[low, high]`` (argparse exits 2 otherwise)."""
    from lgts.errors import InputError
    from lgts.validate import check_int

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        try:
            return check_int("", value, low=low, high=high)
        except InputError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    parse.__name__ = "integer"
    return parse


def float_option(low: float | None = None, high: float | None = None, *,
                 low_open: bool = False) -> Callable[[str], float]:
    """An argparse ``type``: a finite number in the range (argparse exits 2 otherwise)."""
    from lgts.errors import InputError
    from lgts.validate import check_float

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        try:
            return check_float("", value, low=low, high=high, low_open=low_open)
        except InputError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    parse.__name__ = "number"
    return parse


def seed_option() -> Callable[[str], int]:
    """An argparse ``type`` for seeds: an integer in ``[0, MAX_SEED]``."""
    from lgts.validate import MAX_SEED

    return int_option(0, MAX_SEED)


def timeout_option() -> Callable[[str], float]:
    """An argparse ``type`` for time limits: seconds in ``(0, MAX_TIMEOUT]``."""
    from lgts.validate import MAX_TIMEOUT

    return float_option(0, MAX_TIMEOUT, low_open=True)
