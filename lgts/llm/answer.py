"""Read sub-goal paths out of the raw text an LLM answers.

The answer is split into lines first. Code-fence lines are dropped; a line with no
atom-like token (``Name(Arg)``) is chatter. On the other lines the path segment is cut
out: a leading marker or chatter (``Sequence 1:``, ``2.``, ``-``, ``Here is one:``)
and trailing chatter or punctuation are removed, and the segment is parsed with the
grammar ``grammars/subgoals.lark`` (which carries the real structure: lists, arrows,
conjunctions, quotes). A line that holds a single state is an item of a list that
gives one state per line; consecutive such items form one path.

What comes out are :class:`RawPath` objects: states as tuples of literals (atoms or
negated atoms), exactly as written, with the line each path came from. Checking them
against a domain (names, start, goal, duplicates) is :mod:`lgts.llm.check`.

Examples:
    >>> read = read_answer("Sequence 1: ['At(A)', 'Holding(K) & At(D)', 'At(Goal)']")
    >>> [[str(lit) for lit in state] for state in read.paths[0].states]
    [['At(A)'], ['Holding(K)', 'At(D)'], ['At(Goal)']]
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedInput, VisitError
from lark.visitors import Transformer_NonRecursive, merge_transformers

from lgts.errors import InputError, SpecSyntaxError
from lgts.logic import formula as F
from lgts.logic.parser import FormulaBuilder, _EmptyAtom, syntax_error
from lgts.resources import grammar_dir

#: A state: the literals (atoms or negated atoms) of one conjunction, as written.
State = tuple[F.Formula, ...]

_QUOTES = "'\"`‘’“”"
_FENCE = re.compile(r"\s*(```|~~~)")
_ATOM_LIKE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\(\s*[A-Za-z0-9_]+(?:\s*,\s*[A-Za-z0-9_]+)*\s*\)")
#: What may precede a lone state that is an item of a list of states.
_ITEM_MARKER = re.compile(
    r"(?:[-*•+]|\d+\s*[.):]|\(\d+\)|(?:step|state)\s*\d+\s*[:.)-]?|->|→|=>)?", re.IGNORECASE
)
#: What precedes a path the LLM labelled as one (``Sequence 3:``), even if it is short.
_PATH_LABEL = re.compile(r"(?:sequence|path|option|route|plan|solution)\s*#?\s*\d+", re.I)
_ARROW_TEXT = re.compile(r"->|=>|→|-->|⟶|⇒|⟹|➔|➜|⇨")
#: The longest answer read, in characters (about 50,000 tokens, far more than n paths
#: take); a longer one is an error, not seconds of parsing per path.
MAX_ANSWER_CHARS = 200_000
#: How many later starts of a line that does not parse are tried (chatter before the
#: path), and how many characters those tries may parse in all beyond the line itself
#: (at least :data:`_RESCUE_CHARS`), so that reading a line stays linear in its length.
MAX_RESCUES = 8
_RESCUE_CHARS = 4096
#: The most characters of an unreadable segment quoted in a problem.
_QUOTE_LIMIT = 120


@dataclass(frozen=True)
class RawPath:
    """A path as the answer wrote it.

    Attributes:
        states: each state the literals of one conjunction, in the order written.
        line: the 1-based line of the answer the path starts on.
        text: the text the path was read from (one line, or the lines of a list).
        index: the 1-based number of the path among the answer's candidate paths
            (lines that look like a path but do not parse take a number too).
    """

    states: tuple[State, ...]
    line: int
    text: str
    index: int = 0


@dataclass
class ReadAnswer:
    """What :func:`read_answer` found.

    Attributes:
        paths: the paths, in answer order.
        problems: lines that look like a path but do not parse, as
            ``"path 4: cannot read '...' (line 6): ..."``.
    """

    paths: list[RawPath] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


@v_args(inline=True)
class _AnswerBuilder(Transformer_NonRecursive):
    """Build states and paths; atoms come from ltlf.lark's rules (merged below)."""

    @staticmethod
    def _literals(children) -> State:
        found: list[F.Formula] = []
        for child in children:
            if isinstance(child, Token):
                continue
            items = child if isinstance(child, tuple) else (child,)
            for item in items:
                if item not in found:
                    found.append(item)
        return tuple(found)

    def negated(self, *children):
        return F.Not(children[-1])

    def strict_conj(self, *children):
        return self._literals(children)

    loose_conj = strict_conj
    items = strict_conj
    quoted = strict_conj
    group = strict_conj

    def _path(self, *children):
        return [child for child in children if isinstance(child, tuple)]

    list_path = _path
    arrow_path = _path
    comma_path = _path

    def line(self, path):
        return path

    def state_text(self, state):
        return state


