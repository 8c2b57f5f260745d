"""The names of the training approaches (imports nothing: the CLI reads it at start-up).

Other code reads them from here, never spells the list again.
"""

from __future__ import annotations

__all__ = ["APPROACHES", "LLM_GRAPH_APPROACHES", "SPEC_GRAPH_APPROACHES"]

#: Every approach ``lgts train --approach`` runs: LgTS and AgTS (the teacher over a
#: graph's edges, one policy per edge).
APPROACHES = ("lgts", "agts")
#: The approaches that read the oracle graph of an LTLf spec (not an llm.json).
SPEC_GRAPH_APPROACHES = ("agts",)
#: The approaches that read an LLM's graph (an llm.json).
LLM_GRAPH_APPROACHES = ("lgts",)
