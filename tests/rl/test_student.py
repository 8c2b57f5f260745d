from __future__ import annotations

import functools
import random

import numpy as np
import pytest
import torch
from gymnasium import spaces

import lgts.envs
from lgts.curriculum import StudentReport, Teacher, TeacherConfig
from lgts.curriculum.student import window_stats
from lgts.envs.edge_task import EdgeTaskEnv
from lgts.errors import InputError, UnknownNameError
from lgts.graphs import SubgoalGraph
from lgts.rl.features import GridCNN
from lgts.rl.student import (
    DEFAULT_PPO_KWARGS,
    EdgePolicy,
    PPOStudent,
    global_rng_state,
    ppo_settings,
    set_global_rng_state,
)

OUT, K2, DOOR = "At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)"
#: Satisfied by the first step from the start (nobody holds Key_1 there).
TRIVIAL = "!Holding(Key_1)"
SMALL = {"n_steps": 32, "batch_size": 64, "n_epochs": 2}
ROLLOUT = 32 * 4


@pytest.fixture(autouse=True)
def _one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def make_student(graph, tmp_path=None, **kwargs):
    options = {"n_envs": 4, "seed": 0, "ppo_kwargs": SMALL}
    options.update(kwargs)
    return PPOStudent(functools.partial(lgts.envs.make, "LgTS-DoorKey-v0", size=7), graph,
                      checkpoint_dir=tmp_path, **options)


@pytest.fixture(scope="module")
def graph():
    return SubgoalGraph.from_paths([[OUT, K2, DOOR], [OUT, TRIVIAL, DOOR]], avoid="At(Lava)")


def test_ppo_settings_are_the_papers_and_overridable():
    settings = ppo_settings()
    assert settings["learning_rate"] == 1e-3 and settings["clip_range"] == 0.2
    assert settings["gae_lambda"] == 0.95 and settings["ent_coef"] == 0.001
    assert settings["gamma"] == 0.99
    assert settings["policy_kwargs"]["features_extractor_class"] is GridCNN
    custom = ppo_settings({"n_epochs": 7, "policy_kwargs": {"features_extractor_kwargs":
                                                            {"features_dim": 32}}})
    assert custom["n_epochs"] == 7 and custom["policy_kwargs"]["normalize_images"] is False
    assert custom["policy_kwargs"]["features_extractor_kwargs"] == {"features_dim": 32}
    assert DEFAULT_PPO_KWARGS["n_epochs"] == 4  # the defaults are not modified
    with pytest.raises(InputError, match="'seed'"):
        ppo_settings({"seed": 3})


def test_grid_cnn_is_two_convolutions_and_two_linear_layers():
    space = spaces.Box(0, 255, (3, 10, 10), np.uint8)
    net = GridCNN(space, features_dim=48)
    kinds = [type(m).__name__ for m in [*net.cnn, *net.linear]]
    assert kinds == ["Conv2d", "ReLU", "Conv2d", "ReLU", "Flatten", "Linear", "ReLU", "Linear",
                     "ReLU"]
    out = net(torch.zeros(5, 3, 10, 10))
    assert out.shape == (5, 48) and net.features_dim == 48
    with pytest.raises(ValueError, match="too small"):
        GridCNN(spaces.Box(0, 255, (3, 2, 2), np.uint8))


def test_train_spends_whole_rollouts_and_reports_the_window(graph):
    student = make_student(graph, window=30)
    report = student.train((OUT, K2), 50)
    assert isinstance(report, StudentReport)
    assert report.interactions_used == ROLLOUT == student.counter.count
    report = student.train((OUT, K2), ROLLOUT + 1)
    assert report.interactions_used == 2 * ROLLOUT
    learner = student.learners[(OUT, K2)]
    assert learner.model.num_timesteps == 3 * ROLLOUT
    assert 0 < len(learner.window) <= 30
    assert (report.success_rate, report.average_return) == window_stats(learner.window)[:2]
    episodes, successes = student.episodes((OUT, K2))
    assert episodes >= len(learner.window) and 0 <= successes <= episodes


def test_chained_edges_count_the_chaining_steps(graph):
    student = make_student(graph)
    first = student.train((OUT, TRIVIAL), ROLLOUT)
    assert first.success_rate == 1.0  # the first step always satisfies the target
    assert first.average_return == pytest.approx(1 - 0.9 / 100)
    with pytest.raises(InputError, match="no learned path"):
        student.train((TRIVIAL, DOOR), ROLLOUT)
    student.mark_learned((OUT, TRIVIAL))
    before = student.counter.count
    report = student.train((TRIVIAL, DOOR), ROLLOUT)
    envs = student.learners[(TRIVIAL, DOOR)].envs
    chained = sum(e.chain_attempts for e in envs)
    assert chained >= 4  # every reset chains one step
    assert report.interactions_used == ROLLOUT + chained == student.counter.count - before
    assert student.chain_stats()[(TRIVIAL, DOOR)] == (chained, 0, 0)


