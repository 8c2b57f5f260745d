"""``lgts compare``: compare an LLM's sub-goal graph with an oracle LTLf spec.

Imports neither torch nor stable-baselines3; the heavy imports are inside ``_run``.
"""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    """Add the ``compare`` sub-command to the ``lgts`` parser."""
    from lgts.cli._common import timeout_option

    p = sub.add_parser(
        "compare",
        help="compare an LLM's sub-goal graph with an oracle spec",
        description=(
            "Compare the sub-goal graph of LLM.json with the oracle graph of ORACLE.ltlf: "
            "both graphs' nodes and edges and what each lacks, the graph edit distance "
            "(exact), whether the trace of each proposed path satisfies the oracle, and "
            "the relation between the two languages (L(llm) equivalent, subset, "
            "superset or incomparable to L(oracle)) with a shortest counterexample each "
            "way. Exit 0 when the comparison ran, 2 on bad input."
        ),
    )
    p.add_argument("llm", metavar="LLM.json", help="a recorded LLM answer (llm.json)")
    p.add_argument("oracle", metavar="ORACLE.ltlf", help="the oracle LTLf spec")
    p.add_argument("--domain", metavar="DOMAIN", default=None,
                   help="a domain.toml, its folder or a shipped domain name (default: the "
                        "llm.json's 'domain' key)")
    p.add_argument("--json", action="store_true", help="print the comparison as JSON")
    p.add_argument("--ged-timeout", type=timeout_option(), default=None, metavar="S",
                   help="time limit of the edit distance in seconds (default: none)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from lgts.analysis.compare import compare
    from lgts.cli._common import nesting_guard, warn_graph, write_output
    from lgts.cli.dfa import load_spec
    from lgts.cli.graph import load_llm_graph

    oracle_path = Path(args.oracle)
    if not oracle_path.is_file():
        raise FileNotFoundError(2, "no such file", str(oracle_path))
    llm_graph, record, domain = load_llm_graph(Path(args.llm), args.domain)
    spec = load_spec(str(oracle_path))
    start = domain.start if domain is not None else None
    with nesting_guard(str(oracle_path), spec, step="compare"):
        result = compare(llm_graph, spec, paths=record.paths, start_label=start,
                         ged_timeout=args.ged_timeout)
    warn_graph(result.llm)
    warn_graph(result.oracle)
    if args.json:
        write_output(json.dumps(result.to_json(), indent=2), None)
    else:
        write_output(result.report(), None)
    return 0
