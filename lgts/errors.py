"""The exception hierarchy of lgts.

Every error the package raises on purpose derives from :class:`LgtsError`, and each
subclass also inherits the builtin it refines, so callers may catch either
(``except ValueError`` keeps working). The CLI prints an ``LgtsError`` without a
traceback and exits with status 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class LgtsError(Exception):
    """Root of all errors raised by lgts."""


class InputError(LgtsError, ValueError):
    """A file or value given by the user is malformed or inconsistent."""


class OutputError(InputError):
    """A file cannot be written (a directory, a full disk, a missing permission, ...)."""


class SpecSyntaxError(InputError):
    """A formula, spec file or LLM answer does not parse.

    Attributes:
        file: the file name, or ``"<string>"`` for text given directly.
        line: 1-based line of the offending spot.
        column: 1-based column of the offending spot.
        token: the offending token text ("" at end of input).
        expected: the terminal names that would have been accepted.
        context: the offending line with a caret under the spot.
    """

    def __init__(
        self,
        reason: str,
        *,
        file: str = "<string>",
        line: int = 1,
        column: int = 1,
        token: str = "",
        expected: Iterable[str] = (),
        context: str = "",
    ) -> None:
        self.reason = reason
        self.file = file
        self.line = line
        self.column = column
        self.token = token
        self.expected = tuple(expected)
        self.context = context
        message = f"{file}:{line}:{column}: {reason} at line {line}, column {column}"
        if self.expected:
            message += ". Expected one of: " + ", ".join(self.expected)
        if context:
            message += "\n" + context.rstrip("\n")
        super().__init__(message)


class UnknownNameError(InputError):
    """A name (atom, predicate, entity, backend, domain, ...) is not known.

    The message names the offending value and the nearest valid names.
    """

    def __init__(self, kind: str, name: str, valid: Iterable[str], where: str = "") -> None:
        self.kind = kind
        self.name = name
        self.valid = sorted(set(valid))
        prefix = f"{where}: " if where else ""
        message = f"{prefix}unknown {kind} {name!r}"
        close = suggest(name, self.valid)
        if close:
            message += f"; did you mean {close!r}?"
        elif self.valid and len(self.valid) <= 12:
            message += "; valid: " + ", ".join(repr(v) for v in self.valid)
        super().__init__(message)


class BackendError(LgtsError, RuntimeError):
    """An external translation backend (MONA, Spot) is missing or failed."""


class BackendTimeout(BackendError, TimeoutError):
    """An external backend ran past its time limit."""


class LLMError(LgtsError, RuntimeError):
    """An LLM endpoint could not be reached or gave no usable answer."""


def suggest(name: str, valid: Iterable[str]) -> str | None:
    """Return the valid name closest to ``name``, or None when none is close.

    Examples:
        >>> suggest("Holdng", ["Holding", "At", "Unlocked"])
        'Holding'
        >>> suggest("zzz", ["Holding"]) is None
        True
    """
    matches = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.6)
    if not matches:
        lowered = {v.lower(): v for v in valid}
        matches = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.6)
        matches = [lowered[m] for m in matches]
    return matches[0] if matches else None