def test_the_teacher_drives_the_student(graph):
    student = make_student(graph)
    config = TeacherConfig(interactions_per_step=ROLLOUT, budget=12 * ROLLOUT, epsilon=0.0)
    teacher = Teacher(graph, student, config, seed=1, callbacks=[student.observe])
    result = teacher.run()
    assert teacher.status[(OUT, TRIVIAL)] == "learned"  # constant return: converges at once
    assert (OUT, TRIVIAL) in student.learned
    assert result.interactions == student.counter.count >= 12 * ROLLOUT
    assert teacher.edge_interactions[(TRIVIAL, DOOR)] > 0


def test_unknown_edge_and_bad_arguments(graph):
    student = make_student(graph)
    with pytest.raises(UnknownNameError, match="edge"):
        student.train((OUT, "Holding(Key_1)"), 10)
    with pytest.raises(InputError, match="interactions"):
        student.train((OUT, K2), 0)
    with pytest.raises(InputError, match="not been trained"):
        student.policy((OUT, K2))
    with pytest.raises(InputError, match="n_envs"):
        make_student(graph, n_envs=0)


def test_edge_policy_samples_with_the_given_rng(graph):
    student = make_student(graph)
    student.train((OUT, K2), ROLLOUT)
    policy = student.policy((OUT, K2))
    env = lgts.envs.make("LgTS-DoorKey-v0", size=7)
    obs, _ = env.reset(seed=0)
    probs = policy.probabilities(obs)
    assert probs.shape == (6,) and probs.sum() == pytest.approx(1.0, abs=1e-5)
    draws = [policy(obs, np.random.default_rng(5)) for _ in range(3)]
    assert len(set(draws)) == 1 and 0 <= draws[0] < 6
    many = [policy(obs, rng) for rng in [np.random.default_rng(0)] for _ in range(300)]
    assert len(set(many)) > 1  # a fresh policy is far from deterministic
    greedy = EdgePolicy(policy.model, deterministic=True)
    assert greedy(obs, np.random.default_rng(0)) == int(np.argmax(probs))


def test_state_dict_round_trip_continues_exactly(graph, tmp_path):
    student = make_student(graph, tmp_path)
    student.train((OUT, TRIVIAL), ROLLOUT)
    student.mark_learned((OUT, TRIVIAL))
    student.train((TRIVIAL, DOOR), ROLLOUT)
    state = student.state_dict()
    files = student.checkpoint_files(state)
    assert files == {p.name for p in tmp_path.iterdir()}
    assert state["learned"] == [[OUT, TRIVIAL]]
    expected = [student.train((TRIVIAL, DOOR), ROLLOUT) for _ in range(2)]
    expected_windows = list(student.learners[(TRIVIAL, DOOR)].window)

    again = make_student(graph, tmp_path)
    again.load_state_dict(state)
    assert again.counter.count == state["interactions"]
    assert list(again.learned) == [(OUT, TRIVIAL)]
    got = [again.train((TRIVIAL, DOOR), ROLLOUT) for _ in range(2)]
    assert got == expected
    assert list(again.learners[(TRIVIAL, DOOR)].window) == expected_windows
    assert again.counter.count == student.counter.count


def test_state_dict_saves_only_changed_models(graph, tmp_path):
    student = make_student(graph, tmp_path)
    student.train((OUT, K2), ROLLOUT)
    student.train((OUT, TRIVIAL), ROLLOUT)
    first = student.state_dict()
    student.train((OUT, K2), ROLLOUT)
    second = student.state_dict()
    by_edge = {(e["src"], e["dst"]): e["model"] for e in first["edges"]}
    after = {(e["src"], e["dst"]): e["model"] for e in second["edges"]}
    assert by_edge[(OUT, TRIVIAL)] == after[(OUT, TRIVIAL)]
    assert by_edge[(OUT, K2)] != after[(OUT, K2)]
    with pytest.raises(InputError, match="checkpoint_dir"):
        make_student(graph).state_dict()


def test_global_rng_state_round_trip():
    state = global_rng_state()
    first = (torch.rand(4).tolist(), np.random.rand(3).tolist(), random.random())
    set_global_rng_state(state)
    assert (torch.rand(4).tolist(), np.random.rand(3).tolist(), random.random()) == first


def test_pickled_environments_have_no_policies(graph, tmp_path):
    student = make_student(graph, tmp_path)
    student.train((OUT, TRIVIAL), ROLLOUT)
    student.mark_learned((OUT, TRIVIAL))
    student.train((TRIVIAL, DOOR), ROLLOUT)
    student.state_dict()
    import pickle

    name = student.learners[(TRIVIAL, DOOR)].saved[2]
    venv = pickle.loads((tmp_path / name).read_bytes())
    assert all(isinstance(e, EdgeTaskEnv) and e.policies is None for e in venv.envs)