@cache
def parser() -> Lark:
    """The LALR parser of ``subgoals.lark`` (start rules line, comma_path, state_text)."""
    return Lark.open(
        str(grammar_dir() / "subgoals.lark"),
        parser="lalr",
        start=["line", "comma_path", "state_text"],
        propagate_positions=True,
        maybe_placeholders=False,
        import_paths=[str(grammar_dir())],
        # Lark checks the hashes of imported grammars before it trusts its cache.
        cache=True,
    )


@cache
def _builder() -> Transformer:
    return merge_transformers(_AnswerBuilder(), ltlf=FormulaBuilder())


def _parse(text: str, start: str, file: str = "<answer>"):
    try:
        tree = parser().parse(text, start=start)
    except UnexpectedInput as err:
        raise syntax_error(err, text, file) from None
    try:
        return _builder().transform(tree)
    except VisitError as err:
        if isinstance(err.orig_exc, _EmptyAtom):
            raise err.orig_exc.located(text, file) from None
        raise err.orig_exc from None


def read_state(text: str, *, file: str = "<string>") -> State:
    """Parse one state string (``"Holding(Key_2) & At(Door)"``) into its literals.

    Raises:
        SpecSyntaxError: the text is no conjunction of literals.

    Examples:
        >>> [str(x) for x in read_state("Holding(Key_2) & !At(Door)")]
        ['Holding(Key_2)', '!At(Door)']
    """
    return _parse(text, "state_text", file)


def read_path_text(text: str, *, file: str = "<string>") -> list[State]:
    """Parse one path segment (a list or an arrow path) with the grammar."""
    path = _parse(text, "line", file)
    if len(path) == 1 and _bare_commas(text):
        try:
            return _parse(text, "comma_path", file)
        except SpecSyntaxError:
            pass
    return path


def _bare_commas(text: str) -> bool:
    """Whether text is atoms and commas only: no arrows, brackets or quotes at its top."""
    stripped = text.strip()
    if not stripped or stripped[0] in "[({" + _QUOTES or _ARROW_TEXT.search(text):
        return False
    depth = 0
    for char in stripped:
        depth += char == "("
        depth -= char == ")"
        if char == "," and depth == 0:
            return True
    return False


def _segments(line: str) -> Iterator[tuple[str, str]]:
    """Cut (prefix, path segment) pairs out of a line, best guess first.

    The first guess starts at the outermost bracket left open before the first
    atom-like token (or at that token); further guesses start at each later atom-like
    token, for chatter that mentions an atom before the path ("Key_2 works too, e.g.
    At(A) -> ..."). Each segment ends after the last atom-like token and the closing
    quotes and brackets that follow it. No atom-like token: no segment (chatter).
    """
    matches = _ATOM_LIKE.finditer(line)
    first = next(matches, None)
    if first is None:
        return
    last = first
    later: list[int] = []
    for match in matches:
        later.append(match.start())
        last = match
    keep = _QUOTES + ")]},"
    end = last.end()
    while end < len(line) and (line[end] in keep or line[end].isspace()):
        end += 1
    while end > 0 and (line[end - 1] == "," or line[end - 1].isspace()):
        end -= 1
    starts = []
    opened: list[int] = []
    for index, char in enumerate(line[: first.start()]):
        if char in "[({":
            opened.append(index)
        elif char in "])}" and opened:
            opened.pop()
    starts.append(opened[0] if opened else first.start())
    starts += later
    for start in starts:
        while start > 0 and (line[start - 1] in _QUOTES + "!~¬" or line[start - 1].isspace()):
            start -= 1
        yield line[:start].strip(), line[start:end].strip()


