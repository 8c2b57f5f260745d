"""Parse LTLf formulas and ``.ltlf`` spec files into :mod:`lgts.logic.formula` trees.

The grammar is ``grammars/ltlf.lark`` (LALR), built once per process and dialect on
first use; the parser builds the formula as it reduces, so no step recurses on how
deeply the formula nests. Two dialects differ only in how ``X`` reads:

=========  ===============  ===========  =============
dialect    ``X``            ``X[!]``     ``WX``
=========  ===============  ===========  =============
default    strong next      strong next  weak next
spot       weak next        strong next  weak next
=========  ===============  ===========  =============

The default is the ltlf2dfa/flloat reading; ``spot`` is Spot's and Lydia's. A file
selects the Spot reading with a first line ``%dialect spot``.
"""

from __future__ import annotations

import os
import re
import time
from functools import cache
from pathlib import Path
from typing import cast

from lark import Lark, Token, v_args
from lark.exceptions import (
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)
from lark.visitors import Transformer_NonRecursive

from lgts.errors import BackendTimeout, SpecSyntaxError, UnknownNameError
from lgts.io import MAX_JSON_BYTES, read_text
from lgts.logic import formula as F
from lgts.resources import grammar_path

DIALECTS = ("default", "spot")

_DIALECT_LINE = re.compile(r"[ \t]*%dialect\b[ \t]*([^\s#]*)[^\n]*")

#: Names shown for terminals in "Expected one of" messages.
_TERMINAL_TEXT = {
    "IMPLIES": "'->'",
    "EQUIV": "'<->'",
    "OR": "'|'",
    "AND": "'&'",
    "NOT": "'!'",
    "UNTIL": "'U'",
    "RELEASE": "'R'",
    "WEAK_UNTIL": "'W'",
    "STRONG_RELEASE": "'M'",
    "STRONG_NEXT": "'X[!]'",
    "NEXT": "'X'",
    "WEAK_NEXT": "'WX'",
    "EVENTUALLY": "'F'",
    "ALWAYS": "'G'",
    "TRUE": "'true'",
    "TT": "'tt'",
    "TRUE_CAP": "'True'",
    "TRUE_UPPER": "'TRUE'",
    "FALSE": "'false'",
    "FF": "'ff'",
    "FALSE_CAP": "'False'",
    "FALSE_UPPER": "'FALSE'",
    "LAST": "'last'",
    "END": "'end'",
    "NAME": "an atom name",
    "NUMBER": "a number",
    "STRING": "a quoted atom",
    "LPAR": "'('",
    "RPAR": "')'",
    "COMMA": "','",
    "$END": "end of input",
}


@v_args(inline=True)
class FormulaBuilder(Transformer_NonRecursive):
    """Turn a parse tree of ``ltlf.lark`` into a :class:`~lgts.logic.formula.Formula`.

    ``dialect`` decides what a bare ``X`` means. :func:`parse` runs it inside the LALR
    parser, one call per reduction; ``subgoals.lark`` merges its methods into a tree
    transformer. As a transformer of its own it works bottom-up with an explicit stack
    (lark's ``Transformer_NonRecursive``), so trees of any depth transform.
    """

    def __init__(self, dialect: str = "default") -> None:
        super().__init__()
        self._x = F.WeakNext if dialect == "spot" else F.Next

    def implies(self, left, _op, right):  # noqa: D102
        return F.Implies(left, right)

    def equiv(self, left, _op, right):  # noqa: D102
        return F.Equiv(left, right)

    def or_(self, left, _op, right):  # noqa: D102
        return F.Or(left, right)

    def and_(self, left, _op, right):  # noqa: D102
        return F.And(left, right)

    def until(self, left, _op, right):  # noqa: D102
        return F.Until(left, right)

    def release(self, left, _op, right):  # noqa: D102
        return F.Release(left, right)

    def weak_until(self, left, _op, right):  # noqa: D102
        return F.WeakUntil(left, right)

    def strong_release(self, left, _op, right):  # noqa: D102
        return F.StrongRelease(left, right)

    def not_(self, _op, arg):  # noqa: D102
        return F.Not(arg)

    def next_(self, _op, arg):  # noqa: D102
        return self._x(arg)

    def strong_next(self, _op, arg):  # noqa: D102
        return F.Next(arg)

    def weak_next(self, _op, arg):  # noqa: D102
        return F.WeakNext(arg)

    def eventually(self, _op, arg):  # noqa: D102
        return F.Eventually(arg)

    def always(self, _op, arg):  # noqa: D102
        return F.Always(arg)

    def constant(self, token):  # noqa: D102
        kind = token.type
        if kind in ("LAST", "END"):
            return F.Last() if kind == "LAST" else F.End()
        return F.TRUE if kind in ("TRUE", "TT", "TRUE_CAP", "TRUE_UPPER") else F.FALSE

    def plain_atom(self, name):  # noqa: D102
        return F.Atom(str(name))

    def ground_atom(self, name, *arguments):  # noqa: D102
        return F.Atom(F.ground_name(str(name), [str(a) for a in arguments if a is not None]))

    def quoted_atom(self, token):  # noqa: D102
        text = str(token)[1:-1]
        if not text:
            raise _EmptyAtom(token)
        return F.Atom(re.sub(r"\\(.)", r"\1", text))


