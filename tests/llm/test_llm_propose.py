from __future__ import annotations

import pytest

from lgts.domain import load_domain
from lgts.errors import InputError, LLMError, UnknownNameError
from lgts.llm.backends import Completion, make_backend
from lgts.llm.prompt import build_prompt
from lgts.llm.propose import attempt_sampling, propose
from lgts.llm.replay import ReplayBackend
from lgts.resources import specs_dir


class Scripted:
    """A backend that answers from a list and records what it was sent."""

    name = "scripted"
    model = "scripted-model"

    def __init__(self, *texts):
        self.texts = list(texts)
        self.calls = []

    def complete(self, messages, *, temperature, seed):
        self.calls.append((list(messages), temperature, seed))
        return Completion(self.texts.pop(0))

    def describe(self):
        return {}

    def provenance(self):
        return "a test script"


K1 = "At(OutsideRoom) -> Holding(Key_1) -> Unlocked(Door) -> At(Green_Goal)"
K2 = "At(OutsideRoom) -> Holding(Key_2) -> Unlocked(Door) -> At(Green_Goal)"
DIRECT = "At(OutsideRoom) -> Unlocked(Door) -> At(Green_Goal)"


def test_first_prompt_is_f_p():
    backend = Scripted(f"{K1}\n{K2}")
    record = propose(load_domain("doorkey"), backend, n=2)
    (messages, temperature, seed), = backend.calls
    assert messages == [{"role": "user", "content": build_prompt(load_domain("doorkey"), 2)}]
    assert (temperature, seed) == (0.7, 0)
    assert record.prompt == messages[0]["content"]
    assert record.n == 2 and record.domain == "doorkey" and record.source == "a test script"
    assert record.created and "attempts" in record.to_json()


def test_paths_collect_across_attempts_and_first_n_are_kept():
    backend = Scripted(K1, f"{K1}\n{K2}\n{DIRECT}")
    record = propose(load_domain("doorkey"), backend, n=2)
    assert [p[1] for p in record.path_strings()] == ["Holding(Key_1)", "Holding(Key_2)"]
    assert record.attempts[1]["errors"] == ["path 1 repeats a path of an earlier answer; dropped"]
    assert "I need 2 valid distinct sequences and have 1 so far" in record.attempts[0]["feedback"]
    assert "feedback" not in record.attempts[1]


def test_failure_lists_every_problem_and_returns_nothing():
    backend = Scripted(*["At(OutsideRoom) -> Holds(Key_1) -> At(Green_Goal)"] * 3)
    with pytest.raises(LLMError) as info:
        propose(load_domain("doorkey"), backend, n=1, max_attempts=3)
    message = str(info.value)
    assert message.startswith(
        "doorkey: 0 of 1 valid distinct paths after 3 attempts (a test script)")
    assert message.count("unknown predicate 'Holds'; did you mean 'Holding'?") == 3
    assert "attempt 3:" in message
    assert [round(t, 6) for _, t, _ in backend.calls] == [0.7, 0.8, 0.9]
    assert [s for _, _, s in backend.calls] == [0, 1, 2]


def test_conversation_grows_with_feedback():
    backend = Scripted("nothing useful", f"{K1}\n{K2}")
    propose(load_domain("doorkey"), backend, n=2)
    messages = backend.calls[1][0]
    assert [m["role"] for m in messages] == ["user", "assistant", "user"]
    assert messages[1]["content"] == "nothing useful"
    assert "no sequence found in the answer" in messages[2]["content"]


def test_attempt_sampling():
    assert attempt_sampling(0, 0.7, 0.1, 5) == (0.7, 5)
    assert attempt_sampling(30, 0.7, 0.1, None) == (2.0, None)


@pytest.mark.parametrize("options,message", [
    ({"n": 0}, r"n must be an integer in \[1, 1000\], got 0"),
    ({"n": 10**23}, "n must be an integer in .*, got an integer of 24 digits"),
    ({"max_attempts": 0}, r"max attempts must be an integer in \[1, 100\]"),
    ({"temperature": -1}, r"temperature must be a finite number in \[0, 2\], got -1"),
    ({"temperature": float("nan")}, "temperature must be a finite number .*, got nan"),
    ({"temperature_step": float("inf")}, "temperature step must be a finite number"),
    ({"seed": -1}, "seed must be an integer in"),
], ids=["n", "huge-n", "attempts", "temperature", "nan-temperature", "inf-step", "seed"])
def test_bad_options(options, message):
    with pytest.raises(InputError, match=message):
        propose(load_domain("doorkey"), Scripted(), **options)


# -- replay ------------------------------------------------------------------------
def test_replay_synonyms_reprompts_offline():
    path = specs_dir() / "doorkey_synonyms" / "llm.json"
    record = propose(load_domain("doorkey_synonyms"), ReplayBackend(path))
    assert len(record.attempts) == 2
    assert record.attempts[0]["errors"] == [
        "path 2, state 2: unknown predicate 'Holds'; did you mean 'Holding'?"]
    assert len(record.paths) == 4
    assert all("Code" not in s and "Gate" not in s for p in record.path_strings() for s in p)
    assert record.backend == "replay" and record.source.startswith(f"replay of {path}")
    assert "not a recorded model answer" in record.source


def test_replay_of_paths_only_file():
    path = specs_dir() / "doorkey" / "llm.json"
    backend = ReplayBackend(path)
    record = propose(load_domain("doorkey"), backend)
    assert record.attempts[0]["response"].startswith("Sequence 1: ['At(OutsideRoom)'")
    assert "its paths, written as one answer" in record.source
    assert record.settings == {"replay": str(path), "replayed_paths_as_answer": True}


def test_replay_runs_out():
    path = specs_dir() / "doorkey_synonyms" / "llm.json"
    with pytest.raises(LLMError, match="only 2 recorded answers; request 3 has none"):
        propose(load_domain("doorkey_synonyms"), ReplayBackend(path), n=8)


def test_replay_bad_file(tmp_path):
    path = tmp_path / "x.json"
    path.write_text('{"model": "m"}')
    with pytest.raises(InputError, match="nothing to replay"):
        ReplayBackend(path)
    path.write_text('{"responses": [1]}')
    with pytest.raises(InputError, match="key 'responses' must be a list of strings"):
        ReplayBackend(path)


def test_unknown_backend():
    with pytest.raises(UnknownNameError, match="unknown LLM backend 'opnai'; did you mean"):
        make_backend("opnai")


def test_an_oversized_answer_stops_the_proposal_naming_the_attempt():
    from lgts.errors import LLMError

    with pytest.raises(LLMError, match=r"attempt 1 .*more than the limit of 200,000"):
        propose(load_domain("doorkey"), Scripted("At(OutsideRoom) " * 20_000))
