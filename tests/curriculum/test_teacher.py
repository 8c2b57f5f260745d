"""Algorithm 1 end to end: the running example, budgets, resume, determinism, events."""

from __future__ import annotations

import json
import math

import pytest

from lgts.curriculum import (
    STRATEGIES,
    StudentReport,
    SyntheticStudent,
    Teacher,
    TeacherConfig,
    result_dict,
)
from lgts.errors import InputError
from lgts.graphs import SubgoalGraph

ALL = sorted(STRATEGIES)


def _json_round_trip(obj):
    return json.loads(json.dumps(obj, allow_nan=False))


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("strategy", ALL)
def test_running_example_figure_2(ex, strategy, seed):
    teacher = Teacher(ex.graph, ex.student(seed), TeacherConfig(budget=5_000_000),
                      strategy=strategy, seed=seed)
    result = teacher.run()
    assert result.converged and result.reason == "goal"
    assert result.chain == (ex.q0, ex.q2, ex.q3, ex.q4)
    assert result.edge(ex.q1, ex.q3).status == "discarded"
    assert result.edge(ex.q0, ex.q3).status == "discarded"
    for edge in result.chain_edges:
        assert result.edge(*edge).status == "learned"
        assert result.edge(*edge).converged_at is not None
    # q0 -> q1 is either learned early (easy) or discarded with the door
    assert result.edge(ex.q0, ex.q1).status in ("learned", "discarded")
    assert result.edge(ex.q2, ex.q4).status == "active"  # infeasible: never converges
    assert result.interactions == sum(r.interactions for r in result.edges)
    assert 0.9 <= result.success_estimate <= 1.0


def test_converged_at_is_increasing_along_the_chain(ex):
    result = Teacher(ex.graph, ex.student(0), seed=0).run()
    at = [result.edge(*e).converged_at for e in result.chain_edges]
    assert at == sorted(at)
    assert at[-1] == result.interactions


def test_q_update_and_convergence_rule(scripted):
    g = SubgoalGraph.from_paths([["s", "g"]])
    reports = [(0.2, 0.5), (0.9, 0.95), (0.9005, 0.95)]
    student = scripted(lambda edge, k: reports[k])
    config = TeacherConfig(alpha=0.1, eta=0.9, mu=0.001)
    teacher = Teacher(g, student, config, seed=0)
    teacher.step()
    assert teacher.q[("s", "g")] == pytest.approx(0.1 * 0.2)
    teacher.step()  # success 0.95 >= eta but return moved by 0.7 >= mu
    assert teacher.q[("s", "g")] == pytest.approx(0.1 * 0.9 + 0.9 * 0.02)
    assert teacher.status[("s", "g")] == "active"
    teacher.step()  # moved by 0.0005 < mu: converged
    assert teacher.status[("s", "g")] == "learned"
    assert teacher.q[("s", "g")] == -math.inf
    assert teacher.finished and teacher.reason == "goal"
    assert [p.q for p in teacher.curve][:2] == pytest.approx([0.02, 0.108])


def test_success_below_eta_never_converges(scripted):
    g = SubgoalGraph.from_paths([["s", "g"]])
    teacher = Teacher(g, scripted(lambda e, k: (0.8, 0.89)), TeacherConfig(budget=20_000),
                      seed=0)
    result = teacher.run()
    assert not result.converged and result.reason == "budget"
    assert result.steps == 20


def test_first_step_on_an_edge_never_converges(scripted):
    g = SubgoalGraph.from_paths([["s", "g"]])
    teacher = Teacher(g, scripted(lambda e, k: (0.95, 1.0)), seed=0)
    teacher.step()
    assert not teacher.finished
    teacher.step()
    assert teacher.finished and teacher.steps == 2


def test_budget_exhaustion_is_not_converged(ex):
    budget = 60_000
    teacher = Teacher(ex.graph, ex.student(0), TeacherConfig(budget=budget), seed=0)
    result = teacher.run()
    assert not result.converged
    assert result.reason == "budget"
    assert result.chain == ()
    assert result.success_estimate == 0.0
    # the last step asks only for what is left; whole episodes may overshoot a little
    assert budget <= result.interactions < budget + ex.student(0).horizon
    data = result_dict(result, approach="lgts", env="synthetic", graph="g", seed=0)
    assert data["converged"] is False and data["success_rate"] == 0.0


def test_budget_asks_only_for_what_is_left(scripted):
    g = SubgoalGraph.from_paths([["s", "g"]])
    student = scripted(lambda e, k: (0.0, 0.0))
    Teacher(g, student, TeacherConfig(budget=2500), seed=0).run()
    assert [n for _, n in student.calls] == [1000, 1000, 500]


def test_zero_budget_finishes_without_training(ex):
    teacher = Teacher(ex.graph, ex.student(0), TeacherConfig(budget=0), seed=0)
    events = teacher.step()
    assert [e.kind for e in events] == ["finished"]
    assert teacher.reason == "budget" and teacher.steps == 0