def _rescue(cuts: Iterator[tuple[str, str]], size: int) -> tuple[str, list[State]] | None:
    """The first later cut of a line that parses as a path of two or more states.

    At most :data:`MAX_RESCUES` cuts are tried, of at most ``max(size, _RESCUE_CHARS)``
    characters in all (``size``: the line's length).
    """
    budget = max(size, _RESCUE_CHARS)
    for prefix, segment in itertools.islice(cuts, MAX_RESCUES):
        budget -= len(segment)
        if budget < 0:
            return None
        try:
            states = read_path_text(segment)
        except SpecSyntaxError:
            continue
        if len(states) >= 2:
            return prefix, states
    return None


def read_answer(text: str) -> ReadAnswer:
    """Find the paths in a raw LLM answer.

    Args:
        text: the answer, with any chatter, code fences and markup.

    Returns:
        The paths in answer order, and the lines that looked like paths but did not
        parse (a line with an atom-like token that the grammar cannot read).

    Raises:
        InputError: the answer is longer than :data:`MAX_ANSWER_CHARS` characters.

    Examples:
        >>> text = '''Here you go:
        ... 1. At(A) -> Holding(K) -> At(Goal)
        ... 2. At(A) → Holding(K), At(D) → At(Goal)'''
        >>> [len(p.states) for p in read_answer(text).paths]
        [3, 3]
    """
    if len(text) > MAX_ANSWER_CHARS:
        raise InputError(f"the answer has {len(text):,} characters, more than the limit of "
                         f"{MAX_ANSWER_CHARS:,}")
    result = ReadAnswer()
    pending: list[tuple[int, State, str]] = []
    counter = [0]

    def next_index() -> int:
        counter[0] += 1
        return counter[0]

    def flush() -> None:
        if len(pending) >= 2:
            states = tuple(state for _, state, _ in pending)
            body = "\n".join(raw for _, _, raw in pending)
            result.paths.append(RawPath(states, pending[0][0], body, next_index()))
        pending.clear()

    for number, raw in enumerate(text.replace("\r\n", "\n").replace("\r", "\n").split("\n"), 1):
        line = raw.replace("**", "").strip().lstrip(">").strip()
        if not line or _FENCE.match(line):
            flush()
            continue
        cuts = _segments(line)
        head = next(cuts, None)
        if head is None:
            flush()
            continue
        prefix, segment = head
        try:
            states = read_path_text(segment, file=f"line {number}")
        except SpecSyntaxError as err:
            rescued = _rescue(cuts, len(line))
            if rescued is None:
                flush()
                offset = raw.find(segment)
                column = err.column + (offset if offset >= 0 else 0)
                shown = segment if len(segment) <= _QUOTE_LIMIT else \
                    segment[: _QUOTE_LIMIT - 3] + "..."
                result.problems.append(
                    f"path {next_index()}: cannot read {shown!r} (line {number}): "
                    f"{err.reason} at column {column}"
                )
                continue
            prefix, states = rescued
        if len(states) >= 2:
            flush()
            result.paths.append(RawPath(tuple(states), number, raw.strip(), next_index()))
        elif _ITEM_MARKER.fullmatch(prefix):
            pending.append((number, states[0], raw.strip()))
        elif _PATH_LABEL.search(prefix):
            flush()
            result.paths.append(RawPath(tuple(states), number, raw.strip(), next_index()))
        else:
            flush()  # a lone state inside chatter ("The goal is At(Green_Goal).")
    flush()
    return result


__all__ = ["MAX_ANSWER_CHARS", "RawPath", "ReadAnswer", "parser", "read_answer",
           "read_path_text", "read_state"]
