"""The ``openai`` backend: any OpenAI-compatible chat-completions endpoint.

Ollama (``http://127.0.0.1:11434/v1``), vLLM and llama.cpp's server
(``http://127.0.0.1:8000/v1``), LM Studio (``http://127.0.0.1:1234/v1``) and OpenAI
itself speak the same ``POST {base_url}/chat/completions`` protocol. Only the standard
library is used (:mod:`urllib.request`).

The API key is read from an environment variable (``LGTS_API_KEY``, else
``OPENAI_API_KEY``, or the one named by ``api_key_env``) and sent as a bearer token;
it is never logged, printed, or recorded. Local servers need none.

Each request has a deadline (``timeout``): connecting, sending and reading the whole
answer must be done within it, however slowly the server trickles bytes. An answer
body larger than :data:`MAX_RESPONSE_BYTES` is refused. Connection errors, timeouts,
HTTP 429 and 5xx are retried with exponential backoff (honouring ``Retry-After``). Any
other HTTP error, or an answer that is not the expected JSON, raises
:class:`~lgts.errors.LLMError` at once, naming the URL.

Redirects are not followed: urllib would send the ``Authorization`` header on to
whatever host the server names (and turn the POST into a GET); a redirect is an error
that names where it points, so the right ``--base-url`` can be given. The key is
replaced by ``***`` in every error message and in every answer returned, so a server
that echoes it cannot get it printed or recorded in ``llm.json``.
"""

from __future__ import annotations

import http.client
import ipaddress
import json
import math
import os
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Sequence
from typing import Any
from urllib.parse import urlsplit

from lgts.errors import InputError, LLMError
from lgts.llm.backends import Completion, Message
from lgts.validate import check_float, check_int

#: Environment variables read for the API key, in order, when none is named.
API_KEY_ENVS = ("LGTS_API_KEY", "OPENAI_API_KEY")

DEFAULT_BASE_URL = "http://127.0.0.1:11434/v1"

_RETRY_STATUS = frozenset({429, 500, 502, 503, 504}) | frozenset(range(505, 600))
#: The largest answer body read, in bytes; a larger one is an error.
MAX_RESPONSE_BYTES = 8 * 2**20
#: The most retries of one request.
MAX_RETRIES = 100
#: The largest ``max_tokens`` sent.
MAX_TOKENS = 10_000_000
#: The longest ``timeout``, in seconds (one day).
MAX_TIMEOUT = 86_400.0
_REDIRECT_STATUS = frozenset({301, 302, 303, 307, 308})


class _NoRedirect(urllib.request.HTTPRedirectHandler):
    """Follow no redirect: urllib raises the 3xx as an HTTPError instead."""

    def redirect_request(self, req, fp, code, msg, headers, newurl):
        return None


class _Deadline(Exception):
    """A request ran past its deadline."""


def _is_loopback(host: str | None) -> bool:
    if not host:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _excerpt(data: bytes | str, limit: int = 200) -> str:
    text = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


