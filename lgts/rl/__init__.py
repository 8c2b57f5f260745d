"""The RL stack of LgTS: the PPO student, chained evaluation, training runs on disk.

- :class:`~lgts.rl.student.PPOStudent`: one stable-baselines3 PPO policy per edge,
  trained on :class:`~lgts.envs.edge_task.EdgeTaskEnv` (the teacher's ``Student``).
- :class:`~lgts.rl.features.GridCNN`: its CNN features extractor.
- :func:`~lgts.rl.evaluate.evaluate_chain`: the chained success rate from the start.
- :class:`~lgts.rl.run.TrainingRun`, :class:`~lgts.rl.run.RunConfig`: runs with
  checkpoints and resume (``lgts train``), :func:`~lgts.rl.run.evaluate_run`
  (``lgts evaluate``); :func:`~lgts.rl.plot.plot_curves` (``lgts plot``).
- :class:`~lgts.rl.approaches.PolicyRun`: the single-policy baselines LFS, TSCL, AgRS
  and LgRS as runs of the same kind; :func:`~lgts.rl.approaches.create_run` and
  :func:`~lgts.rl.approaches.open_run` for any approach (:data:`lgts.rl.names.APPROACHES`).

Names load lazily: ``import lgts.rl`` imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

from lgts._lazy import lazy_attributes

_LAZY = {
    "PPOStudent": "lgts.rl.student",
    "EdgePolicy": "lgts.rl.student",
    "DEFAULT_PPO_KWARGS": "lgts.rl.student",
    "ppo_settings": "lgts.rl.student",
    "GridCNN": "lgts.rl.features",
    "ChainEvaluation": "lgts.rl.evaluate",
    "evaluate_chain": "lgts.rl.evaluate",
    "RunConfig": "lgts.rl.rundir",
    "TrainingRun": "lgts.rl.run",
    "evaluate_run": "lgts.rl.run",
    "read_curves": "lgts.rl.rundir",
    "read_run": "lgts.rl.rundir",
    "plot_curves": "lgts.rl.plot",
    "TeacherProgress": "lgts.rl.progress",
    "PolicyRun": "lgts.rl.approaches",
    "create_run": "lgts.rl.approaches",
    "open_run": "lgts.rl.approaches",
    "build_ppo": "lgts.rl.student",
}

__all__, __getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
