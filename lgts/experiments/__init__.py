"""Experiments at scale: sweep files, jobs on a process pool or Ray, and reports.

- :mod:`lgts.experiments.spec`: the sweep file (TOML) and the jobs it expands to.
- :mod:`lgts.experiments.jobs`: running one job in its run directory, resumably.
- :mod:`lgts.experiments.runners`: the driver, the pool and Ray runners, the live view
  (``lgts experiment``).
- :mod:`lgts.experiments.aggregate`, :mod:`lgts.experiments.tables`,
  :mod:`lgts.experiments.figures`: reading run directories back into the paper's
  tables and figures (``lgts report``; imports neither torch nor stable-baselines3).
"""
