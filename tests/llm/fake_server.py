"""A fake OpenAI-compatible chat-completions server for tests: real HTTP on 127.0.0.1.

Scripted replies are served in order, one per request; each request is recorded
(path, headers, JSON body). Port 0 lets the OS pick a free port; only loopback is used.
"""

from __future__ import annotations

import json
import threading
from collections import deque
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass
class Reply:
    """One scripted reply: status, body bytes, headers, a delay before answering, and
    ``drip`` seconds between the body's bytes (0: the body at once)."""

    status: int = 200
    body: bytes = b""
    headers: dict[str, str] = field(default_factory=dict)
    delay: float = 0.0
    drip: float = 0.0


def answer(text: str | None, model: str = "fake-model", finish_reason: str = "stop") -> Reply:
    """A chat-completions reply whose first choice says ``text``."""
    data = {
        "id": "chatcmpl-fake",
        "object": "chat.completion",
        "model": model,
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text},
                     "finish_reason": finish_reason}],
        "usage": {"prompt_tokens": 10, "completion_tokens": 20, "total_tokens": 30},
    }
    return Reply(200, json.dumps(data).encode(), {"Content-Type": "application/json"})


def status(code: int, body: str = "", headers: dict[str, str] | None = None) -> Reply:
    """An error reply with the given HTTP status."""
    return Reply(code, body.encode(), dict(headers or {}))


def raw(body: bytes, code: int = 200) -> Reply:
    """A reply with an arbitrary body (malformed JSON, say)."""
    return Reply(code, body, {"Content-Type": "application/json"})


def slow(reply: Reply, seconds: float) -> Reply:
    """``reply``, sent only after ``seconds``."""
    return Reply(reply.status, reply.body, reply.headers, seconds)


def dripping(reply: Reply, seconds: float) -> Reply:
    """``reply`` with one byte of its body every ``seconds``."""
    return Reply(reply.status, reply.body, reply.headers, reply.delay, seconds)


class FakeOpenAI:
    """The server; use as a context manager, then ``script(...)`` the replies."""

    def __init__(self) -> None:
        self.replies: deque[Reply] = deque()
        self.requests: list[dict[str, Any]] = []
        self._stop = threading.Event()
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", 0))
                data = self.rfile.read(length)
                try:
                    body = json.loads(data)
                except ValueError:
                    body = None
                with server._lock:
                    server.requests.append(
                        {"path": self.path, "headers": dict(self.headers), "body": body}
                    )
                    reply = server.replies.popleft() if server.replies else status(
                        418, '{"error": {"message": "fake server: no scripted reply left"}}'
                    )
                if reply.delay and server._stop.wait(reply.delay):
                    return
                try:
                    self.send_response(reply.status)
                    for key, value in reply.headers.items():
                        self.send_header(key, value)
                    self.send_header("Content-Length", str(len(reply.body)))
                    self.end_headers()
                    if not reply.drip:
                        self.wfile.write(reply.body)
                    for index in range(len(reply.body) if reply.drip else 0):
                        self.wfile.write(reply.body[index:index + 1])
                        self.wfile.flush()
                        if server._stop.wait(reply.drip):
                            return
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (a timeout test)

            def log_message(self, *args: Any) -> None:
                pass

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(
            target=self._server.serve_forever, kwargs={"poll_interval": 0.02}, daemon=True
        )

    @property
    def base_url(self) -> str:
        host, port = self._server.server_address[:2]
        return f"http://{host}:{port}/v1"

    def script(self, *replies: Reply) -> FakeOpenAI:
        """Queue replies, served in order."""
        self.replies.extend(replies)
        return self

    def __enter__(self) -> FakeOpenAI:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=5)
