"""The openai backend against a fake OpenAI-compatible server on 127.0.0.1 (real HTTP)."""

from __future__ import annotations

import json
import socket
import time

import pytest

from lgts.domain import load_domain
from lgts.errors import InputError, LLMError
from lgts.llm.backends import make_backend
from lgts.llm.openai_compat import OpenAIBackend
from lgts.llm.propose import propose
from tests.llm.fake_server import answer, dripping, raw, slow, status

GOOD = (
    "Sequence 1: ['At(OutsideRoom)', 'Holding(Key_1)', 'Unlocked(Door)', 'At(Green_Goal)']\n"
    "Sequence 2: ['At(OutsideRoom)', 'Holding(Key_2)', 'Unlocked(Door)', 'At(Green_Goal)']\n"
)


def _backend(server, **options):
    options.setdefault("backoff", 0.001)
    options.setdefault("timeout", 5.0)
    return OpenAIBackend("fake-model", server.base_url, **options)


def _messages(text="hi"):
    return [{"role": "user", "content": text}]


def test_request_and_answer(fake_openai, monkeypatch):
    monkeypatch.setenv("LGTS_API_KEY", "sk-test-secret")
    fake_openai.script(answer("hello"))
    backend = _backend(fake_openai, max_tokens=64)
    completion = backend.complete(_messages(), temperature=0.3, seed=7)
    assert completion.text == "hello"
    assert completion.model == "fake-model" and completion.finish_reason == "stop"
    (request,) = fake_openai.requests
    assert request["path"] == "/v1/chat/completions"
    assert request["body"] == {"model": "fake-model", "messages": _messages(), "temperature": 0.3,
                               "stream": False, "seed": 7, "max_tokens": 64}
    assert request["headers"]["Authorization"] == "Bearer sk-test-secret"
    assert "sk-test-secret" not in json.dumps(backend.describe())
    assert "sk-test-secret" not in backend.provenance()


def test_no_key_no_header(fake_openai):
    fake_openai.script(answer("x"))
    _backend(fake_openai).complete(_messages(), temperature=0.0, seed=None)
    (request,) = fake_openai.requests
    assert "Authorization" not in request["headers"]
    assert "seed" not in request["body"]


def test_named_key_variable(fake_openai, monkeypatch):
    monkeypatch.setenv("MY_KEY", "k2")
    fake_openai.script(answer("x"))
    _backend(fake_openai, api_key_env="MY_KEY").complete(_messages(), temperature=0, seed=0)
    assert fake_openai.requests[0]["headers"]["Authorization"] == "Bearer k2"
    with pytest.raises(InputError, match="MISSING_KEY .*is not set"):
        _backend(fake_openai, api_key_env="MISSING_KEY")


def test_500_then_success(fake_openai):
    fake_openai.script(status(500, "boom"), answer("ok"))
    slept = []
    backend = _backend(fake_openai, sleep=slept.append, backoff=0.5)
    assert backend.complete(_messages(), temperature=0, seed=0).text == "ok"
    assert len(fake_openai.requests) == 2
    assert slept == [0.5]


def test_429_honours_retry_after(fake_openai):
    fake_openai.script(status(429, "slow down", {"Retry-After": "2"}), answer("ok"))
    slept = []
    backend = _backend(fake_openai, sleep=slept.append, backoff=0.1)
    assert backend.complete(_messages(), temperature=0, seed=0).text == "ok"
    assert slept == [2.0]


@pytest.mark.parametrize("after", ["NaN", "nan", "inf", "-5", "Wed, 21 Oct 2015 07:28:00 GMT"])
def test_429_with_a_retry_after_that_is_no_wait_keeps_the_backoff(fake_openai, after):
    fake_openai.script(status(429, "slow down", {"Retry-After": after}), answer("ok"))
    slept = []
    backend = _backend(fake_openai, sleep=slept.append, backoff=0.1)
    assert backend.complete(_messages(), temperature=0, seed=0).text == "ok"
    assert slept == [0.1]


def test_retries_exhausted_names_url(fake_openai):
    fake_openai.script(*[status(503, "unavailable")] * 3)
    backend = _backend(fake_openai, retries=2)
    with pytest.raises(LLMError) as info:
        backend.complete(_messages(), temperature=0, seed=0)
    message = str(info.value)
    assert fake_openai.base_url + "/chat/completions" in message
    assert "after 3 tries" in message and "HTTP 503" in message
    assert len(fake_openai.requests) == 3


def test_client_error_is_not_retried(fake_openai):
    fake_openai.script(status(401, '{"error": {"message": "bad key"}}'), answer("never"))
    with pytest.raises(LLMError, match=r"HTTP 401 Unauthorized: .*bad key"):
        _backend(fake_openai).complete(_messages(), temperature=0, seed=0)
    assert len(fake_openai.requests) == 1


def test_timeout(fake_openai):
    fake_openai.script(slow(answer("late"), 2.0))
    backend = _backend(fake_openai, timeout=0.2, retries=0)
    began = time.monotonic()
    with pytest.raises(LLMError, match=r"after 1 try: no answer within 0.2 s") as info:
        backend.complete(_messages(), temperature=0, seed=0)
    assert time.monotonic() - began < 1.5
    assert fake_openai.base_url in str(info.value)


