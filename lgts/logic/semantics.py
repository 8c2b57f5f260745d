"""Finite-trace semantics, evaluated directly on a trace.

A trace is a non-empty sequence of letters; a letter is the set of atom names true at
that position (any iterable of strings, or of :class:`~lgts.logic.formula.Atom`).
A formula holds on a trace when it holds at position 0. With ``n`` positions
``0 .. n-1``:

- ``last`` holds at ``n-1`` only; ``end`` holds at no position (it marks the empty
  remainder after the trace, which no position of a non-empty trace is).
- ``X f`` (strong) holds at ``i`` iff ``i+1 < n`` and ``f`` holds at ``i+1``;
  ``WX f`` (weak) iff ``i+1 = n`` or ``f`` holds at ``i+1``. So ``X true`` means "not
  last" and ``WX false`` means ``last``.
- ``f U g`` needs ``g`` at some ``j >= i`` with ``f`` at ``i .. j-1``; ``f R g`` is
  ``!(!f U !g)``; ``f W g`` is ``(f U g) | G f``; ``f M g`` is ``(f R g) & F f``.
- ``F f`` and ``G f`` range over ``i .. n-1``.

Each sub-formula is computed once for all positions (as a bit set), so evaluation is
linear in the size of the formula times the length of the trace.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from lgts.errors import InputError
from lgts.logic import formula as F


def letter(items: Iterable[str | F.Atom]) -> frozenset[str]:
    """Normalise a letter to a frozenset of atom names."""
    if isinstance(items, str):
        raise TypeError(f"a letter is a set of atom names, not the string {items!r}")
    return frozenset(item.name if isinstance(item, F.Atom) else str(item) for item in items)


def holds(formula: F.Formula, trace: Sequence[Iterable[str | F.Atom]]) -> bool:
    """Whether ``formula`` holds at position 0 of the non-empty ``trace``.

    Examples:
        >>> from lgts.logic import parse
        >>> holds(parse("F(a & X b)"), [{"a"}, {"b"}])
        True
        >>> holds(parse("F(a & X b)"), [{"b"}, {"a"}])
        False
        >>> holds(parse("G a"), [{"a"}, {"a"}])
        True
    """
    letters = [letter(item) for item in trace]
    if not letters:
        raise InputError("traces are non-empty: got a trace with no letters")
    return bool(positions(formula, letters) & 1)


def positions(formula: F.Formula, letters: Sequence[frozenset[str]]) -> int:
    """Return a bit set: bit ``i`` is set iff ``formula`` holds at position ``i``."""
    n = len(letters)
    full = (1 << n) - 1
    last_bit = 1 << (n - 1)
    values: dict[F.Formula, int] = {}
    for node in F.subformulas(formula):
        values[node] = _evaluate(node, values, letters, n, full, last_bit)
    return values[formula]


def _evaluate(node, values, letters, n, full, last_bit) -> int:  # noqa: C901
    if isinstance(node, F.Atom):
        name = node.name
        bits = 0
        for i, item in enumerate(letters):
            if name in item:
                bits |= 1 << i
        return bits
    if isinstance(node, F.TrueF):
        return full
    if isinstance(node, (F.FalseF, F.End)):
        return 0
    if isinstance(node, F.Last):
        return last_bit
    if isinstance(node, F.UNARY):
        arg = values[node.arg]
        if isinstance(node, F.Not):
            return ~arg & full
        if isinstance(node, F.Next):
            return arg >> 1
        if isinstance(node, F.WeakNext):
            return (arg >> 1) | last_bit
        if isinstance(node, F.Eventually):
            return (1 << arg.bit_length()) - 1
        # Always: the positions after the last one where arg fails
        zeros = ~arg & full
        return full & ~((1 << zeros.bit_length()) - 1)
    left, right = values[node.left], values[node.right]
    if isinstance(node, F.And):
        return left & right
    if isinstance(node, F.Or):
        return left | right
    if isinstance(node, F.Implies):
        return (~left & full) | right
    if isinstance(node, F.Equiv):
        return ~(left ^ right) & full
    if isinstance(node, F.Until):
        return _until(left, right, n)
    if isinstance(node, F.Release):
        return _release(left, right, n)
    if isinstance(node, F.WeakUntil):
        zeros = ~left & full
        always_left = full & ~((1 << zeros.bit_length()) - 1)
        return _until(left, right, n) | always_left
    if isinstance(node, F.StrongRelease):
        return _until(right, left & right, n)
    raise TypeError(f"not a formula node: {node!r}")


def _until(left: int, right: int, n: int) -> int:
    result = 0
    current = 0
    for i in range(n - 1, -1, -1):
        bit = 1 << i
        current = 1 if (right & bit) or ((left & bit) and current) else 0
        if current:
            result |= bit
    return result


def _release(left: int, right: int, n: int) -> int:
    result = 0
    current = 1  # past the end the obligation is met
    for i in range(n - 1, -1, -1):
        bit = 1 << i
        current = 1 if (right & bit) and ((left & bit) or current) else 0
        if current:
            result |= bit
    return result


def evaluate(formula: F.Formula, item: Iterable[str | F.Atom]) -> bool:
    """Evaluate a propositional formula on one letter.

    A temporal formula is read on the one-letter trace made of that letter.

    Examples:
        >>> from lgts.logic import parse
        >>> evaluate(parse("Holding(Key_1) & !At(Lava)"), {"Holding(Key_1)"})
        True
    """
    names = letter(item)
    try:
        return _prop(formula, names, _SHALLOW)
    except _TooDeep:
        return _prop_deep(formula, names)


#: Nesting that evaluate() walks by recursion (fast); deeper formulas use an explicit stack.
_SHALLOW = 64


class _TooDeep(Exception):
    """The formula is nested deeper than the recursive evaluation goes."""


def _prop(node: F.Formula, names: frozenset[str], budget: int) -> bool:
    if isinstance(node, F.Atom):
        return node.name in names
    if not budget:
        raise _TooDeep
    if isinstance(node, F.Not):
        return not _prop(node.arg, names, budget - 1)
    if isinstance(node, F.And):
        return _prop(node.left, names, budget - 1) and _prop(node.right, names, budget - 1)
    if isinstance(node, F.Or):
        return _prop(node.left, names, budget - 1) or _prop(node.right, names, budget - 1)
    if isinstance(node, F.TrueF):
        return True
    if isinstance(node, F.FalseF):
        return False
    return holds(node, [names])


# Continuations on the stack of _prop_deep: what to do once the left operand is known.
_NOT, _AND, _OR, _EQUIV = range(4)


def _prop_deep(root: F.Formula, names: frozenset[str]) -> bool:
    """Evaluate on one letter with an explicit stack; ``&``, ``|``, ``->`` short-circuit."""
    values: list[bool] = []
    # Formulas to evaluate, and (continuation, right operand) pairs.
    stack: list[F.Formula | tuple[int, F.Formula | None]] = [root]
    while stack:
        node = stack.pop()
        if isinstance(node, tuple):
            kind, right = node
            if kind == _NOT:
                values[-1] = not values[-1]
            elif kind == _EQUIV:  # both operands are known
                values.append(values.pop() == values.pop())
            elif values[-1] != (kind == _OR):  # true & r, false | r: r decides
                values.pop()
                stack.append(right)  # type: ignore[arg-type]
            # else false & r, true | r: the left operand is the value
        elif isinstance(node, F.Atom):
            values.append(node.name in names)
        elif isinstance(node, F.Not):
            stack.append((_NOT, None))
            stack.append(node.arg)
        elif isinstance(node, (F.And, F.Or)):
            stack.append((_AND if isinstance(node, F.And) else _OR, node.right))
            stack.append(node.left)
        elif isinstance(node, F.Implies):  # !left | right
            stack.append((_OR, node.right))
            stack.append((_NOT, None))
            stack.append(node.left)
        elif isinstance(node, F.Equiv):
            stack.append((_EQUIV, None))
            stack.append(node.right)
            stack.append(node.left)
        elif isinstance(node, F.TrueF):
            values.append(True)
        elif isinstance(node, F.FalseF):
            values.append(False)
        else:  # a temporal operator: read on the one-letter trace
            values.append(bool(positions(node, [names]) & 1))
    return values[0]