class _EmptyAtom(Exception):
    """A quoted atom ``""`` met while building (turned into a located syntax error)."""

    def __init__(self, token: Token) -> None:
        super().__init__(str(token))
        self.token = token

    def located(self, text: str, file: str) -> SpecSyntaxError:
        """The syntax error at the atom's place in ``text`` (read from ``file``)."""
        tok = self.token
        # the lexer gives every token its place; a token made by hand may lack one
        return SpecSyntaxError(
            "empty quoted atom (an atom name needs at least one character)", file=file,
            line=tok.line or 1, column=tok.column or 1, token=str(tok),
            context=_context(text, tok.start_pos or 0),
        )


@cache
def _parser(dialect: str = "default") -> Lark:
    """The LALR parser of ``ltlf.lark`` that builds formulas of ``dialect`` as it reduces."""
    return Lark(
        grammar_path("ltlf.lark").read_text(encoding="utf-8"),
        start="start",
        parser="lalr",
        # The basic lexer reads a keyword as a keyword everywhere; the contextual one
        # would read "U" as an atom where no operator is expected.
        lexer="basic",
        maybe_placeholders=False,
        # Each reduction calls the builder at once: no parse tree is built, and nothing
        # recurses on the formula's depth (the LALR parser keeps its own stack).
        transformer=FormulaBuilder(dialect),
        # Lark keys its cache on the grammar text and the options (a single file, no
        # imports), so an edited grammar is never read from a stale cache.
        cache=True,
    )


def _expected(names) -> list[str]:
    # terminals imported into another grammar (subgoals.lark) carry an ``ltlf__`` prefix
    bare = (name.removeprefix("ltlf__") for name in names)
    shown = {_TERMINAL_TEXT.get(name, name) for name in bare if not name.startswith("__")}
    return sorted(shown)


def syntax_error(err: UnexpectedInput, text: str, file: str) -> SpecSyntaxError:
    """Convert a lark error into a :class:`SpecSyntaxError` that says where and what."""
    if isinstance(err, UnexpectedEOF) or (
        isinstance(err, UnexpectedToken) and err.token.type == "$END"
    ):
        stripped = text.rstrip()
        line = stripped.count("\n") + 1
        column = len(stripped) - (stripped.rfind("\n") + 1) + 1
        pos = len(stripped)
        token = ""
        reason = "empty formula" if not _strip_comments(text).strip() else "unexpected end of input"
        expected = _expected(getattr(err, "expected", ()))
    elif isinstance(err, UnexpectedCharacters):
        line, column, pos = err.line, err.column, err.pos_in_stream or 0
        token = text[pos] if pos < len(text) else ""
        reason = f"unexpected character {token!r}"
        expected = _expected(err.allowed or ())
    else:
        # lark raises one more kind, UnexpectedToken, and its token has a place
        unexpected = cast(UnexpectedToken, err)
        tok = unexpected.token
        line, column, pos = tok.line or 1, tok.column or 1, tok.start_pos or 0
        token = str(tok)
        reason = f"unexpected token {token!r}"
        expected = _expected(unexpected.expected)
    context = _context(text, pos)
    return SpecSyntaxError(
        reason, file=file, line=line, column=column, token=token, expected=expected,
        context=context,
    )


def _strip_comments(text: str) -> str:
    return re.sub(r"#[^\n]*", "", text)


def _context(text: str, pos: int) -> str:
    start = text.rfind("\n", 0, pos) + 1
    end = text.find("\n", pos)
    line = text[start : end if end >= 0 else len(text)]
    caret = " " * len(text[start:pos].expandtabs()) + "^"
    return f"    {line.expandtabs()}\n    {caret}"


