"""Helpers shared by the sub-command modules."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from lgts.io import atomic_write

if TYPE_CHECKING:
    from typing import TextIO

    from lgts.graphs.subgoal import SubgoalGraph
    from lgts.logic import Formula


def write_output(text: str | bytes, path: str | None) -> None:
    """Write ``text`` atomically to ``path``, or to standard output when path is None or '-'."""
    if path in (None, "-"):
        if isinstance(text, bytes):
            sys.stdout.buffer.write(text)
        else:
            sys.stdout.write(text if text.endswith("\n") else text + "\n")
        return
    atomic_write(path, text)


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
    from lgts.logic.printer import to_string

    out = sys.stderr if file is None else file
    empty = graph.empty_edges()
    for src, dst in empty:
        print(f"warning: edge {src} -> {dst} can never succeed: its task "
              f"{to_string(graph.edge_task(src, dst))} is unsatisfiable", file=out)
    if notes:
        for problem in graph.problems():
            if problem.startswith("successors "):
                print(f"note: {problem}", file=out)
    return len(empty)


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