def test_timeout_then_success(fake_openai):
    fake_openai.script(slow(answer("late"), 2.0), answer("ok"))
    backend = _backend(fake_openai, timeout=0.2, retries=1)
    assert backend.complete(_messages(), temperature=0, seed=0).text == "ok"


def test_malformed_json(fake_openai):
    fake_openai.script(raw(b'{"choices": [ not json'))
    with pytest.raises(LLMError, match=r"the answer is not JSON: '\{\"choices\": \[ not json'"):
        _backend(fake_openai).complete(_messages(), temperature=0, seed=0)


@pytest.mark.parametrize("body,message", [
    (b'{"object": "chat.completion"}', "has no choices"),
    (b'{"choices": []}', "has no choices"),
    (b'{"error": {"message": "model not loaded"}}', "reports an error: .*model not loaded"),
    (b'{"choices": [{"message": {"content": 5}}]}', "content is not text"),
], ids=["no-choices", "empty-choices", "error-object", "non-text"])
def test_unexpected_json(fake_openai, body, message):
    fake_openai.script(raw(body))
    with pytest.raises(LLMError, match=message):
        _backend(fake_openai).complete(_messages(), temperature=0, seed=0)


def test_null_content_is_an_empty_answer(fake_openai):
    fake_openai.script(answer(None))
    assert _backend(fake_openai).complete(_messages(), temperature=0, seed=0).text == ""


def test_unreachable_server_names_url():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    backend = OpenAIBackend("m", f"http://127.0.0.1:{port}/v1", retries=1, backoff=0.001)
    with pytest.raises(LLMError, match=rf"cannot get an answer from http://127.0.0.1:{port}/v1/"
                                       r"chat/completions after 2 tries: cannot connect"):
        backend.complete(_messages(), temperature=0, seed=0)


@pytest.mark.parametrize("options,message", [
    ({"model": "", "base_url": "http://127.0.0.1:1/v1"}, "needs a model name"),
    ({"model": "m", "base_url": "ftp://127.0.0.1/v1"}, "must be http:// or https://"),
    ({"model": "m", "base_url": "http://127.0.0.1:1/v1", "timeout": 0}, "timeout must be"),
], ids=["no-model", "scheme", "timeout"])
def test_bad_settings(options, message):
    with pytest.raises(InputError, match=message):
        OpenAIBackend(**options)


def test_full_endpoint_url_kept():
    backend = make_backend("openai", model="m", base_url="http://127.0.0.1:9/v1/chat/completions")
    assert backend.url == "http://127.0.0.1:9/v1/chat/completions"


# -- reprompting over HTTP -----------------------------------------------------------
def test_empty_answer_then_success(fake_openai):
    fake_openai.script(answer(""), answer(GOOD))
    record = propose(load_domain("doorkey"), _backend(fake_openai), n=2)
    assert len(record.attempts) == 2
    assert record.attempts[0]["errors"] == ["the answer was empty"]
    second = fake_openai.requests[1]["body"]["messages"]
    assert [m["role"] for m in second] == ["user", "assistant", "user"]
    assert "- the answer was empty" in second[2]["content"]
    assert record.path_strings()[1] == [
        "At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"]


def test_unknown_predicate_fixed_by_reprompt(fake_openai):
    bad = GOOD.replace("'Holding(Key_2)'", "'Holds(Key_2)'")
    fake_openai.script(answer(bad), answer(GOOD))
    record = propose(load_domain("doorkey"), _backend(fake_openai), n=2, temperature=0.7,
                     temperature_step=0.1, seed=10)
    bodies = [r["body"] for r in fake_openai.requests]
    assert [(b["temperature"], b["seed"]) for b in bodies] == [(0.7, 10), (0.8, 11)]
    feedback = bodies[1]["messages"][2]["content"]
    assert "path 2, state 2: unknown predicate 'Holds'; did you mean 'Holding'?" in feedback
    assert "have 1 so far" in feedback
    assert bodies[1]["messages"][1] == {"role": "assistant", "content": bad}
    assert record.attempts[0]["feedback"] == feedback
    assert [a["paths"] for a in record.attempts] == [
        [["At(OutsideRoom)", "Holding(Key_1)", "Unlocked(Door)", "At(Green_Goal)"]],
        [["At(OutsideRoom)", "Holding(Key_2)", "Unlocked(Door)", "At(Green_Goal)"]],
    ]
    data = record.to_json()
    assert data["model"] == "fake-model" and data["backend"] == "openai"
    assert data["settings"]["base_url"] == fake_openai.base_url
    assert data["sampling"] == {"temperature": 0.7, "temperature_step": 0.1, "seed": 10,
                                "max_attempts": 5}


def test_backend_failure_stops_propose(fake_openai):
    fake_openai.script(raw(b"<html>oops</html>"))
    with pytest.raises(LLMError, match="not JSON"):
        propose(load_domain("doorkey"), _backend(fake_openai), n=2)


