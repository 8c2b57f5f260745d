"""The synthetic student: learning curves, the paper's reward, seeding, TOML files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from lgts.curriculum import SyntheticStudent, load_student, paper_return
from lgts.errors import InputError, UnknownNameError
from lgts.resources import specs_dir

E = ("a", "b")


def test_logistic_curve_centred_on_required():
    s = SyntheticStudent({E: 10_000}, width=0.1)
    assert s.success_probability(E, 10_000) == 0.5
    assert s.success_probability(E, 0) < 1e-4
    assert s.success_probability(E, 10_000 * (1 + 0.1 * math.log(99))) == pytest.approx(0.99)
    values = [s.success_probability(E, n) for n in range(0, 30_000, 1000)]
    assert values == sorted(values)


def test_infeasible_edge_never_succeeds():
    s = SyntheticStudent({E: math.inf}, seed=0)
    for _ in range(50):
        r = s.train(E, 1000)
        assert r.success_rate == 0.0 and r.average_return == 0.0
    assert s.success_probability(E, 10**9) == 0.0


def test_reports_follow_the_paper_reward():
    s = SyntheticStudent(default=1000, horizon=100, optimal_steps=10, seed=0)
    s.spent[E] = 10**6  # fully learned: every episode takes optimal_steps
    r = s.train(E, 1000)
    assert r.success_rate == 1.0
    assert r.average_return == pytest.approx(paper_return(10, 100))
    assert r.interactions_used == 1000


def test_average_return_is_below_the_success_rate():
    s = SyntheticStudent(default=20_000, seed=1)
    rates = []
    for _ in range(60):
        r = s.train(E, 1000)
        assert r.average_return <= r.success_rate * paper_return(10, 100) + 1e-12
        assert r.average_return >= r.success_rate * paper_return(100, 100) - 1e-12
        assert r.interactions_used >= 1000
        rates.append(r.success_rate)
    assert rates[0] < 0.1 and rates[-1] > 0.9


def test_noise_and_seeding():
    def run(seed):
        s = SyntheticStudent(default=20_000, seed=seed)
        return [s.train(E, 1000) for _ in range(25)]

    assert run(3) == run(3)
    assert run(3) != run(4)
    s = SyntheticStudent(default=20_000, seed=np.random.default_rng(3))
    assert [s.train(E, 1000) for _ in range(25)] == run(3)


def test_state_round_trip():
    s = SyntheticStudent(default=20_000, seed=0)
    for _ in range(5):
        s.train(E, 1000)
    state = json.loads(json.dumps(s.state_dict(), allow_nan=False))
    expected = [s.train(E, 1000) for _ in range(5)]
    t = SyntheticStudent(default=20_000, seed=42)
    t.load_state_dict(state)
    assert [t.train(E, 1000) for _ in range(5)] == expected
    assert t.policy(E) == s.policy(E)
    assert t.policy(E).interactions == t.spent[E]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"default": 0}, "positive number or inf"),
        ({"default": -5}, "positive number or inf"),
        ({"horizon": 0}, "horizon"),
        ({"optimal_steps": 200}, "optimal_steps"),
        ({"width": 0}, "width"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(InputError, match=match):
        SyntheticStudent(**kwargs)


def test_train_rejects_non_positive_interactions():
    with pytest.raises(InputError, match="interactions"):
        SyntheticStudent().train(E, 0)


# -- student TOML files ------------------------------------------------------------------
def _write(tmp_path, text):
    path = tmp_path / "student.toml"
    path.write_text(text)
    return path


def test_shipped_student_file(ex):
    path = specs_dir() / "doorkey" / "student.toml"
    s = load_student(path, ex.graph.edges)
    assert s.required_interactions((ex.q1, ex.q3)) == 400_000
    assert s.required_interactions((ex.q0, ex.q3)) == math.inf
    assert s.required_interactions((ex.q2, ex.q4)) == math.inf
    assert s.required_interactions((ex.q0, ex.q2)) == 20_000
    assert (s.horizon, s.optimal_steps, s.width) == (100, 10, 0.1)


def test_edge_names_are_matched_canonically(tmp_path, ex):
    path = _write(tmp_path, 'default = 5\n[edges]\n"Holding( Key_1 )->Unlocked(Door)" = 7\n')
    s = load_student(path, ex.graph.edges)
    assert s.required == {(ex.q1, ex.q3): 7.0}


def test_unknown_edge_suggests(tmp_path, ex):
    path = _write(tmp_path, 'default = 5\n[edges]\n"Holding(Key_1) -> Unlocked(Dor)" = 7\n')
    with pytest.raises(UnknownNameError,
                       match=r"student.toml: unknown edge .*did you mean "
                             r"'Holding\(Key_1\) -> Unlocked\(Door\)'"):
        load_student(path, ex.graph.edges)


def test_unknown_key_suggests(tmp_path):
    path = _write(tmp_path, "default = 5\nhorizn = 3\n")
    with pytest.raises(UnknownNameError, match="did you mean 'horizon'"):
        load_student(path)


def test_missing_default(tmp_path):
    with pytest.raises(InputError, match="missing the top-level 'default'"):
        load_student(_write(tmp_path, '[edges]\n"a -> b" = 3\n'))


def test_bad_value_names_the_edge(tmp_path):
    path = _write(tmp_path, 'default = 5\n[edges]\n"a -> b" = "lots"\n')
    with pytest.raises(InputError, match=r"edge 'a -> b'.*'lots'"):
        load_student(path)


def test_edge_without_arrow(tmp_path):
    path = _write(tmp_path, 'default = 5\n[edges]\n"a b" = 3\n')
    with pytest.raises(InputError, match="SRC -> DST"):
        load_student(path)


def test_bad_toml_names_the_file(tmp_path):
    with pytest.raises(InputError, match="student.toml: invalid TOML"):
        load_student(_write(tmp_path, "default = \n"))


def test_options_are_validated_with_the_file_name(tmp_path):
    with pytest.raises(InputError, match="student.toml: optimal_steps"):
        load_student(_write(tmp_path, "default = 5\nhorizon = 5\noptimal_steps = 9\n"))


def test_inf_without_graph(tmp_path):
    s = load_student(_write(tmp_path, 'default = 5\n[edges]\n"a -> b" = inf\n'))
    assert s.required == {("a", "b"): math.inf}


def test_reports_average_the_last_window_episodes_across_calls():
    from lgts.curriculum.student import window_stats

    student = SyntheticStudent({("a", "b"): 3000}, window=30, seed=0)
    first = student.train(("a", "b"), 5000)
    window = student.windows[("a", "b")]
    assert len(window) == 30  # 5000 interactions hold more than 30 episodes
    second = student.train(("a", "b"), 50)  # a few episodes more: the window slides
    rate, ret, se = window_stats(window)
    assert (second.success_rate, second.average_return, second.return_stderr) == (rate, ret, se)
    assert 0 < second.success_rate < 1 and se is not None and se > 0
    assert first.interactions_used >= 5000


def test_the_window_is_checkpointed(tmp_path):
    student = SyntheticStudent(default=2000, window=20, seed=1)
    student.train(("a", "b"), 3000)
    state = student.state_dict()
    again = SyntheticStudent(default=2000, window=20, seed=99)
    again.load_state_dict(state)
    assert again.windows == student.windows
    assert again.train(("a", "b"), 500) == student.train(("a", "b"), 500)
    path = tmp_path / "student.toml"
    path.write_text("default = 1000\nwindow = 7\n")
    assert load_student(path).window == 7
    path.write_text("default = 1000\nwindow = 0\n")
    with pytest.raises(InputError, match="window must be an integer >= 1"):
        load_student(path)
