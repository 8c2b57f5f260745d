"""Teacher strategies on the synthetic student: interactions to reach the goal.

Runs every strategy on a graph and student file over many seeds and prints the mean
interactions (and teacher steps, wall time) with the ratio against the paper's
epsilon-greedy teacher (the anchor). Not part of the tests.

    PYTHONPATH=. .venv/bin/python bench/teacher.py
    PYTHONPATH=. .venv/bin/python bench/teacher.py specs/doorkey/oracle.ltlf \
        --student specs/doorkey/student_oracle.toml --seeds 50
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from lgts.curriculum import STRATEGIES, Teacher, TeacherConfig, load_student
from lgts.loading import load_graph
from lgts.resources import specs_dir


def main() -> None:
    doorkey = specs_dir() / "doorkey"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("graph", nargs="?", default=str(doorkey / "llm.json"))
    parser.add_argument("--student", default=str(doorkey / "student.toml"))
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--budget", type=int, default=10_000_000)
    args = parser.parse_args()

    graph = load_graph(args.graph).graph
    rows = {}
    for name in STRATEGIES:
        interactions, steps, converged, wall = [], [], 0, 0.0
        for seed in range(args.seeds):
            teacher_seed, student_seed = np.random.SeedSequence(seed).spawn(2)
            student = load_student(args.student, graph.edges,
                                   seed=np.random.default_rng(student_seed))
            config = TeacherConfig(budget=args.budget)
            start = time.perf_counter()
            result = Teacher(graph, student, config, strategy=name, seed=teacher_seed).run()
            wall += time.perf_counter() - start
            interactions.append(result.interactions)
            steps.append(result.steps)
            converged += result.converged
        rows[name] = (statistics.mean(interactions), statistics.stdev(interactions),
                      statistics.mean(steps), converged, wall / args.seeds)
    anchor = rows["epsilon-greedy"][0]
    print(f"{args.graph} with {args.student}, {args.seeds} seeds, budget {args.budget:,}")
    print(f"{'teacher':16} {'interactions':>14} {'+-sd':>9} {'ratio':>6} {'steps':>7} "
          f"{'goal':>6} {'ms/run':>7}")
    for name, (mean, sd, mean_steps, ok, secs) in rows.items():
        print(f"{name:16} {mean:14,.0f} {sd:9,.0f} {mean / anchor:6.2f} {mean_steps:7.0f} "
              f"{ok:3d}/{args.seeds:<2d} {secs * 1000:7.1f}")


if __name__ == "__main__":
    main()