def test_credentials_in_url_are_refused():
    with pytest.raises(InputError, match="must not hold a user or password") as info:
        OpenAIBackend("m", "http://user:secret@127.0.0.1:9/v1")
    assert "secret" not in str(info.value)


# -- secrets and bounds ------------------------------------------------------------------

KEY = "sk-test-0123456789abcdef"


def test_redirect_is_refused_and_the_key_goes_nowhere(fake_openai, monkeypatch):
    from tests.llm.fake_server import FakeOpenAI

    monkeypatch.setenv("LGTS_API_KEY", KEY)
    with FakeOpenAI() as other:
        other.script(answer("stolen"))
        target = other.base_url + "/chat/completions"
        for code in (301, 302, 303, 307, 308):
            fake_openai.script(status(code, "", {"Location": target}))
            with pytest.raises(LLMError, match=rf"HTTP {code} redirects to {target}.*"
                                               "--base-url"):
                _backend(fake_openai).complete(_messages(), temperature=0, seed=0)
        assert other.requests == []  # never contacted, so never sent the key
    assert all(r["headers"].get("Authorization") == f"Bearer {KEY}"
               for r in fake_openai.requests)


def test_the_key_is_scrubbed_from_errors_and_answers(fake_openai, monkeypatch):
    monkeypatch.setenv("LGTS_API_KEY", KEY)
    fake_openai.script(status(401, f'{{"error": "invalid key {KEY}"}}'))
    with pytest.raises(LLMError) as info:
        _backend(fake_openai).complete(_messages(), temperature=0, seed=0)
    assert KEY not in str(info.value) and "invalid key ***" in str(info.value)
    fake_openai.script(raw(b'{"error": {"message": "bad key ' + KEY.encode() + b'"}}'))
    with pytest.raises(LLMError) as info:
        _backend(fake_openai).complete(_messages(), temperature=0, seed=0)
    assert KEY not in str(info.value)
    fake_openai.script(answer(f"your key is {KEY}", model=f"m-{KEY}"))
    completion = _backend(fake_openai).complete(_messages(), temperature=0, seed=0)
    assert completion.text == "your key is ***" and completion.model == "m-***"


def test_the_key_is_not_in_the_recorded_llm_json(fake_openai, monkeypatch, tmp_path):
    from lgts.cli import main

    monkeypatch.setenv("LGTS_API_KEY", KEY)
    fake_openai.script(answer(GOOD.replace("Sequence 2", f"note {KEY}\nSequence 2")))
    out = tmp_path / "llm.json"
    assert main(["propose", "doorkey", "--llm", "openai", "--base-url", fake_openai.base_url,
                 "--model", "m", "-n", "2", "-q", "-o", str(out)]) == 0
    assert KEY not in out.read_text() and "***" in out.read_text()


def test_timeout_is_a_deadline_for_the_whole_request(fake_openai):
    # A byte every 0.1 s keeps every socket read well within 0.5 s; the whole answer
    # would take over 10 s.
    fake_openai.script(dripping(answer("x" * 100), 0.1))
    backend = _backend(fake_openai, timeout=0.5, retries=0)
    began = time.monotonic()
    with pytest.raises(LLMError, match=r"no answer within 0.5 s"):
        backend.complete(_messages(), temperature=0, seed=0)
    assert time.monotonic() - began < 5  # a bound, not a timing: the drip takes > 10 s


def test_an_oversized_answer_is_refused(fake_openai, monkeypatch):
    import lgts.llm.openai_compat as oc

    monkeypatch.setattr(oc, "MAX_RESPONSE_BYTES", 1000)
    fake_openai.script(answer("x" * 5000))
    with pytest.raises(LLMError, match="the answer is larger than 1,000 bytes"):
        _backend(fake_openai, retries=0).complete(_messages(), temperature=0, seed=0)


@pytest.mark.parametrize("body", [
    b"[" * 100_000 + b"]" * 100_000,
    b'{"choices": ' + b"1" * 5000 + b"}",
    b"\xff\xfe\x00garbage",
], ids=["deep", "huge-int", "binary"])
def test_malformed_bodies_are_llm_errors(fake_openai, body):
    fake_openai.script(raw(body))
    with pytest.raises(LLMError, match="the answer is not JSON"):
        _backend(fake_openai, retries=0).complete(_messages(), temperature=0, seed=0)


@pytest.mark.parametrize("options,message", [
    ({"base_url": "http://[::1/v1"}, "is malformed"),
    ({"base_url": "http://127.0.0.1:99999/v1"}, "is malformed"),
    ({"base_url": "http://127.0.0.1/ v1"}, "without spaces"),
    ({"timeout": float("nan")}, "timeout must be"),
    ({"timeout": 1e300}, "timeout must be"),
    ({"retries": -1}, "retries must be"),
    ({"max_tokens": -5}, "max_tokens must be"),
], ids=["ipv6", "port", "space", "nan", "huge-timeout", "retries", "max-tokens"])
def test_bad_settings_are_input_errors(options, message):
    options = {"model": "m", "base_url": "http://127.0.0.1:1/v1", **options}
    with pytest.raises(InputError, match=message):
        OpenAIBackend(**options)
