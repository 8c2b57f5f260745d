"""``lgts graph``: draw the sub-goal graph of an LLM answer file or of an LTLf spec.

Imports neither torch nor stable-baselines3; the heavy imports are inside ``_run``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lgts.domain import Domain
    from lgts.graphs.subgoal import SubgoalGraph

FORMATS = ("dot", "json", "png")
_SUFFIX_FORMAT = {".png": "png", ".json": "json", ".dot": "dot", ".gv": "dot"}


def register(sub: Any) -> None:
    """Add the ``graph`` sub-command to the ``lgts`` parser."""
    p = sub.add_parser(
        "graph",
        help="draw the sub-goal graph of an llm.json file or an LTLf spec",
        description=(
            "Build the sub-goal graph of INPUT: an LLM answer file (*.json: the union of "
            "its paths) or an LTLf spec (any other file: the oracle graph of its DFA), and "
            "print it as Graphviz DOT, as JSON (nodes, edges with their reach-avoid task "
            "formulas, start, goal, avoid), or draw it as a PNG."
        ),
    )
    p.add_argument("input", metavar="LLM.json|SPEC.ltlf", help="an llm.json file or a .ltlf spec")
    p.add_argument("--domain", metavar="DOMAIN", default=None,
                   help="a domain.toml, its folder or a shipped domain name (default: the "
                        "llm.json's 'domain' key, or the domain.toml next to the spec)")
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="output format (default: from the -o suffix, else dot)")
    p.add_argument("-o", "--output", metavar="FILE", default=None,
                   help="where to write (default: standard output)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import json

    from lgts.cli._common import output_format, refuse_overwriting, warn_graph, write_output

    refuse_overwriting({"-o": args.output}, [args.input])
    fmt = output_format(args.output, args.format, _SUFFIX_FORMAT, "dot")
    path = Path(args.input)
    if path.suffix.lower() == ".json":
        graph, _, _ = load_llm_graph(path, args.domain)
    else:
        graph, _ = load_spec_graph(path, args.domain)
    warn_graph(graph, notes=True)
    if fmt == "json":
        write_output(json.dumps(graph.to_json(), indent=2), args.output)
    elif fmt == "png":
        from lgts.graphs.draw import to_png

        write_output(to_png(graph), args.output)
    else:
        from lgts.graphs.draw import to_dot

        write_output(to_dot(graph), args.output)
    if args.output not in (None, "-"):
        print(f"wrote {args.output} ({len(graph.nodes)} nodes, {len(graph.edges)} edges, {fmt})")
    return 0


def resolve_domain(arg: str | None, fallback: str | Path | None) -> Domain | None:
    """The domain named by ``--domain``, else by ``fallback``, else None."""
    from lgts.loading import resolve_domain as _resolve

    return _resolve(arg, fallback)


def load_llm_graph(path: Path, domain_arg: str | None) -> tuple[SubgoalGraph, Any, Domain | None]:
    """The sub-goal graph of an llm.json file, the record, and the domain used.

    :func:`lgts.loading.load_llm_graph`, with deep nesting turned into a clean error.
    """
    from lgts.cli._common import nesting_guard
    from lgts.loading import load_llm_graph as _load

    with nesting_guard(str(path), step="read"):
        loaded = _load(path, domain_arg)
    return loaded.graph, loaded.record, loaded.domain


def load_spec_graph(path: Path, domain_arg: str | None) -> tuple[SubgoalGraph, Any]:
    """The oracle graph of an LTLf spec file, and the spec formula.

    :func:`lgts.loading.load_spec_graph`, with deep nesting turned into a clean error.
    """
    from lgts.cli._common import nesting_guard
    from lgts.cli.dfa import load_spec
    from lgts.loading import load_spec_graph as _load

    spec = load_spec(str(path))
    with nesting_guard(str(path), spec, step="build an oracle graph from"):
        loaded = _load(path, domain_arg)
    return loaded.graph, loaded.spec
