"""``lgts simulate``: run the teacher (Algorithm 1) against a synthetic student.

The synthetic student's learning curves come from a student TOML file (see
:func:`lgts.curriculum.load_student`), so a run takes milliseconds and shows what the
teacher would learn, discard and spend on a graph.
"""

from __future__ import annotations

import argparse
from typing import Any

from lgts.curriculum.config import DEFAULT_BUDGET


def register(sub: Any) -> None:
    """Add the ``simulate`` sub-command."""
    p = sub.add_parser(
        "simulate",
        help="run the teacher on a graph against a synthetic student",
        description=(
            "Run LgTS's teacher-student curriculum (Algorithm 1) on the edges of GRAPH, "
            "with a synthetic student whose per-edge learning curves come from STUDENT.toml."
        ),
        epilog="Exit status: 0 the goal was reached, 1 it was not (budget spent or no task "
               "left), 2 bad input.",
    )
    p.add_argument("graph", metavar="GRAPH",
                   help="an llm.json (LgTS) or an LTLf spec such as oracle.ltlf (AgTS: its "
                        "oracle graph)")
    p.add_argument("--domain", metavar="DOMAIN", default=None,
                   help="a domain.toml, its folder or a shipped domain name (default: the "
                        "llm.json's 'domain' key, or the domain.toml next to the spec)")
    p.add_argument("--student", required=True, metavar="STUDENT.toml",
                   help="interactions the synthetic student needs per edge")
    from lgts.cli._common import add_teacher_options

    add_teacher_options(p, default="epsilon-greedy")
    from lgts.cli._common import int_option, seed_option

    p.add_argument("--seed", type=seed_option(), default=0,
                   help="seed of teacher and student (default 0)")
    p.add_argument("--budget", type=int_option(0), default=DEFAULT_BUDGET, metavar="N",
                   help=f"stop after N interactions (default {DEFAULT_BUDGET})")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("-o", "--output", metavar="FILE", help="write the result here (default stdout)")
    p.add_argument("--curves", metavar="FILE",
                   help="also write the per-step learning curves as JSON to FILE")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import json

    import numpy as np

    from lgts.cli._common import refuse_overwriting, write_output
    from lgts.cli.train import parse_pairs
    from lgts.curriculum import Teacher, TeacherConfig, curve_rows, load_student, result_dict
    from lgts.curriculum.strategies import make_strategy
    from lgts.errors import InputError
    from lgts.io import write_json

    refuse_overwriting({"-o": args.output, "--curves": args.curves}, [args.graph, args.student])
    graph, approach = load_graph(args.graph, args.domain)
    settings = parse_pairs(args.teacher_set, "--teacher-set")
    for key in ("budget", "interactions_per_step"):
        if key in settings:
            raise InputError(f"--teacher-set may not set {key!r}: use --budget")
    config = TeacherConfig.from_dict({**settings, "budget": args.budget})
    strategy = make_strategy(args.teacher, config)
    teacher_seed, student_seed = np.random.SeedSequence(args.seed).spawn(2)
    student = load_student(args.student, graph.edges, seed=np.random.default_rng(student_seed))
    teacher = Teacher(graph, student, config, strategy=strategy, seed=teacher_seed)
    result = teacher.run()
    data = result_dict(result, approach=approach, env="synthetic", graph=args.graph,
                       seed=args.seed)
    if args.curves:
        write_json(args.curves, curve_rows(teacher.curve))
    if args.json:
        text = json.dumps(data, indent=2)
    else:
        text = format_result(data, teacher=strategy.name, steps=result.steps,
                             reason=result.reason)
    write_output(text, args.output)
    return 0 if result.converged else 1


def load_graph(path: str, domain: str | None = None) -> tuple[Any, str]:
    """The sub-goal graph in ``path`` and the approach it stands for (``lgts``/``agts``).

    Read as ``lgts graph`` reads it (:func:`lgts.loading.load_graph`), deep nesting
    turned into a clean error.
    """
    from pathlib import Path

    from lgts.cli.graph import load_llm_graph, load_spec_graph

    file = Path(path)
    if file.suffix.lower() == ".json":
        graph, _, _ = load_llm_graph(file, domain)
        return graph, "lgts"
    graph, _ = load_spec_graph(file, domain)
    return graph, "agts"


def format_result(data: dict[str, Any], *, teacher: str, steps: int, reason: str) -> str:
    """The human-readable report: the edge table, the chain and the totals."""
    from lgts.graphs.subgoal import edge_name

    rows = [("edge", "status", "interactions", "converged at")]
    for e in data["edges"]:
        at = e["converged_at"]
        rows.append((edge_name((e['src'], e['dst'])), e["status"], f"{e['interactions']:,}",
                     "-" if at is None else f"{at:,}"))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = []
    for i, row in enumerate(rows):
        lines.append("  ".join([row[0].ljust(widths[0]), row[1].ljust(widths[1]),
                                row[2].rjust(widths[2]), row[3].rjust(widths[3])]).rstrip())
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    lines.append("")
    chain = " -> ".join(data["chain"]) if data["chain"] else "none"
    lines.append(f"chain: {chain}")
    state = "yes" if data["converged"] else "no"
    lines.append(f"converged: {state} ({reason}) after {steps:,} steps of the "
                 f"{teacher} teacher, seed {data['seed']}")
    lines.append(f"interactions: {data['interactions']:,}")
    lines.append(f"success rate (chained estimate): {data['success_rate']:.3f}")
    return "\n".join(lines)