def test_an_edge_that_never_converges():
    g = SubgoalGraph.from_paths([["s", "a", "g"]])
    student = SyntheticStudent({("a", "g"): math.inf}, default=5000, seed=0)
    result = Teacher(g, student, TeacherConfig(budget=300_000), seed=0).run()
    assert not result.converged
    assert result.edge("s", "a").status == "learned"
    never = result.edge("a", "g")
    assert never.status == "active" and never.converged_at is None
    assert never.success_rate == 0.0
    assert never.interactions > 250_000


@pytest.mark.parametrize("strategy", ALL)
def test_resume_gives_the_uninterrupted_result(ex, strategy):
    def fresh(seed_student=0):
        return ex.student(seed_student)

    config = TeacherConfig(budget=3_000_000)
    whole = Teacher(ex.graph, fresh(), config, strategy=strategy, seed=7)
    expected = whole.run()
    first = Teacher(ex.graph, fresh(), config, strategy=strategy, seed=7)
    first.run(max_steps=57)
    assert not first.finished
    state = _json_round_trip(first.state_dict())
    # a student built with another seed: its RNG state comes back from the checkpoint
    second = Teacher.from_state(ex.graph, fresh(seed_student=99), state)
    got = second.run()
    assert got.steps == expected.steps
    assert got.edges == expected.edges
    assert got.chain == expected.chain
    assert second.curve == whole.curve
    assert _json_round_trip(second.state_dict()) == _json_round_trip(whole.state_dict())


def test_resume_after_a_callback_stop(ex):
    seen = []

    def stop_at_100(event):
        seen.append(event.kind)
        return not (event.kind == "step" and event.step == 100)

    teacher = Teacher(ex.graph, ex.student(0), seed=3, callbacks=[stop_at_100])
    partial = teacher.run()
    assert teacher.steps == 100 and not teacher.finished
    assert partial.reason == "running"
    final = teacher.run()
    reference = Teacher(ex.graph, ex.student(0), seed=3).run()
    assert final.edges == reference.edges
    assert seen.count("finished") == 1


def test_state_is_strict_json_and_checked(ex):
    teacher = Teacher(ex.graph, ex.student(0), seed=0)
    teacher.run(max_steps=30)
    state = teacher.state_dict()
    json.dumps(state, allow_nan=False)
    assert state["student"]["spent"]
    assert "student" not in teacher.state_dict(include_student=False)
    other_graph = SubgoalGraph.from_paths([[ex.q0, ex.q4]])
    with pytest.raises(InputError, match="another sub-goal graph"):
        Teacher(other_graph, ex.student(0)).load_state_dict(state)
    with pytest.raises(InputError, match="another config"):
        Teacher(ex.graph, ex.student(0), TeacherConfig(alpha=0.5)).load_state_dict(state)
    with pytest.raises(InputError, match="strategy"):
        Teacher(ex.graph, ex.student(0), strategy="ucb").load_state_dict(state)
    with pytest.raises(InputError, match="format"):
        Teacher(ex.graph, ex.student(0)).load_state_dict({"format": "nope"})


@pytest.mark.parametrize("strategy", ALL)
def test_same_seed_same_result(ex, strategy):
    runs = [Teacher(ex.graph, ex.student(5), strategy=strategy, seed=11).run() for _ in range(2)]
    assert runs[0].edges == runs[1].edges
    assert runs[0].steps == runs[1].steps
    other = Teacher(ex.graph, ex.student(5), strategy=strategy, seed=12).run()
    student_other = Teacher(ex.graph, ex.student(6), strategy=strategy, seed=11).run()
    assert other.edges != runs[0].edges
    assert student_other.edges != runs[0].edges


def test_events_drive_a_progress_bar(ex):
    events = []
    teacher = Teacher(ex.graph, ex.student(0), TeacherConfig(budget=10**6), seed=0,
                      callbacks=[events.append])
    result = teacher.run()
    steps = [e for e in events if e.kind == "step"]
    assert len(steps) == result.steps
    assert [e.interactions for e in steps] == sorted(e.interactions for e in steps)
    assert steps[-1].interactions == result.interactions
    assert all(e.budget == 10**6 for e in events)
    assert all(isinstance(e.report, StudentReport) for e in steps)
    learned = [e.edge for e in events if e.kind == "learned"]
    assert learned == teacher.learned
    assert events[-1].kind == "finished" and events[-1].reason == "goal"


def test_learning_curves_per_edge(ex):
    teacher = Teacher(ex.graph, ex.student(0), seed=0)
    result = teacher.run()
    curves = teacher.curves()
    for record in result.edges:
        points = curves.get(record.edge, [])
        assert bool(points) == (record.interactions > 0)
        if points:
            assert points[-1].edge_interactions == record.interactions
            assert points[-1].success_rate == record.success_rate
            assert [p.step for p in points] == sorted(p.step for p in points)
    door = curves[(ex.q2, ex.q3)]
    assert door[0].success_rate < 0.5 <= door[-1].success_rate


