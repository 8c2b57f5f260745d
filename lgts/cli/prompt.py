"""``lgts prompt DOMAIN [-n N]``: print the prompt f_p(Σ, n) sent to the LLM."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``prompt`` sub-command."""
    p = sub.add_parser(
        "prompt",
        help="print the prompt f_p(Σ, n) for a domain",
        description="Print the prompt f_p(Σ, n) that lgts propose sends first: the task, "
        "entities, predicates, start and goal, and the strict answer format. DOMAIN is a "
        "shipped domain name or a path to a domain.toml (or its folder).",
    )
    p.add_argument("domain", metavar="DOMAIN", help="shipped domain name or domain.toml path")
    from lgts.cli._common import int_option
    from lgts.cli.propose import MAX_PATHS

    p.add_argument("-n", type=int_option(1, MAX_PATHS), default=None, metavar="N",
                   help=f"number of paths to ask for, 1 to {MAX_PATHS} (default: the "
                        "domain's n)")
    p.add_argument("-o", "--output", default=None, metavar="FILE",
                   help="write the prompt to FILE instead of standard output")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from lgts.cli._common import refuse_overwriting, write_output
    from lgts.domain import load_domain, resolve_domain_file
    from lgts.llm.prompt import build_prompt

    domain = load_domain(args.domain)
    refuse_overwriting({"-o": args.output}, [resolve_domain_file(args.domain)])
    write_output(build_prompt(domain, args.n), args.output)
    return 0