def split_dialect(text: str, file: str = "<string>") -> tuple[str | None, str]:
    """Read a ``%dialect NAME`` first line; return the dialect and the text with it blanked.

    The directive line is replaced by spaces so that error positions stay right.
    """
    lines = text.split("\n", 1)
    match = _DIALECT_LINE.fullmatch(lines[0])
    if match is None:
        if lines[0].lstrip().startswith("%"):
            raise SpecSyntaxError(
                "bad directive (only '%dialect NAME' is known)",
                file=file, line=1, column=lines[0].find("%") + 1, token="%",
                context=_context(text, lines[0].find("%")),
            )
        return None, text
    name = match.group(1)
    if name not in DIALECTS:
        column = lines[0].find(name) + 1 if name else len(lines[0]) + 1
        err = UnknownNameError("dialect", name, DIALECTS, where=f"{file}:1:{column}")
        raise SpecSyntaxError(
            str(err).split(": ", 1)[1], file=file, line=1, column=column, token=name,
            expected=[repr(d) for d in DIALECTS], context=_context(text, column - 1),
        )
    return name, " " * len(lines[0]) + ("\n" + lines[1] if len(lines) > 1 else "")


def parse(
    text: str,
    dialect: str | None = None,
    *,
    file: str = "<string>",
    deadline: float | None = None,
) -> F.Formula:
    """Parse one LTLf formula.

    Args:
        text: the formula; ``#`` comments and a first line ``%dialect NAME`` allowed.
        dialect: ``"default"`` (``X`` strong) or ``"spot"`` (``X`` weak). When None, the
            file's ``%dialect`` line decides, else the default. An explicit argument
            overrides the file's line.
        file: the name used in error messages.
        deadline: a :func:`time.monotonic` time; parsing past it raises
            :class:`~lgts.errors.BackendTimeout` (a 20 MB formula takes about a minute).

    Raises:
        SpecSyntaxError: the text does not parse; the message gives line, column, the
            offending token, what was expected and a caret under the spot.
        BackendTimeout: the deadline passed.

    Examples:
        >>> parse("G !At(Lava)")
        Always(arg=Not(arg=Atom(name='At(Lava)')))
        >>> parse("X a", dialect="spot")
        WeakNext(arg=Atom(name='a'))
    """
    if dialect is not None and dialect not in DIALECTS:
        raise UnknownNameError("dialect", dialect, DIALECTS)
    declared, body = split_dialect(text, file)
    chosen = dialect or declared or "default"
    try:
        if deadline is None:
            # the builder transforms as the parser reduces: the result is the formula
            return cast(F.Formula, _parser(chosen).parse(body))
        return _parse_until(_parser(chosen), body, file, deadline)
    except UnexpectedInput as err:
        raise syntax_error(err, body, file) from None
    except _EmptyAtom as err:
        raise err.located(body, file) from None


def _parse_until(parser: Lark, body: str, file: str, deadline: float) -> F.Formula:
    """Parse token by token, looking at the clock every 4096 tokens."""
    interactive = parser.parse_interactive(body)
    for count, _ in enumerate(interactive.iter_parse()):
        if count % 4096 == 0 and time.monotonic() > deadline:
            raise BackendTimeout(f"{file}: parsing ran past the time limit "
                                 f"(after {count} tokens)")
    return interactive.feed_eof()


def parse_file(
    path: str | os.PathLike[str], dialect: str | None = None, *, deadline: float | None = None
) -> F.Formula:
    """Parse the ``.ltlf`` file at ``path`` (one formula, free layout, ``#`` comments).

    ``deadline`` is as for :func:`parse`. A file of more than
    :data:`lgts.io.MAX_JSON_BYTES` (``/dev/zero``, say) is refused before it is read whole.
    """
    path = Path(path)
    if path.is_dir():  # as open() says it (read_text would make it a read error)
        raise IsADirectoryError(21, "Is a directory", str(path))
    return parse(read_text(path, limit=MAX_JSON_BYTES), dialect, file=str(path),
                 deadline=deadline)


def file_dialect(path: str | os.PathLike[str]) -> str:
    """Return the dialect a ``.ltlf`` file declares (``"default"`` when it declares none)."""
    path = Path(path)
    declared, _ = split_dialect(read_text(path, limit=MAX_JSON_BYTES), str(path))
    return declared or "default"


__all__ = ["DIALECTS", "FormulaBuilder", "parse", "parse_file", "file_dialect", "syntax_error",
           "split_dialect", "Token"]
