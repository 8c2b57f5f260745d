"""Graph edit distance between sub-goal graphs, exact, by integer programming.

Computing the graph edit distance is NP-hard; the integer program below is solved by
branch and bound (HiGHS through :func:`scipy.optimize.milp`), whose worst case is
exponential in the number of nodes. It is exact with a proof of optimality on the
graphs this project meets (LLM and oracle graphs of tens of nodes: well under a
second), but can take long on large pairs of unrelated graphs; pass ``timeout`` to
bound the time, and read :attr:`GEDResult.exact` to know whether the value was proven
optimal (otherwise it is the cost of the best edit path found, an upper bound, and
:attr:`GEDResult.lower_bound` is the proven lower bound).

Small pairs (a few nodes, such as the paper's DoorKey graphs) are solved first by a
depth-first branch and bound in pure Python (:func:`search_edit`), also exact, which
saves the half second importing scipy's optimiser takes; past a budget of search
nodes it hands over to the integer program.

Costs (the paper's): substituting a node costs 0 when the two labels are equivalent
propositional formulas and 1 otherwise; deleting or inserting a node or an edge costs
1; edges carry no labels, so matching an edge costs 0. The two start nodes match each
other by their role (at cost 0, whatever their labels say: a start label describes where
the environment starts, not a sub-goal) and match no other node.

The program is the node/edge assignment formulation of Lerouge et al. (2017, "New
binary linear programming formulation to compute the graph edit distance", F2) for
directed graphs: a binary ``x[i, k]`` when node ``i`` of the first graph is matched to
node ``k`` of the second, and ``y[e, f]`` when edge ``e = (i, j)`` is matched to edge
``f = (k, q)``; each node is matched at most once, and an edge is matched only along
its endpoints' matching (``sum over f leaving k of y[e, f] <= x[i, k]`` and three more
families of the same shape). With ``x`` integral those constraints make ``y`` integral,
so ``y`` is left continuous. The objective is the total cost, the constant part being
"delete every node and edge of the first graph, insert every one of the second".
Before the program runs, a bipartite assignment of node stars
(:func:`scipy.optimize.linear_sum_assignment`) improved by iterated local search (swaps
and moves priced from the edges they touch, random kicks out of local optima) gives an
edit path; the program only looks for a strictly cheaper one (an objective cutoff one below,
the costs being integers), and when there is none the heuristic path is proven optimal.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from lgts.names import GED_METHODS, GedMethod
from lgts.validate import check_float

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray
    from scipy.optimize import OptimizeResult
    from scipy.optimize._milp import _OptionsMILP

    from lgts.graphs.subgoal import SubgoalGraph

__all__ = ["EditSolution", "GEDResult", "graph_edit_distance", "optimize_edit", "search_edit"]

#: Search nodes :func:`search_edit` may expand before the integer program takes over
#: (a few milliseconds of Python; enough for LLM-vs-oracle pairs, which are close).
SEARCH_BUDGET = 300
#: Graphs larger than this go straight to the integer program under ``method="auto"``.
SEARCH_MAX_NODES = 12


@dataclass(frozen=True)
class EditSolution:
    """An optimal (or best found) edit path between two index graphs.

    Attributes:
        value: the total cost; None when no edit path costs at most the upper bound.
        exact: whether ``value`` is proven optimal (or, with value None, whether it is
            proven that no edit path within the upper bound exists).
        lower_bound: a proven lower bound on the distance.
        node_match: the matched pairs ``(i, k)``; unmatched nodes are deleted/inserted.
        edge_match: the matched edge pairs ``((i, j), (k, q))``.
        seconds: solver wall-clock time.
        status: the solver's message.
        method: ``"ilp"`` or ``"search"``.
    """

    value: float | None
    exact: bool
    lower_bound: float
    node_match: tuple[tuple[int, int], ...]
    edge_match: tuple[tuple[tuple[int, int], tuple[int, int]], ...]
    seconds: float
    status: str
    method: str = "ilp"


def _dual_bound(dual: float | None, constant: float, integral: bool) -> float:
    """The lower bound HiGHS proved (its MIP dual bound plus the objective's constant).

    With integral costs the distance is an integer, so the bound rounds up.
    """
    lb = max(0.0, constant + dual) if dual is not None and math.isfinite(dual) else 0.0
    return float(math.ceil(lb - 1e-6)) if integral else lb


@dataclass(frozen=True)
class _EditProblem:
    """Two directed graphs on node indices and the costs of editing the first into the second.

    What the heuristic, the local search and the path pricing share.

    Attributes:
        n1: number of nodes of the first graph (nodes ``0 .. n1-1``).
        edges1: its directed edges.
        n2: number of nodes of the second graph.
        edges2: its directed edges.
        cost: ``cost[i][k]``, the cost of substituting node ``i`` by ``k``.
        forced: pairs ``(i, k)`` that must be matched.
        unit: the costs of deleting a node, inserting a node, deleting an edge and
            inserting an edge, in that order.
    """

    n1: int
    edges1: Sequence[tuple[int, int]]
    n2: int
    edges2: Sequence[tuple[int, int]]
    cost: Sequence[Sequence[float]]
    forced: Sequence[tuple[int, int]] = ()
    unit: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)

    @property
    def adj2(self) -> frozenset[tuple[int, int]]:
        """The edges of the second graph, as a set."""
        return frozenset(self.edges2)

    @property
    def constant(self) -> float:
        """The cost of deleting every node and edge of the first graph, inserting the second's."""
        node_del, node_ins, edge_del, edge_ins = self.unit
        return (self.n1 * node_del + self.n2 * node_ins + len(self.edges1) * edge_del
                + len(self.edges2) * edge_ins)


def _matched_edges(
    edges1: Sequence[tuple[int, int]],
    mapping: Mapping[int, int | None],
    adj2: AbstractSet[tuple[int, int]],
) -> tuple[tuple[tuple[int, int], tuple[int, int]], ...]:
    """The edges of the first graph whose ends' images are an edge of the second, paired."""
    matched = []
    for i, j in edges1:
        k, q = mapping.get(i), mapping.get(j)
        if k is not None and q is not None and (k, q) in adj2:
            matched.append(((i, j), (k, q)))
    return tuple(matched)


def optimize_edit(
    n1: int,
    edges1: Sequence[tuple[int, int]],
    n2: int,
    edges2: Sequence[tuple[int, int]],
    node_cost: Sequence[Sequence[float]],
    *,
    forced: Sequence[tuple[int, int]] = (),
    node_del_cost: float = 1.0,
    node_ins_cost: float = 1.0,
    edge_del_cost: float = 1.0,
    edge_ins_cost: float = 1.0,
    timeout: float | None = None,
    upper_bound: float | None = None,
) -> EditSolution:
    """Solve the edit-distance integer program between two directed graphs on indices.

    Args:
        n1: number of nodes of the first graph (nodes ``0 .. n1-1``).
        edges1: its directed edges.
        n2: number of nodes of the second graph.
        edges2: its directed edges.
        node_cost: ``node_cost[i][k]``, the cost of substituting node ``i`` by ``k``.
        forced: pairs ``(i, k)`` that must be matched (neither node matches another).
        node_del_cost: cost of deleting a node of the first graph.
        node_ins_cost: cost of inserting a node of the second graph.
        edge_del_cost: cost of deleting an edge of the first graph.
        edge_ins_cost: cost of inserting an edge of the second graph.
        timeout: solver time limit in seconds; None for no limit.
        upper_bound: only edit paths costing at most this are looked for.

    Returns:
        The solution; ``exact`` says whether its value is proven optimal.

    Raises:
        ValueError: a cost matrix of the wrong shape, an edge or forced pair naming a
            node out of range, or a non-positive timeout.
    """
    problem = _checked_problem(
        n1, edges1, n2, edges2, node_cost, forced,
        (node_del_cost, node_ins_cost, edge_del_cost, edge_ins_cost), timeout,
    )
    if problem.n1 == 0 or problem.n2 == 0:  # no variables: delete and insert everything
        value = problem.constant
        ok = upper_bound is None or value <= upper_bound
        return EditSolution(value if ok else None, True, value, (), (), 0.0, "empty graphs")
    program = _Program.of(problem)
    started = time.perf_counter()
    # A good edit path first: the program then only looks for a strictly cheaper one
    # (an objective cutoff), and proves the heuristic path optimal when there is none.
    heuristic: tuple[float, list[int | None]] | None = _heuristic_path(
        problem, None if timeout is None else started + timeout / 4
    )
    cutoff = upper_bound
    if heuristic is not None and (upper_bound is None or heuristic[0] <= upper_bound):
        # strictly below the heuristic's cost: by 1 with integral costs
        cutoff = heuristic[0] - (1.0 if program.integral else 1e-9)
    else:
        heuristic = None
    if cutoff is not None:
        program.add_row([(c, v) for c, v in enumerate(program.objective) if v],
                        cutoff - program.constant)
    # the trivial edit path: match only the forced pairs, delete and insert the rest
    trivial = program.constant + sum(
        float(program.objective[program.xi(i, k)]) for i, k in problem.forced
    )
    result = program.solve(_milp_options(program.integral, trivial, timeout, started))
    seconds = time.perf_counter() - started
    if result.x is None and heuristic is not None:
        return _heuristic_solution(problem, program, result, heuristic, seconds)
    if result.x is None:
        return _fallback_solution(problem, program, result, upper_bound, trivial, seconds)
    return _program_solution(problem, program, result, seconds)


def _checked_problem(
    n1: int,
    edges1: Sequence[tuple[int, int]],
    n2: int,
    edges2: Sequence[tuple[int, int]],
    node_cost: Sequence[Sequence[float]],
    forced: Sequence[tuple[int, int]],
    unit: tuple[float, float, float, float],
    timeout: float | None,
) -> _EditProblem:
    """The arguments of :func:`optimize_edit`, checked, as a problem (costs as floats)."""
    import numpy as np

    pairs1 = [(int(i), int(j)) for i, j in edges1]
    pairs2 = [(int(k), int(q)) for k, q in edges2]
    fixed = [(int(i), int(k)) for i, k in forced]
    if len(node_cost) != n1 or any(len(row) != n2 for row in node_cost):
        raise ValueError(f"node_cost must be {n1} x {n2}")
    cost = np.asarray(node_cost, dtype=float).reshape(n1, n2)
    for name, edges, n in (("edges1", pairs1, n1), ("edges2", pairs2, n2)):
        for edge in edges:
            if not all(0 <= v < n for v in edge):
                raise ValueError(f"{name}: edge {edge} names a node outside 0..{n - 1}")
    for i, k in fixed:
        if not (0 <= i < n1 and 0 <= k < n2):
            raise ValueError(f"forced pair {(i, k)} is out of range")
    if timeout is not None:
        check_float("timeout", timeout, low=0, low_open=True)
    if len({i for i, _ in fixed}) != len(fixed) or len({k for _, k in fixed}) != len(fixed):
        raise ValueError(f"forced pairs must be a matching; got {list(fixed)}")
    return _EditProblem(n1, pairs1, n2, pairs2, cost.tolist(), fixed, unit)


@dataclass
class _Program:
    """The integer program of an edit problem: variables ``x`` (nodes) then ``y`` (edges).

    Attributes:
        n_x: the number of node variables ``x[i, k]``.
        n_y: the number of edge variables ``y[e, f]``.
        n2: the second graph's number of nodes.
        m2: the second graph's number of edges.
        constant: the objective's constant part (:attr:`_EditProblem.constant`).
        integral: whether every cost is an integer (then so is the distance).
        objective: the objective's coefficients.
        lower: the variables' lower bounds.
        upper: the variables' upper bounds.
        rows: the constraint matrix's row of each entry.
        cols: its column of each entry.
        vals: its value of each entry.
        row_lower: each row's lower bound.
        row_upper: each row's upper bound.
    """

    n_x: int
    n_y: int
    n2: int
    m2: int
    constant: float
    integral: bool
    objective: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    rows: list[int] = field(default_factory=list)
    cols: list[int] = field(default_factory=list)
    vals: list[float] = field(default_factory=list)
    row_lower: list[float] = field(default_factory=list)
    row_upper: list[float] = field(default_factory=list)

    @classmethod
    def of(cls, problem: _EditProblem) -> _Program:
        """The program of ``problem``: objective, bounds (forced pairs fixed), constraints."""
        import numpy as np

        node_del, node_ins, edge_del, edge_ins = problem.unit
        n1, n2, m1, m2 = problem.n1, problem.n2, len(problem.edges1), len(problem.edges2)
        cost = np.asarray(problem.cost, dtype=float).reshape(n1, n2)
        n_x, n_y = n1 * n2, m1 * m2
        objective = np.empty(n_x + n_y)
        objective[:n_x] = (cost - node_del - node_ins).ravel()
        objective[n_x:] = -(edge_del + edge_ins)
        integral = all(float(v).is_integer() for v in problem.unit) and bool(
            np.all(np.mod(cost, 1) == 0)
        )
        program = cls(n_x, n_y, n2, m2, problem.constant, integral, objective,
                      np.zeros(n_x + n_y), np.ones(n_x + n_y))
        program.fix_forced(problem)
        # When no substitution costs more than a deletion plus an insertion, matching two
        # unmatched nodes never costs more (and can only let edges match): some optimal
        # edit path matches every node of the smaller graph. Saying so tightens the LP.
        program.add_node_rows(n1, float(cost.max()) <= node_del + node_ins)
        program.add_edge_rows(problem.edges1, problem.edges2)
        return program

    def xi(self, i: int, k: int) -> int:
        """The column of ``x[i, k]``."""
        return i * self.n2 + k

    def yi(self, e: int, f: int) -> int:
        """The column of ``y[e, f]`` (edge indices)."""
        return self.n_x + e * self.m2 + f

    def add_row(self, entries: list[tuple[int, float]], bound: float,
                low: float = -math.inf) -> None:
        """The constraint ``low <= sum of value * variable over entries <= bound``."""
        r = len(self.row_upper)
        for c, v in entries:
            self.rows.append(r)
            self.cols.append(c)
            self.vals.append(v)
        self.row_lower.append(low)
        self.row_upper.append(bound)

    def fix_forced(self, problem: _EditProblem) -> None:
        """Bounds that match each forced pair and match neither of its nodes to another."""
        for i, k in problem.forced:
            self.upper[[self.xi(i, other) for other in range(problem.n2)]] = 0.0
            self.upper[[self.xi(other, k) for other in range(problem.n1)]] = 0.0
        for i, k in problem.forced:
            self.upper[self.xi(i, k)] = self.lower[self.xi(i, k)] = 1.0

    def add_node_rows(self, n1: int, full: bool) -> None:
        """Each node matched at most once (exactly once in the smaller graph when ``full``)."""
        n2 = self.n2
        for i in range(n1):
            self.add_row([(self.xi(i, k), 1.0) for k in range(n2)], 1.0,
                         1.0 if full and n1 <= n2 else -math.inf)
        for k in range(n2):
            self.add_row([(self.xi(i, k), 1.0) for i in range(n1)], 1.0,
                         1.0 if full and n2 <= n1 else -math.inf)

    def add_edge_rows(self, edges1: Sequence[tuple[int, int]],
                      edges2: Sequence[tuple[int, int]]) -> None:
        """An edge matched only along its endpoints' matching, in the four directions."""
        out1, in1 = _incident(edges1)
        out2, in2 = _incident(edges2)
        for e, (i, j) in enumerate(edges1):
            for k, fs in out2.items():
                self.add_row([(self.yi(e, f), 1.0) for f in fs] + [(self.xi(i, k), -1.0)], 0.0)
            for q, fs in in2.items():
                self.add_row([(self.yi(e, f), 1.0) for f in fs] + [(self.xi(j, q), -1.0)], 0.0)
        for f, (k, q) in enumerate(edges2):
            for i, es in out1.items():
                self.add_row([(self.yi(e, f), 1.0) for e in es] + [(self.xi(i, k), -1.0)], 0.0)
            for j, es in in1.items():
                self.add_row([(self.yi(e, f), 1.0) for e in es] + [(self.xi(j, q), -1.0)], 0.0)

    def solve(self, options: _OptionsMILP) -> OptimizeResult:
        """Run HiGHS on the program."""
        import numpy as np
        from scipy.optimize import Bounds, LinearConstraint, milp
        from scipy.sparse import coo_matrix

        n_vars = self.n_x + self.n_y
        matrix = coo_matrix(
            (np.asarray(self.vals, dtype=float),
             (np.asarray(self.rows, dtype=np.int64), np.asarray(self.cols, dtype=np.int64))),
            shape=(len(self.row_upper), n_vars),
        ).tocsr()
        return milp(
            self.objective,
            integrality=np.concatenate([np.ones(self.n_x), np.zeros(self.n_y)]),
            bounds=Bounds(self.lower, self.upper),
            constraints=LinearConstraint(matrix, np.asarray(self.row_lower),
                                         np.asarray(self.row_upper)),
            options=options,
        )


def _incident(
    edges: Sequence[tuple[int, int]],
) -> tuple[dict[int, list[int]], dict[int, list[int]]]:
    """The indices of the edges leaving and entering each node (only nodes that have some)."""
    out: dict[int, list[int]] = {}
    into: dict[int, list[int]] = {}
    for e, (i, j) in enumerate(edges):
        out.setdefault(i, []).append(e)
        into.setdefault(j, []).append(e)
    return out, into


def _milp_options(integral: bool, trivial: float, timeout: float | None,
                  started: float) -> _OptionsMILP:
    """HiGHS's options: the gap that proves optimality, and the time left."""
    options: _OptionsMILP = {"presolve": True}
    if integral:
        # costs are integers: a gap below 1 proves optimality, so stop there
        options["mip_rel_gap"] = 0.5 / max(1.0, abs(trivial))
    else:
        options["mip_rel_gap"] = 0.0
    if timeout is not None:
        options["time_limit"] = max(1e-3, float(timeout) - (time.perf_counter() - started))
    return options


def _heuristic_solution(
    problem: _EditProblem,
    program: _Program,
    result: OptimizeResult,
    heuristic: tuple[float, list[int | None]],
    seconds: float,
) -> EditSolution:
    """Nothing cheaper than the heuristic path was found: optimal if proven infeasible."""
    h_value, h_map = heuristic
    if program.integral:
        h_value = float(round(h_value))
    exact = result.status == 2
    if exact:
        lb = h_value
    else:
        dual = getattr(result, "mip_dual_bound", None)
        lb = min(_dual_bound(dual, program.constant, program.integral), h_value)
    node_match = tuple((i, k) for i, k in enumerate(h_map) if k is not None)
    edge_match = _matched_edges(problem.edges1, dict(enumerate(h_map)), problem.adj2)
    return EditSolution(h_value, exact, float(lb), node_match, edge_match, seconds,
                        "heuristic edit path" + (" proven optimal" if exact else ""))


def _fallback_solution(
    problem: _EditProblem,
    program: _Program,
    result: OptimizeResult,
    upper_bound: float | None,
    trivial: float,
    seconds: float,
) -> EditSolution:
    """No incumbent: nothing within the upper bound, or the time ran out first."""
    if result.status == 2:  # infeasible: nothing within the upper bound
        bound = upper_bound if upper_bound is not None else program.constant
        return EditSolution(None, True, float(bound), (), (), seconds, result.message)
    # time limit without an incumbent: fall back to the trivial edit path
    lb = _dual_bound(getattr(result, "mip_dual_bound", None), program.constant, False)
    ok = upper_bound is None or trivial <= upper_bound
    matched = tuple(sorted(problem.forced)) if ok else ()
    return EditSolution(trivial if ok else None, False, float(lb), matched, (), seconds,
                        result.message)


def _program_solution(
    problem: _EditProblem, program: _Program, result: OptimizeResult, seconds: float
) -> EditSolution:
    """The edit path of the program's incumbent, and whether it is proven optimal."""
    z = result.x
    value = float(program.constant + program.objective @ z)
    if program.integral:
        value = float(round(value))
    exact = result.status == 0
    if exact:
        lb = value
    else:
        dual = getattr(result, "mip_dual_bound", None)
        lb = _dual_bound(dual, program.constant, program.integral)
        exact = lb >= value - 1e-9
    node_match = tuple(
        (i, k) for i in range(problem.n1) for k in range(problem.n2)
        if z[program.xi(i, k)] > 0.5
    )
    edges1, edges2 = problem.edges1, problem.edges2
    edge_match = tuple(
        (edges1[e], edges2[f]) for e in range(len(edges1)) for f in range(len(edges2))
        if z[program.yi(e, f)] > 0.5
    )
    return EditSolution(value, exact, float(lb), node_match, edge_match, seconds,
                        result.message)


def _path_cost(problem: _EditProblem, mapping: Sequence[int | None]) -> float:
    """The cost of the edit path that matches ``i`` to ``mapping[i]`` (None: deleted)."""
    node_del, node_ins, edge_del, edge_ins = problem.unit
    adj2 = problem.adj2
    total = 0.0
    used = 0
    for i, k in enumerate(mapping):
        if k is None:
            total += node_del
        else:
            total += problem.cost[i][k]
            used += 1
    total += (problem.n2 - used) * node_ins
    kept = 0
    for i, j in problem.edges1:
        k, q = mapping[i], mapping[j]
        if k is not None and q is not None and (k, q) in adj2:
            kept += 1
    return total + (len(problem.edges1) - kept) * edge_del + (len(adj2) - kept) * edge_ins


def _heuristic_path(
    problem: _EditProblem, deadline: float | None = None
) -> tuple[float, list[int | None]]:
    """A good edit path: a bipartite assignment of stars, then local search.

    The assignment (:func:`scipy.optimize.linear_sum_assignment` on the square matrix of
    Riesen and Bunke's bipartite heuristic) prices matching ``i`` to ``k`` as the label
    cost plus half the out- and in-degree differences; :func:`_local_search` then
    improves it. Forced pairs stay matched.
    """
    from scipy.optimize import linear_sum_assignment

    n1, n2 = problem.n1, problem.n2
    rows, cols = linear_sum_assignment(_star_matrix(problem))
    mapping: list[int | None] = [None] * n1
    for r, c in zip(rows, cols):
        if r < n1 and c < n2:
            mapping[r] = int(c)
    _, mapping = _local_search(problem, mapping, deadline)
    # the search prices moves by their changes, summed; the path's cost, recomputed
    # whole, is free of rounding
    return _path_cost(problem, mapping), mapping


def _star_matrix(problem: _EditProblem) -> NDArray[np.float64]:
    """Riesen and Bunke's square cost matrix: substitutions, then deletions and insertions."""
    import numpy as np

    n1, n2, cost = problem.n1, problem.n2, problem.cost
    node_del, node_ins, edge_del, edge_ins = problem.unit
    out1, in1, out2, in2 = [0] * n1, [0] * n1, [0] * n2, [0] * n2
    for i, j in problem.edges1:
        out1[i] += 1
        in1[j] += 1
    for k, q in problem.edges2:
        out2[k] += 1
        in2[q] += 1

    def star(a: int, b: int) -> float:
        return max(0, a - b) * edge_del + max(0, b - a) * edge_ins

    big = 1e9
    size = n1 + n2
    matrix = np.full((size, size), big)
    matrix[n1:, n2:] = 0.0
    for i in range(n1):
        for k in range(n2):
            matrix[i, k] = cost[i][k] + 0.5 * (star(out1[i], out2[k]) + star(in1[i], in2[k]))
        matrix[i, n2 + i] = node_del + 0.5 * (out1[i] + in1[i]) * edge_del
    for k in range(n2):
        matrix[n1 + k, k] = node_ins + 0.5 * (out2[k] + in2[k]) * edge_ins
    for i, k in problem.forced:
        row = matrix[i, k]
        matrix[i, :] = big
        matrix[:, k] = big
        matrix[i, k] = row
    return matrix


#: Perturbations without a better edit path after which :func:`_local_search` stops,
#: per node of the first graph.
PATIENCE_PER_NODE = 2


def _local_search(
    problem: _EditProblem,
    mapping: list[int | None],
    deadline: float | None = None,
    seed: int = 0,
) -> tuple[float, list[int | None]]:
    """Improve an edit path by iterated local search; deterministic for a given seed.

    A move gives node ``a`` of the first graph another image ``k`` (a node of the second
    graph, or deletion); when ``k`` is another node's image the two swap. Its price is
    computed from the edges at ``a`` and at the node it swaps with only. Descent applies
    improving moves until none is left (a local optimum); then a few random moves kick
    the path out of it and descent runs again, the new local optimum replacing the
    current one when it is no worse. The search stops after
    :data:`PATIENCE_PER_NODE` ``* n1`` kicks in a row without a better path, or at
    ``deadline``. Forced pairs stay matched.

    Returns:
        The best path's cost (a sum of move prices, so up to rounding) and the path.
    """
    search = _LocalSearch(problem, mapping, seed)
    if not search.free:
        return _path_cost(problem, search.mp), search.mp
    current = search.descend(_path_cost(problem, search.mp))
    best, best_map = current, list(search.mp)
    stale = 0
    while stale < PATIENCE_PER_NODE * problem.n1:
        if deadline is not None and time.perf_counter() > deadline:
            break
        saved, saved_holder = list(search.mp), dict(search.holder)
        value = search.descend(search.kick(current))
        if value < best - 1e-9:
            best, best_map, stale = value, list(search.mp), 0
        else:
            stale += 1
        if value <= current + 1e-9:
            current = value
        else:
            search.restore(saved, saved_holder)
    return best, best_map


class _LocalSearch:
    """The moves of :func:`_local_search` on a current edit path ``mp``.

    ``holder`` maps each image to the node of the first graph matched to it.
    """

    def __init__(self, problem: _EditProblem, mapping: Sequence[int | None], seed: int) -> None:
        import random

        node_del, node_ins, edge_del, edge_ins = problem.unit
        self.cost = problem.cost
        self.node_del, self.node_ins = node_del, node_ins
        self.edge_gain = edge_del + edge_ins
        self.rng = random.Random(seed)
        self.out1: list[list[int]] = [[] for _ in range(problem.n1)]
        self.in1: list[list[int]] = [[] for _ in range(problem.n1)]
        for i, j in set(problem.edges1):
            self.out1[i].append(j)
            self.in1[j].append(i)
        self.adj2 = problem.adj2
        fixed = dict(problem.forced)
        forced2 = set(fixed.values())
        self.free = [i for i in range(problem.n1) if i not in fixed]
        self.targets: list[int | None] = [k for k in range(problem.n2) if k not in forced2]
        self.targets.append(None)
        self.mp = list(mapping)
        self.holder = {k: i for i, k in enumerate(self.mp) if k is not None}

    def price(self, i: int, k: int | None) -> float:
        """Node part of matching i to k, relative to inserting k: deletion or substitution."""
        return self.node_del if k is None else self.cost[i][k] - self.node_ins

    def kept_at(self, a: int, b: int | None) -> int:
        """Matched edges with an end at a or at b, each counted once."""
        mp, adj2 = self.mp, self.adj2
        kept = 0
        for v, other in ((a, None), (b, a)):
            if v is None:
                continue
            kv = mp[v]
            if kv is None:
                continue
            for j in self.out1[v]:
                kj = mp[j]
                if j != other and kj is not None and (kv, kj) in adj2:
                    kept += 1
            for j in self.in1[v]:
                kj = mp[j]
                if j != other and kj is not None and (kj, kv) in adj2:
                    kept += 1
        return kept

    def delta(self, a: int, k: int | None) -> tuple[float, int | None]:
        """The change of cost when a gets the image k, and the node it swaps with."""
        mp = self.mp
        old = mp[a]
        b = self.holder.get(k) if k is not None else None
        before = self.price(a, old) - self.edge_gain * self.kept_at(a, b)
        if b is not None:
            before += self.price(b, k)
        mp[a] = k
        if b is not None:
            mp[b] = old
        after = self.price(a, k) - self.edge_gain * self.kept_at(a, b)
        if b is not None:
            after += self.price(b, old)
        mp[a] = old
        if b is not None:
            mp[b] = k
        return after - before, b

    def apply(self, a: int, k: int | None, b: int | None) -> None:
        """Give a the image k, and b (None: no swap) a's old image."""
        mp, holder = self.mp, self.holder
        old = mp[a]
        mp[a] = k
        if b is not None:
            mp[b] = old
        if old is not None:
            if b is not None:
                holder[old] = b
            else:
                del holder[old]
        if k is not None:
            holder[k] = a

    def descend(self, value: float) -> float:
        """Apply improving moves until none is left; the path's new cost."""
        improved = True
        while improved:
            improved = False
            order = list(self.free)
            self.rng.shuffle(order)
            for a in order:
                for k in self.targets:
                    if k != self.mp[a]:
                        change, b = self.delta(a, k)
                        if change < -1e-9:
                            self.apply(a, k, b)
                            value += change
                            improved = True
        return value

    def kick(self, value: float) -> float:
        """A few random moves (two to four); the path's new cost."""
        rng = self.rng
        for _ in range(rng.randint(2, 4)):
            a, k = rng.choice(self.free), rng.choice(self.targets)
            if k != self.mp[a]:
                change, b = self.delta(a, k)
                self.apply(a, k, b)
                value += change
        return value

    def restore(self, mp: Sequence[int | None], holder: Mapping[int, int]) -> None:
        """Go back to a saved path."""
        self.mp[:] = mp
        self.holder.clear()
        self.holder.update(holder)


def search_edit(
    n1: int,
    edges1: Sequence[tuple[int, int]],
    n2: int,
    edges2: Sequence[tuple[int, int]],
    classes1: Sequence[int],
    classes2: Sequence[int],
    *,
    forced: Sequence[tuple[int, int]] = (),
    upper_bound: float | None = None,
    budget: int = SEARCH_BUDGET,
    timeout: float | None = None,
) -> EditSolution | None:
    """Exact edit distance with unit costs by depth-first branch and bound.

    Substituting node ``i`` by ``k`` costs 0 when ``classes1[i] == classes2[k]`` (and
    for forced pairs) and 1 otherwise; deleting or inserting a node or an edge costs 1.
    Nodes of the first graph are assigned in turn (forced ones first, then by falling
    degree) to an unused node of the second graph or to deletion, cheapest first; a
    branch is cut when its cost plus a lower bound on the rest (the surplus of nodes,
    the label classes that cannot pair up, the surplus of edges not yet decided)
    reaches the best edit path found.

    Args:
        n1: number of nodes of the first graph.
        edges1: its directed edges.
        n2: number of nodes of the second graph.
        edges2: its directed edges.
        classes1: label class of each node of the first graph.
        classes2: label class of each node of the second graph.
        forced: pairs ``(i, k)`` that must be matched (at cost 0).
        upper_bound: only edit paths costing at most this are looked for.
        budget: the most search nodes to expand.
        timeout: the most seconds to search.

    Returns:
        The optimal solution (``exact=True``), or None when the budget or the time ran
        out first.
    """
    started = time.perf_counter()
    search = _BranchAndBound(
        n1, edges1, n2, edges2, classes1, classes2, forced,
        best_cost=math.inf if upper_bound is None else math.floor(upper_bound) + 1,
        budget=budget, deadline=started + timeout if timeout is not None else None,
    )
    if not search.dive(0, 0, 0, 0):
        return None
    seconds = time.perf_counter() - started
    best_map = search.best_map
    if best_map is None:
        bound = upper_bound if upper_bound is not None else 0.0
        return EditSolution(None, True, float(bound), (), (), seconds, "no edit path within bound",
                            "search")
    node_match = tuple(sorted((i, k) for i, k in best_map.items() if k is not None))
    edge_match = _matched_edges(edges1, best_map, search.adj2)
    value = float(search.best_cost)
    return EditSolution(value, True, value, node_match, edge_match, seconds,
                        f"optimal after {search.expanded} search nodes", "search")


def _class_counts(classes: Sequence[int], of: Sequence[int]) -> dict[int, int]:
    """How many entries of ``of`` are each of ``classes`` (every class a key, 0 included)."""
    counts = dict.fromkeys(classes, 0)
    for c in of:
        counts[c] += 1
    return counts


class _BranchAndBound:
    """The state of :func:`search_edit`: the partial assignment and the best one found."""

    def __init__(
        self,
        n1: int,
        edges1: Sequence[tuple[int, int]],
        n2: int,
        edges2: Sequence[tuple[int, int]],
        classes1: Sequence[int],
        classes2: Sequence[int],
        forced: Sequence[tuple[int, int]],
        *,
        best_cost: float,
        budget: int,
        deadline: float | None,
    ) -> None:
        self.n2 = n2
        self.classes1, self.classes2 = classes1, classes2
        self.adj1 = {(int(i), int(j)) for i, j in edges1}
        self.adj2 = {(int(k), int(q)) for k, q in edges2}
        self.m1, self.m2 = len(self.adj1), len(self.adj2)
        self.forced_map = dict(forced)
        degree = [0] * n1
        for i, j in self.adj1:
            degree[i] += 1
            degree[j] += 1
        self.order = [i for i, _ in forced] + sorted(
            (i for i in range(n1) if i not in self.forced_map), key=lambda i: (-degree[i], i)
        )
        self.classes = sorted(set(classes1) | set(classes2))
        # the unassigned nodes of each graph per label class (for the lower bound)
        self.count1 = _class_counts(self.classes, classes1)
        self.count2 = _class_counts(self.classes, classes2)
        self.mapping: dict[int, int | None] = {}
        self.used: set[int] = set()
        self.best_cost = best_cost
        self.best_map: dict[int, int | None] | None = None
        self.expanded = 0
        self.budget = budget
        self.deadline = deadline

    def lower_bound(self, left1: int, left2: int, inner1: int, inner2: int) -> int:
        """A lower bound on the cost of the rest: nodes, label classes, edges."""
        zero = sum(min(self.count1[c], self.count2[c]) for c in self.classes)
        pairs = min(left1, left2)
        return (abs(left1 - left2) + max(0, pairs - zero)
                + abs((self.m1 - inner1) - (self.m2 - inner2)))

    def step_cost(self, i: int, k: int | None) -> tuple[int, int, int]:
        """Cost of assigning i to k, and the edges it closes among assigned nodes."""
        adj1, adj2 = self.adj1, self.adj2
        if k is None:
            cost = 1
        elif i in self.forced_map:
            cost = 0
        else:
            cost = 0 if self.classes1[i] == self.classes2[k] else 1
        closed1 = closed2 = 0
        for j, q in self.mapping.items():
            a1, b1 = (i, j) in adj1, (j, i) in adj1
            closed1 += a1 + b1
            if k is not None and q is not None:
                a2, b2 = (k, q) in adj2, (q, k) in adj2
                closed2 += a2 + b2
            else:
                a2 = b2 = False
            cost += (a1 != a2) + (b1 != b2)
        return cost, closed1, closed2

    def finish(self) -> int:
        """The cost of inserting the unused nodes of the second graph and their edges."""
        used = self.used
        extra = sum(1 for k in range(self.n2) if k not in used)
        extra += sum(1 for k, q in self.adj2 if k not in used or q not in used)
        return extra

    def out_of_time(self) -> bool:
        """Whether the budget or the time ran out (counting one more expanded node)."""
        self.expanded += 1
        if self.expanded > self.budget:
            return True
        return (self.deadline is not None and self.expanded % 256 == 0
                and time.perf_counter() > self.deadline)

    def candidates(self, t: int, cost: int, inner1: int,
                   inner2: int) -> list[tuple[int, int, bool, int | None, int, int]]:
        """The images worth trying for the t-th node, best bound first.

        Each is ``(step + bound, step, deleted, image, closed1, closed2)``.
        """
        i = self.order[t]
        if i in self.forced_map:
            images: list[int | None] = [self.forced_map[i]]
        else:
            images = [k for k in range(self.n2) if k not in self.used]
            images.append(None)
        scored = []
        for k in images:
            step, closed1, closed2 = self.step_cost(i, k)
            if k is not None:
                self.count2[self.classes2[k]] -= 1
            bound = self.lower_bound(len(self.order) - t - 1,
                                     self.n2 - len(self.used) - (k is not None),
                                     inner1 + closed1, inner2 + closed2)
            if k is not None:
                self.count2[self.classes2[k]] += 1
            if cost + step + bound < self.best_cost:
                scored.append((step + bound, step, k is None, k, closed1, closed2))
        scored.sort(key=lambda item: (item[0], item[2], item[3] if item[3] is not None else -1))
        return scored

    def assign(self, i: int, k: int | None, sign: int) -> None:
        """Match i to k (sign 1) or undo it (sign -1)."""
        if sign > 0:
            self.mapping[i] = k
        else:
            del self.mapping[i]
        if k is not None:
            if sign > 0:
                self.used.add(k)
            else:
                self.used.discard(k)
            self.count2[self.classes2[k]] -= sign

    def dive(self, t: int, cost: int, inner1: int, inner2: int) -> bool:
        """Assign the t-th node and on; False when the budget or the time ran out."""
        if self.out_of_time():
            return False
        if t == len(self.order):
            total = cost + self.finish()
            if total < self.best_cost:
                self.best_cost, self.best_map = total, dict(self.mapping)
            return True
        i = self.order[t]
        self.count1[self.classes1[i]] -= 1
        ok = True
        for _, step, _, k, closed1, closed2 in self.candidates(t, cost, inner1, inner2):
            if cost + step >= self.best_cost:
                continue
            self.assign(i, k, 1)
            ok = self.dive(t + 1, cost + step, inner1 + closed1, inner2 + closed2)
            self.assign(i, k, -1)
            if not ok:
                break
        self.count1[self.classes1[i]] += 1
        return ok


@dataclass(frozen=True)
class GEDResult:
    """The edit distance between two sub-goal graphs, and the edit path that attains it.

    Attributes:
        value: the distance (the cost of the best edit path found); None when no edit
            path costs at most the ``upper_bound`` asked for.
        exact: whether ``value`` is proven optimal.
        node_map: each node of the first graph -> its match in the second, or None when
            it is deleted.
        inserted: nodes of the second graph matched by none (inserted).
        edge_map: each edge of the first graph -> its match in the second, or None.
        inserted_edges: edges of the second graph matched by none.
        relabelled: matched node pairs whose labels differ (substitutions costing 1).
        lower_bound: a proven lower bound on the distance.
        seconds: wall-clock time of the computation.
        method: what found the value: ``"search"`` or ``"ilp"``.
    """

    value: float | None
    exact: bool
    node_map: dict[str, str | None]
    inserted: tuple[str, ...] = ()
    edge_map: dict[tuple[str, str], tuple[str, str] | None] = field(default_factory=dict)
    inserted_edges: tuple[tuple[str, str], ...] = ()
    relabelled: tuple[tuple[str, str], ...] = ()
    lower_bound: float = 0.0
    seconds: float = 0.0
    method: str = ""

    def to_json(self) -> dict[str, object]:
        """A JSON-ready summary."""
        return {
            "value": self.value,
            "exact": self.exact,
            "lower_bound": self.lower_bound,
            "node_map": dict(self.node_map),
            "inserted": list(self.inserted),
            "edge_map": [[list(e), list(f) if f else None] for e, f in self.edge_map.items()],
            "inserted_edges": [list(e) for e in self.inserted_edges],
            "relabelled": [list(p) for p in self.relabelled],
        }


def label_classes(g1: SubgoalGraph, g2: SubgoalGraph) -> tuple[list[int], list[int]]:
    """Number the labels of both graphs so that equivalent labels get the same number."""
    from lgts.graphs.boolean import bdd_of

    ids: dict[object, int] = {}

    def number(graph: SubgoalGraph) -> list[int]:
        return [ids.setdefault(bdd_of(graph.labels[n]), len(ids)) for n in graph.nodes]

    return number(g1), number(g2)


def label_costs(g1: SubgoalGraph, g2: SubgoalGraph) -> list[list[int]]:
    """Substitution costs: 0 for equivalent labels, 1 otherwise; the start pair costs 0."""
    return _costs(*label_classes(g1, g2), index_graphs(g1, g2)[2])


def _costs(
    classes1: Sequence[int], classes2: Sequence[int], forced: Sequence[tuple[int, int]]
) -> list[list[int]]:
    costs = [[0 if a == b else 1 for b in classes2] for a in classes1]
    for i, k in forced:
        costs[i][k] = 0
    return costs


def index_graphs(
    g1: SubgoalGraph, g2: SubgoalGraph
) -> tuple[list[tuple[int, int]], list[tuple[int, int]], list[tuple[int, int]]]:
    """Both graphs on node indices (their order in ``nodes``): edges1, edges2, forced pairs.

    The forced pair matches the two start nodes.
    """
    index1 = {name: i for i, name in enumerate(g1.nodes)}
    index2 = {name: k for k, name in enumerate(g2.nodes)}
    edges1 = [(index1[s], index1[d]) for s, d in g1.edges]
    edges2 = [(index2[s], index2[d]) for s, d in g2.edges]
    return edges1, edges2, [(index1[g1.start], index2[g2.start])]


METHODS = GED_METHODS


def graph_edit_distance(
    g1: SubgoalGraph,
    g2: SubgoalGraph,
    *,
    timeout: float | None = None,
    upper_bound: float | None = None,
    method: GedMethod = "auto",
) -> GEDResult:
    """The graph edit distance between two sub-goal graphs (NP-hard; see the module).

    Args:
        g1: the first graph (the LLM's, say).
        g2: the second graph (the oracle's, say).
        timeout: time limit in seconds; past it the best edit path found is returned
            with ``exact=False``.
        upper_bound: only edit paths costing at most this are looked for; the value is
            None when there is none.
        method: ``"ilp"`` (the integer program), ``"search"`` (the branch and bound
            only, without budget) or ``"auto"``: for graphs of at most
            :data:`SEARCH_MAX_NODES` nodes the search within :data:`SEARCH_BUDGET`
            nodes, then (or else) the integer program.

    Returns:
        The distance, whether it is proven optimal, and the edit path.

    Raises:
        ValueError: an unknown method or a non-positive timeout.

    Examples:
        >>> from lgts.graphs import SubgoalGraph
        >>> a = SubgoalGraph.from_paths([["s", "k1", "d", "g"], ["s", "k2", "d", "g"]])
        >>> b = SubgoalGraph.from_paths([["s", "k1", "d", "g"], ["s", "d"]])
        >>> result = graph_edit_distance(a, b)
        >>> result.value, result.exact
        (4.0, True)
    """
    if method not in METHODS:
        from lgts.errors import UnknownNameError

        raise UnknownNameError("method", method, METHODS)
    if timeout is not None:
        check_float("timeout", timeout, low=0, low_open=True)
    started = time.perf_counter()
    n1, n2 = g1.nodes, g2.nodes
    edges1, edges2, forced = index_graphs(g1, g2)
    classes1, classes2 = label_classes(g1, g2)
    costs = _costs(classes1, classes2, forced)
    solution = None
    small = max(len(n1), len(n2)) <= SEARCH_MAX_NODES
    if method == "search" or (method == "auto" and small):
        solution = search_edit(
            len(n1), edges1, len(n2), edges2, classes1, classes2, forced=forced,
            upper_bound=upper_bound, timeout=timeout,
            budget=SEARCH_BUDGET if method == "auto" else 2**62,
        )
        if solution is None and method == "search":
            # out of time: report the trivial edit path, unproven
            problem = _EditProblem(len(n1), edges1, len(n2), edges2, costs, forced)
            solution = _trivial(problem, upper_bound, started)
    if solution is None:
        left = None if timeout is None else max(1e-3, timeout - (time.perf_counter() - started))
        solution = optimize_edit(
            len(n1), edges1, len(n2), edges2, costs, forced=forced, timeout=left,
            upper_bound=upper_bound,
        )
    return _named(g1, g2, costs, solution, time.perf_counter() - started)


def _trivial(problem: _EditProblem, upper_bound: float | None, started: float) -> EditSolution:
    """Match only the forced pairs (at cost 0); delete and insert everything else.

    The costs are the unit ones of :func:`search_edit`.
    """
    edge_match = _matched_edges(problem.edges1, dict(problem.forced), problem.adj2)
    value = float(problem.n1 + problem.n2 - 2 * len(problem.forced) + len(problem.edges1)
                  + len(problem.edges2) - 2 * len(edge_match))
    if upper_bound is not None and value > upper_bound:
        return EditSolution(None, False, 0.0, (), (), time.perf_counter() - started, "time limit",
                            "search")
    return EditSolution(value, False, 0.0, tuple(sorted(problem.forced)), edge_match,
                        time.perf_counter() - started, "time limit", "search")


def _named(
    g1: SubgoalGraph,
    g2: SubgoalGraph,
    costs: Sequence[Sequence[int]],
    solution: EditSolution,
    seconds: float,
) -> GEDResult:
    n1, n2 = g1.nodes, g2.nodes
    matched: Mapping[int, int] = dict(solution.node_match)
    node_map = {name: (n2[matched[i]] if i in matched else None) for i, name in enumerate(n1)}
    taken = set(matched.values())
    inserted = tuple(name for k, name in enumerate(n2) if k not in taken)
    pairs = {(n1[i], n1[j]): (n2[k], n2[q]) for (i, j), (k, q) in solution.edge_match}
    edge_map = {edge: pairs.get(edge) for edge in g1.edges}
    used = set(pairs.values())
    inserted_edges = tuple(edge for edge in g2.edges if edge not in used)
    relabelled = tuple((n1[i], n2[k]) for i, k in solution.node_match if costs[i][k])
    return GEDResult(
        value=solution.value,
        exact=solution.exact,
        node_map=node_map,
        inserted=inserted,
        edge_map=edge_map,
        inserted_edges=inserted_edges,
        relabelled=relabelled,
        lower_bound=solution.lower_bound,
        seconds=seconds,
        method=solution.method,
    )
