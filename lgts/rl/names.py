"""The names of the training approaches (imports nothing: the CLI reads it at start-up).

:mod:`lgts.rl.rundir` re-exports these; other code should read them from there or here,
never spell the list again.
"""

from __future__ import annotations

__all__ = ["APPROACHES", "LLM_GRAPH_APPROACHES", "SINGLE_POLICY_APPROACHES",
           "SPEC_GRAPH_APPROACHES"]

#: Every approach ``lgts train --approach`` runs: LgTS and AgTS (the teacher over a
#: graph's edges, one policy per edge) and the paper's baselines, one policy each:
#: LFS (learning from scratch), TSCL (Matiisen et al.'s teacher-student curriculum),
#: AgRS and LgRS (reward shaping from the oracle's and from the LLM's graph).
APPROACHES = ("lgts", "agts", "lfs", "tscl", "agrs", "lgrs")
#: The approaches with one policy for the whole task (:mod:`lgts.rl.approaches`).
SINGLE_POLICY_APPROACHES = ("lfs", "tscl", "agrs", "lgrs")
#: The approaches that read the oracle graph of an LTLf spec (not an llm.json).
SPEC_GRAPH_APPROACHES = ("agts", "tscl", "agrs")
#: The approaches that read an LLM's graph (an llm.json).
LLM_GRAPH_APPROACHES = ("lgts", "lgrs")
