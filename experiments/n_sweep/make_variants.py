"""Write the n-sweep's llm.json variants: the first n paths of a shipped answer, n = 1 up to all.

Run from the repository root: ``.venv/bin/python experiments/n_sweep/make_variants.py``.
It reads ``specs/DOMAIN/llm.json`` with lgts' own reader (the paths it keeps after
checking them against the domain, in the answer's order) and writes
``experiments/n_sweep/DOMAIN_nN.json`` for every n, each saying in ``source`` how it was
made. Rerunning it rewrites the same files.
"""

from __future__ import annotations

import sys
from pathlib import Path

from lgts.io import write_json
from lgts.llm.record import load_llm_json

ROOT = Path(__file__).resolve().parents[2]
DOMAINS = ("doorkey", "search_rescue")


def main() -> int:
    """Write every variant; return the exit status."""
    for domain in DOMAINS:
        source = ROOT / "specs" / domain / "llm.json"
        paths = load_llm_json(source).path_strings()
        for n in range(1, len(paths) + 1):
            out = Path(__file__).parent / f"{domain}_n{n}.json"
            write_json(out, {
                "format": "lgts.llm/1",
                "domain": domain,
                "source": f"the first {n} of the {len(paths)} paths of specs/{domain}/llm.json "
                          "(in its order), written by experiments/n_sweep/make_variants.py; "
                          "not a recorded model answer",
                "n": n,
                "paths": paths[:n],
            })
            print(f"wrote {out.relative_to(ROOT)}: {n} path(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
