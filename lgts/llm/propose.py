"""Ask an LLM for n sub-goal paths, reprompting until enough are valid (as the paper does).

The first message is the prompt f_p(Σ, n). Each answer is read with the answer grammar
and checked against the domain; valid distinct paths are collected across answers.
While fewer than n are collected, the LLM is reprompted in the same conversation with
a message that names every problem, up to ``max_attempts`` answers in all; each
attempt varies the temperature (``temperature + k * temperature_step``) and the seed
(``seed + k``). If n valid paths never come together, :class:`~lgts.errors.LLMError`
lists every problem of every attempt, and nothing is returned to write.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime, timezone
from typing import Any

from lgts.domain import MAX_PATHS, Domain
from lgts.errors import InputError, LLMError
from lgts.llm.backends import ChatBackend, Message
from lgts.llm.check import judge_answer
from lgts.llm.prompt import build_prompt, list_problems, reprompt
from lgts.llm.record import LLMRecord
from lgts.logic.printer import to_string
from lgts.validate import MAX_SEED, check_float, check_int

#: The most answers one proposal may ask for.
MAX_ATTEMPTS = 100

#: The highest temperature an attempt is sent with.
MAX_TEMPERATURE = 2.0


def attempt_sampling(
    k: int, temperature: float, temperature_step: float, seed: int | None
) -> tuple[float, int | None]:
    """The temperature and seed of attempt ``k`` (0-based).

    Examples:
        >>> attempt_sampling(2, 0.7, 0.1, 0)
        (0.9, 2)
    """
    value = round(min(temperature + k * temperature_step, MAX_TEMPERATURE), 6)
    return value, (None if seed is None else seed + k)


def propose(
    domain: Domain,
    backend: ChatBackend,
    *,
    n: int | None = None,
    max_attempts: int = 5,
    temperature: float = 0.7,
    temperature_step: float = 0.1,
    seed: int | None = 0,
    on_attempt: Callable[[int, dict[str, Any]], None] | None = None,
) -> LLMRecord:
    """Ask ``backend`` for ``n`` valid distinct paths of ``domain``.

    Args:
        domain: the domain Σ.
        backend: the LLM backend.
        n: how many paths; the domain's n by default. The first n valid distinct paths
            are kept.
        max_attempts: the most answers to ask for, the first included.
        temperature: the first attempt's temperature.
        temperature_step: added for each further attempt (up to 2.0).
        seed: the first attempt's seed (None sends none); attempt k uses seed + k.
        on_attempt: called as ``on_attempt(k, attempt)`` after each answer (1-based k).

    Returns:
        The record, ready to save as llm.json.

    Raises:
        LLMError: fewer than n valid paths after ``max_attempts`` answers (the message
            lists every problem), or the backend failed.
    """
    n = domain.n if n is None else n
    check_int("n", n, low=1, high=MAX_PATHS)
    check_int("max attempts", max_attempts, low=1, high=MAX_ATTEMPTS)
    check_float("temperature", temperature, low=0, high=MAX_TEMPERATURE)
    check_float("temperature step", temperature_step, low=0, high=MAX_TEMPERATURE)
    if seed is not None:
        check_int("seed", seed, low=0, high=MAX_SEED)
    prompt = build_prompt(domain, n)
    messages: list[Message] = [{"role": "user", "content": prompt}]
    collected: list = []
    attempts: list[dict[str, Any]] = []
    for k in range(max_attempts):
        temp, attempt_seed = attempt_sampling(k, temperature, temperature_step, seed)
        completion = backend.complete(messages, temperature=temp, seed=attempt_seed)
        try:
            result = judge_answer(completion.text, domain, known=collected)
        except InputError as err:  # an answer over the size limit
            raise LLMError(f"attempt {k + 1} ({backend.provenance()}): {err}") from None
        collected += result.valid
        attempt: dict[str, Any] = {
            "temperature": temp,
            "seed": attempt_seed,
            "response": completion.text,
            "paths": [[to_string(s) for s in p] for p in result.valid],
            "errors": result.problems,
        }
        if completion.model and completion.model != backend.model:
            attempt["model"] = completion.model
        if completion.finish_reason:
            attempt["finish_reason"] = completion.finish_reason
        attempts.append(attempt)
        if len(collected) >= n:
            if on_attempt:
                on_attempt(k + 1, attempt)
            break
        if k + 1 < max_attempts:
            feedback = reprompt(domain, n, len(collected), result.problems)
            attempt["feedback"] = feedback
            messages += [
                {"role": "assistant", "content": completion.text},
                {"role": "user", "content": feedback},
            ]
        if on_attempt:
            on_attempt(k + 1, attempt)
    else:
        lines = [
            f"{domain.name}: {len(collected)} of {n} valid distinct paths after "
            f"{max_attempts} attempt{'s' if max_attempts != 1 else ''} "
            f"({backend.provenance()}); the problems:"
        ]
        for k, attempt in enumerate(attempts, 1):
            lines.append(f"attempt {k}:")
            problems = list_problems(attempt["errors"])
            lines += [f"  - {p}" for p in problems] or ["  - (too few sequences)"]
        raise LLMError("\n".join(lines))
    return LLMRecord(
        paths=collected[:n],
        domain=domain.name,
        source=backend.provenance(),
        model=backend.model or None,
        prompt=prompt,
        n=n,
        backend=backend.name,
        settings=backend.describe(),
        sampling={
            "temperature": temperature, "temperature_step": temperature_step, "seed": seed,
            "max_attempts": max_attempts,
        },
        attempts=attempts,
        created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
        checked_domain=domain,
    )


__all__ = ["MAX_ATTEMPTS", "MAX_TEMPERATURE", "attempt_sampling", "propose"]
