"""The main job's settings and folder, without training (`lgts run` is tested in tests/cli)."""

from __future__ import annotations

import pytest

from lgts.errors import InputError
from lgts.io import read_json
from lgts.rl.pipeline import DEFAULT_BUDGET, JOB_FILE, JobConfig, MainJob, env_for_domain


def test_settings_round_trip():
    config = JobConfig(domain="doorkey", env="LgTS-DoorKey-v0", env_kwargs={"size": 7},
                       seed=3, ppo_kwargs={"n_epochs": 1})
    assert JobConfig.from_dict(config.to_dict()) == config
    assert JobConfig(domain="doorkey").budget == DEFAULT_BUDGET


@pytest.mark.parametrize("settings, message", [
    ({"llm": "claude"}, "unknown LLM backend 'claude'"),
    ({"budget": -1}, "budget must be an integer >= 1"),
    ({"seed": 1.5}, "seed must be an integer >= 0"),
    ({"ged_timeout": 0}, "ged_timeout must be a finite number > 0"),
    ({"llm": "openai", "model": "m", "replay": "x.json"}, "--replay is for --llm replay only"),
])
def test_bad_settings(settings, message):
    with pytest.raises(InputError, match=message):
        JobConfig(domain="doorkey", **settings)


def test_unknown_setting_in_job_json():
    with pytest.raises(InputError, match="unknown job setting 'budjet'; did you mean 'budget'"):
        JobConfig.from_dict({"domain": "doorkey", "budjet": 5})


def test_environment_of_a_domain():
    assert env_for_domain("search_rescue") == "LgTS-SearchRescue-v0"
    with pytest.raises(InputError, match="pass --env"):
        env_for_domain("doorkey_synonyms")


def test_create_fills_in_the_environment_and_the_answer(tmp_path):
    lines = []
    job = MainJob.create(tmp_path / "job", JobConfig(domain="doorkey"), say=lines.append)
    saved = read_json(tmp_path / "job" / JOB_FILE)
    assert saved["format"] == "lgts.job/1"
    assert saved["config"]["env"] == "LgTS-DoorKey-v0"
    assert saved["config"]["replay"].endswith("specs/doorkey/llm.json")
    job.propose()
    job.compare()
    assert read_json(tmp_path / "job" / "comparison.json")["ged"] == 2
    assert lines[0].startswith("[1/6] LLM paths: replaying ")
    again = MainJob.open(tmp_path / "job", say=lines.append)
    again.propose()
    assert lines[-1].endswith("(already there)")