def test_result_dict_schema(ex):
    result = Teacher(ex.graph, ex.student(0), seed=0).run()
    data = result_dict(result, approach="lgts", env="synthetic", graph="llm.json", seed=0)
    assert list(data) == ["approach", "env", "graph", "seed", "converged", "interactions",
                          "success_rate", "spec_success_rate", "chain", "edges"]
    assert data["chain"] == [ex.q0, ex.q2, ex.q3, ex.q4]
    assert data["success_rate"] == result.success_estimate
    assert [list(e) for e in data["edges"]] == [
        ["src", "dst", "status", "interactions", "converged_at"]] * len(ex.graph.edges)
    assert {e["status"] for e in data["edges"]} <= {"learned", "discarded", "active", "inactive"}
    json.dumps(data, allow_nan=False)
    assert result_dict(result, approach="lgts", env="e", graph="g", seed=1,
                       success_rate=0.5)["success_rate"] == 0.5


def test_student_must_return_a_report(ex):
    class Bad:
        def train(self, edge, interactions):
            return 0.5

        def policy(self, edge):
            return None

    with pytest.raises(TypeError, match="StudentReport"):
        Teacher(ex.graph, Bad()).step()


def test_graph_type_is_checked(ex):
    with pytest.raises(TypeError, match="SubgoalGraph"):
        Teacher(ex.graph.to_networkx(), ex.student(0))


# -- the convergence test and the initial Q of new edges --------------------------------


class NoisyStudent:
    """Success 0.95 from the start; the return alternates by +-delta around 0.8."""

    def __init__(self, delta, stderr):
        self.delta, self.stderr, self.calls = delta, stderr, 0

    def train(self, edge, interactions):
        self.calls += 1
        ret = 0.8 + (self.delta if self.calls % 2 else -self.delta)
        return StudentReport(ret, 0.95, interactions, return_stderr=self.stderr)

    def policy(self, edge):
        return edge


def _line():
    return SubgoalGraph.from_paths([["s", "g"]])


def test_paper_convergence_waits_for_mu_and_robust_allows_two_standard_errors():
    paper = Teacher(_line(), NoisyStudent(0.01, 0.02), TeacherConfig(budget=50_000), seed=0)
    assert not paper.run().converged  # |change| = 0.02 never drops under mu = 0.001
    robust = Teacher(_line(), NoisyStudent(0.01, 0.02),
                     TeacherConfig(budget=50_000, convergence="robust"), seed=0)
    result = robust.run()
    assert result.converged and result.steps == 2  # 0.02 < 2 * hypot(0.02, 0.02)
    # a real change (0.2) beyond the noise still blocks the robust test
    moving = Teacher(_line(), NoisyStudent(0.1, 0.02),
                     TeacherConfig(budget=20_000, convergence="robust"), seed=0)
    assert not moving.run().converged


def test_robust_convergence_without_standard_errors_is_the_papers():
    teacher = Teacher(_line(), NoisyStudent(0.01, None),
                      TeacherConfig(budget=20_000, convergence="robust"), seed=0)
    assert not teacher.run().converged


def test_q_init_max_starts_new_edges_at_the_largest_active_q(ex, scripted):
    graph = ex.graph
    script = {(ex.q0, ex.q2): (0.9, 1.0), (ex.q0, ex.q1): (0.5, 0.5), (ex.q0, ex.q3): (0.0, 0.0)}
    for q_init, expected in (("zero", 0.0), ("max", None), (0.25, 0.25)):
        student = scripted(lambda e, k: script.get(e, (0.0, 0.0)))
        teacher = Teacher(graph, student, TeacherConfig(q_init=q_init), seed=0)
        while (ex.q2, ex.q3) not in teacher.active:
            teacher.step()
        q = teacher.q
        if expected is None:
            expected = max(v for e, v in q.items() if e in teacher.active and e[0] == ex.q0)
            assert expected > 0
        assert q[(ex.q2, ex.q3)] == pytest.approx(expected)
        assert q[(ex.q2, ex.q4)] == pytest.approx(expected)


def test_teacher_settings_are_checked():
    with pytest.raises(InputError, match="did you mean 'robust'"):
        TeacherConfig(convergence="robst")
    with pytest.raises(InputError, match="did you mean 'max'"):
        TeacherConfig(q_init="mx")
    assert TeacherConfig(q_init="0.5").q_init == 0.5
    with pytest.raises(InputError, match="finite"):
        TeacherConfig(q_init=float("inf"))


def test_the_return_standard_error_survives_a_checkpoint(ex):
    student = ex.student()
    teacher = Teacher(ex.graph, student, TeacherConfig(budget=60_000, convergence="robust"),
                      seed=3)
    teacher.run(max_steps=5)
    state = json.loads(json.dumps(teacher.state_dict()))
    again = Teacher.from_state(ex.graph, ex.student(), state)
    assert again.last_report == teacher.last_report
    assert all(r.return_stderr is not None for r in again.last_report.values())
