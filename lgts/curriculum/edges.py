"""Edge names: ``"src -> dst"`` with node names (canonical label strings)."""

from __future__ import annotations

from collections.abc import Iterable

from lgts.errors import InputError, UnknownNameError
from lgts.graphs.subgoal import ARROW, Edge, edge_name

__all__ = ["ARROW", "edge_name", "resolve_edge", "resolve_node"]


def resolve_edge(text: str, edges: Iterable[Edge], where: str = "") -> Edge:
    """The edge of ``edges`` that ``text`` names.

    ``text`` is ``"SRC -> DST"``; each side may be written with any spacing a formula
    allows (``Holding(Key_2)&At(Door)``), and is compared by its canonical string.

    Raises:
        UnknownNameError: no such edge; the message offers the closest edge name.
        InputError: ``text`` does not have exactly one ``->``.

    Examples:
        >>> resolve_edge("a->b", [("a", "b"), ("b", "c")])
        ('a', 'b')
    """
    edges = list(edges)
    prefix = f"{where}: " if where else ""
    parts = text.split("->")
    if len(parts) != 2:
        raise InputError(f"{prefix}edge {text!r} must have the form 'SRC -> DST'")
    key = (_canonical(parts[0]), _canonical(parts[1]))
    by_name = {(_canonical(s), _canonical(d)): (s, d) for s, d in edges}
    if key in by_name:
        return by_name[key]
    raise UnknownNameError("edge", edge_name(key), [edge_name(e) for e in edges], where=where)


def resolve_node(text: str, nodes: Iterable[str], where: str = "") -> str:
    """The node of ``nodes`` that ``text`` names, compared as :func:`resolve_edge` does.

    Raises:
        UnknownNameError: no such node; the message offers the closest node name.

    Examples:
        >>> resolve_node("Holding(Key_2)&At(Door)", ["s", "Holding(Key_2) & At(Door)"])
        'Holding(Key_2) & At(Door)'
    """
    nodes = list(nodes)
    by_name = {_canonical(node): node for node in nodes}
    key = _canonical(text)
    if key in by_name:
        return by_name[key]
    raise UnknownNameError("node", key, nodes, where=where)


def _canonical(node: str) -> str:
    """A node name with its label printed canonically (a ``#n`` suffix is kept)."""
    node = node.strip()
    base, sep, suffix = node.partition("#")
    try:
        from lgts.logic import parse, to_string

        base = to_string(parse(base))
    except InputError:
        base = " ".join(base.split())
    return base + (sep + suffix.strip() if sep else "")
