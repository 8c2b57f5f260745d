"""Propositional labels as BDDs, and prime implicants of guards.

Sub-goal graphs compare labels by propositional equivalence and read the oracle's
sub-goals off DFA guards as prime implicants. Everything here works in the BDD
manager all automata share (:func:`lgts.automata.bdd.manager`), so a label's BDD can
be conjoined with a DFA guard directly.

A *cube* is a conjunction of literals, kept as a frozenset of ``(atom, polarity)``
pairs; its canonical :class:`~lgts.logic.Formula` lists the literals sorted by atom
name. The prime implicants of a function are computed on its BDD with the recursion of
Coudert and Madre (1992): with ``x`` the top variable and ``f0``, ``f1`` the cofactors,

    P(f) = P(f0 & f1)  ∪  !x · (P(f0) - P(f0 & f1))  ∪  x · (P(f1) - P(f0 & f1))

memoised on BDD nodes. The set of all primes is the Blake canonical form of the
function: two guards are equivalent exactly when their primes are equal.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from lgts.errors import InputError
from lgts.logic import formula as F
from lgts.logic.printer import to_string

#: A conjunction of literals: ``frozenset({("a", True), ("b", False)})`` is ``a & !b``.
Cube = frozenset[tuple[str, bool]]

Function = Any  #: a BDD node of the shared manager


def _manager() -> Any:
    from lgts.automata.bdd import manager

    return manager()


def bdd_of(formula: F.Formula) -> Function:
    """The BDD of a propositional formula in the shared manager.

    Raises:
        InputError: the formula has a temporal operator.

    Examples:
        >>> from lgts.logic import parse
        >>> bdd_of(parse("a -> b")) == bdd_of(parse("!a | b"))
        True
    """
    if not F.is_propositional(formula):
        raise InputError(f"expected a propositional formula, got {to_string(formula)!r}")
    return _manager().from_formula(formula)


def equivalent(left: F.Formula, right: F.Formula) -> bool:
    """Whether two propositional formulas are equivalent."""
    return bdd_of(left) == bdd_of(right)


def implies(left: F.Formula, right: F.Formula) -> bool:
    """Whether every letter satisfying ``left`` satisfies ``right``.

    Examples:
        >>> from lgts.logic import parse
        >>> implies(parse("a & b"), parse("a")), implies(parse("a"), parse("a & b"))
        (True, False)
    """
    return (bdd_of(left) & ~bdd_of(right)) == _manager().false


def satisfiable(formula: F.Formula) -> bool:
    """Whether some letter satisfies the propositional ``formula``."""
    return bdd_of(formula) != _manager().false


def prime_cubes(guard: Function) -> list[Cube]:
    """All prime implicants of ``guard``, in canonical order (see :func:`cube_key`).

    Examples:
        >>> from lgts.logic import parse
        >>> [str(cube_formula(c)) for c in prime_cubes(bdd_of(parse("a & b | !a & c")))]
        ['a & b', '!a & c', 'b & c']
    """
    return sorted(_primes(guard, _manager(), {}), key=cube_key)


def _primes(u: Function, mgr: Any, memo: dict[Any, frozenset[Cube]]) -> frozenset[Cube]:
    if u == mgr.false:
        return frozenset()
    if u == mgr.true:
        return frozenset({frozenset()})
    cached = memo.get(u)
    if cached is not None:
        return cached
    top = u.var
    low = mgr.bdd.let({top: False}, u)
    high = mgr.bdd.let({top: True}, u)
    both = _primes(low & high, mgr, memo)
    result = set(both)
    result.update(cube | {(top, False)} for cube in _primes(low, mgr, memo) - both)
    result.update(cube | {(top, True)} for cube in _primes(high, mgr, memo) - both)
    frozen = frozenset(result)
    memo[u] = frozen
    return frozen


def canonical_formula(guard: Function) -> F.Formula:
    """A canonical formula of ``guard``: the disjunction of its prime implicants."""
    return F.disjunction(cube_formula(cube) for cube in prime_cubes(guard))


def cube_key(cube: Cube) -> tuple[int, list[tuple[str, bool]]]:
    """Sort key of cubes: fewer literals first, then by atom name (positive first)."""
    return len(cube), sorted((name, not positive) for name, positive in cube)


def cube_formula(cube: Cube) -> F.Formula:
    """The conjunction of the cube's literals, sorted by atom name; ``true`` when empty."""
    parts: list[F.Formula] = []
    for name, positive in sorted(cube):
        atom = F.Atom(name)
        parts.append(atom if positive else F.Not(atom))
    return F.conjunction(parts)


def positive_atoms(cube: Cube) -> frozenset[str]:
    """The atoms of the cube's positive literals."""
    return frozenset(name for name, positive in cube if positive)


def positive_formula(atoms: Iterable[str]) -> F.Formula:
    """The conjunction of the atoms, sorted by name; ``true`` when there are none."""
    return F.conjunction(F.Atom(name) for name in sorted(atoms))