class OpenAIBackend:
    """Chat completions from an OpenAI-compatible server.

    Args:
        model: the model name the server knows (``llama3.1:70b``).
        base_url: the API root, such as ``http://127.0.0.1:11434/v1``; a URL that already
            ends in ``/chat/completions`` is used as it is.
        api_key_env: the environment variable holding the key; when None,
            ``LGTS_API_KEY`` then ``OPENAI_API_KEY`` are tried and no key is fine.
        timeout: seconds to wait for one request.
        retries: how many times a failed request is tried again.
        backoff: seconds before the first retry; doubled for each further retry.
        max_backoff: the longest wait between tries, ``Retry-After`` included.
        max_tokens: the answer's token limit, sent when given.
        extra: further request fields (``{"top_p": 0.9}``), sent as they are.
        sleep: the function that waits (tests pass a fake).
    """

    name = "openai"

    def __init__(
        self,
        model: str,
        base_url: str = DEFAULT_BASE_URL,
        *,
        api_key_env: str | None = None,
        timeout: float = 120.0,
        retries: int = 3,
        backoff: float = 1.0,
        max_backoff: float = 30.0,
        max_tokens: int | None = None,
        extra: dict[str, Any] | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if not model:
            raise InputError("the openai backend needs a model name (--model)")
        if not isinstance(base_url, str) or any(c.isspace() or ord(c) < 32 for c in base_url):
            raise InputError(f"base URL must be a URL without spaces or control characters, "
                             f"got {base_url!r}")
        try:
            parts = urlsplit(base_url)
            parts.port  # noqa: B018 - a port out of range or not a number raises here
        except ValueError as err:
            raise InputError(f"base URL {base_url!r} is malformed: {err}") from None
        if parts.username is not None or parts.password is not None:
            raise InputError(
                "the base URL must not hold a user or password; put the API key in an "
                "environment variable (--api-key-env)"
            )
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise InputError(f"base URL must be http:// or https://, got {base_url!r}")
        timeout = check_float("timeout", timeout, low=0, high=MAX_TIMEOUT, low_open=True)
        retries = check_int("retries", retries, low=0, high=MAX_RETRIES)
        if max_tokens is not None:
            max_tokens = check_int("max_tokens", max_tokens, low=1, high=MAX_TOKENS)
        self.model = model
        self.base_url = base_url.rstrip("/")
        if self.base_url.endswith("/chat/completions"):
            self.url = self.base_url
        else:
            self.url = self.base_url + "/chat/completions"
        self.timeout = float(timeout)
        self.retries = int(retries)
        self.backoff = float(backoff)
        self.max_backoff = float(max_backoff)
        self.max_tokens = max_tokens
        self.extra = dict(extra or {})
        self._sleep = sleep
        self._api_key_env = api_key_env
        self._api_key = self._read_key(api_key_env)
        handlers: list[urllib.request.BaseHandler] = [_NoRedirect()]
        if _is_loopback(parts.hostname):
            handlers.append(urllib.request.ProxyHandler({}))
        self._opener = urllib.request.build_opener(*handlers)

    def _scrub_value(self, value: Any) -> Any:
        if isinstance(value, str):
            return self.scrub(value)
        if isinstance(value, dict):
            return {self.scrub(str(k)): self._scrub_value(v) for k, v in value.items()}
        if isinstance(value, list):
            return [self._scrub_value(v) for v in value]
        return value

    def scrub(self, text: str) -> str:
        """``text`` with the API key (if any) replaced by ``***``."""
        if self._api_key and self._api_key in text:
            return text.replace(self._api_key, "***")
        return text

    @staticmethod
    def _read_key(name: str | None) -> str | None:
        if name is not None:
            value = os.environ.get(name)
            if not value:
                raise InputError(f"the environment variable {name} (the API key) is not set")
            return value
        for candidate in API_KEY_ENVS:
            value = os.environ.get(candidate)
            if value:
                return value
        return None

    def describe(self) -> dict[str, Any]:
        """The settings recorded in llm.json: URL, timeout, retries; never the key."""
        info: dict[str, Any] = {
            "base_url": self.base_url, "timeout": self.timeout, "retries": self.retries,
        }
        if self.max_tokens is not None:
            info["max_tokens"] = self.max_tokens
        if self.extra:
            info["extra"] = dict(self.extra)
        return info

    def provenance(self) -> str:
        """Where the answers come from."""
        return f"answers of {self.model} at {self.url}, recorded by lgts propose"

    def _request(self, body: dict[str, Any]) -> urllib.request.Request:
        headers = {"Content-Type": "application/json", "Accept": "application/json"}
        if self._api_key:
            headers["Authorization"] = f"Bearer {self._api_key}"
        data = json.dumps(body).encode("utf-8")
        return urllib.request.Request(self.url, data=data, headers=headers, method="POST")

    def complete(
        self, messages: Sequence[Message], *, temperature: float, seed: int | None
    ) -> Completion:
        """Send the chat and return the first choice's message.

        Raises:
            LLMError: the server cannot be reached, keeps failing, refuses the request,
                or answers something that is not a chat completion.
        """
        body: dict[str, Any] = {
            "model": self.model,
            "messages": [dict(m) for m in messages],
            "temperature": temperature,
            "stream": False,
        }
        if seed is not None:
            body["seed"] = seed
        if self.max_tokens is not None:
            body["max_tokens"] = self.max_tokens
        body.update(self.extra)
        try:
            raw = self._post(body)
            completion = self._completion(raw)
        except LLMError as err:
            raise LLMError(self.scrub(str(err))) from None
        return Completion(
            text=self.scrub(completion.text),
            model=None if completion.model is None else self.scrub(completion.model),
            finish_reason=None if completion.finish_reason is None
            else self.scrub(completion.finish_reason),
            usage=self._scrub_value(completion.usage),
        )

    def _fetch(self, body: dict[str, Any]) -> bytes:
        """One request, answered in full within ``timeout`` seconds.

        The request runs in a helper thread, so that no server, however slowly it
        answers (a byte every few seconds keeps every socket read within its own
        timeout), holds the caller past the deadline; past it, the connection is
        closed and the helper ends with it.

        Raises:
            _Deadline: no complete answer within the deadline.
            LLMError: the answer is larger than :data:`MAX_RESPONSE_BYTES`.
            urllib.error.URLError, OSError, http.client.HTTPException: as urllib raises.
        """
        box: dict[str, Any] = {}

        def work() -> None:
            try:
                response = self._opener.open(self._request(body), timeout=self.timeout)
                box["response"] = response
                with response:
                    chunks, size = [], 0
                    while True:
                        chunk = response.read1(65536)
                        if not chunk:
                            break
                        size += len(chunk)
                        if size > MAX_RESPONSE_BYTES:
                            raise LLMError(f"{self.url}: the answer is larger than "
                                           f"{MAX_RESPONSE_BYTES:,} bytes")
                        chunks.append(chunk)
                box["data"] = b"".join(chunks)
            except urllib.error.HTTPError as err:
                try:  # the start of the error body, read here within the deadline
                    err.lgts_detail = err.read(4096) or b""  # type: ignore[attr-defined]
                except OSError:  # the body broke off
                    err.lgts_detail = b""  # type: ignore[attr-defined]
                box["error"] = err
            except BaseException as err:
                box["error"] = err

        worker = threading.Thread(target=work, name="lgts-openai-request", daemon=True)
        worker.start()
        worker.join(self.timeout)
        if worker.is_alive():
            response = box.get("response")
            if response is not None:
                try:
                    response.close()
                except Exception:
                    pass
            raise _Deadline
        if "error" in box:
            raise box["error"]
        return box["data"]

    def _post(self, body: dict[str, Any]) -> bytes:
        last = ""
        for attempt in range(self.retries + 1):
            wait = min(self.backoff * 2**attempt, self.max_backoff)
            try:
                return self._fetch(body)
            except urllib.error.HTTPError as err:
                if err.code in _REDIRECT_STATUS:
                    where = err.headers.get("Location") if err.headers else None
                    err.close()
                    raise LLMError(
                        f"{self.url}: HTTP {err.code} redirects to {where or 'another URL'}; "
                        "lgts follows no redirect (the API key would go with it): give the "
                        "URL it points to as --base-url"
                    ) from None
                detail = _excerpt(getattr(err, "lgts_detail", b""))
                err.close()
                if err.code not in _RETRY_STATUS:
                    raise LLMError(
                        f"{self.url}: HTTP {err.code} {err.reason}"
                        + (f": {detail}" if detail else "")
                    ) from None
                last = f"HTTP {err.code} {err.reason}" + (f": {detail}" if detail else "")
                after = err.headers.get("Retry-After") if err.headers else None
                if after:
                    try:
                        asked = float(after)
                    except ValueError:  # an HTTP date, or nonsense: keep the backoff
                        asked = wait
                    if math.isfinite(asked):  # NaN would reach time.sleep
                        wait = min(max(asked, wait), self.max_backoff)
            except (TimeoutError, _Deadline):
                last = f"no answer within {self.timeout:g} s"
            except urllib.error.URLError as err:
                reason = err.reason
                if isinstance(reason, TimeoutError):
                    last = f"no answer within {self.timeout:g} s"
                else:
                    last = f"cannot connect: {reason}"
            except (OSError, http.client.HTTPException) as err:  # reset, bad status line
                last = f"connection failed: {type(err).__name__}: {err}"
            if attempt < self.retries:
                self._sleep(wait)
        tries = self.retries + 1
        raise LLMError(
            f"cannot get an answer from {self.url} after {tries} tr{'y' if tries == 1 else 'ies'}:"
            f" {last}"
        )

    def _completion(self, raw: bytes) -> Completion:
        try:
            data = json.loads(raw)
        except (ValueError, RecursionError):  # not JSON, not UTF-8, too deep, huge integers
            raise LLMError(f"{self.url}: the answer is not JSON: {_excerpt(raw)!r}") from None
        try:
            choice = data["choices"][0]
            message = choice["message"]
            content = message.get("content")
        except (KeyError, IndexError, TypeError, AttributeError):
            if isinstance(data, dict) and "error" in data:
                raise LLMError(f"{self.url}: the server reports an error: "
                               f"{_excerpt(json.dumps(data['error']))}") from None
            raise LLMError(
                f"{self.url}: the answer has no choices[0].message: {_excerpt(raw)!r}"
            ) from None
        if content is not None and not isinstance(content, str):
            raise LLMError(f"{self.url}: choices[0].message.content is not text: "
                           f"{_excerpt(json.dumps(content))!r}")
        usage = data.get("usage") if isinstance(data.get("usage"), dict) else {}
        return Completion(
            text=content or "",
            model=data.get("model") if isinstance(data.get("model"), str) else None,
            finish_reason=choice.get("finish_reason") if isinstance(choice, dict) else None,
            usage=usage,
        )


__all__ = ["API_KEY_ENVS", "DEFAULT_BASE_URL", "MAX_RESPONSE_BYTES", "MAX_RETRIES",
           "MAX_TIMEOUT", "MAX_TOKENS", "OpenAIBackend"]
