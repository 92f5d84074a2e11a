"""Bounds on what one HTTP request may ask of the server.

``BodyLimit`` is ASGI middleware that refuses a request body larger than its
limit (413, with the limit said) before the application sees any of it: a
``Content-Length`` over the limit is refused at once, and a body sent in chunks
is counted as it arrives. The body is then replayed to the application, and
whatever the client sends after it (``http.disconnect`` when it goes away)
is passed through, so handlers can still notice a client that left.
"""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any

__all__ = ["BodyLimit", "MAX_BODY", "too_large_message"]

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

# A 200 x 200-cell elastic sheet (40,401 particles, 80,000 triangles) is 25 MB of JSON.
MAX_BODY = 40 * 2**20


def too_large_message(size: int | None, limit: int) -> str:
    """What a client is told when its body is over ``limit`` bytes."""
    got = f"{size:,} bytes" if size is not None else f"more than {limit:,} bytes"
    return (f"the request body is {got}; the limit is {limit:,} bytes ({limit / 2**20:g} MiB), "
            "set by 'fosssim serve --max-body MIB'")


class BodyLimit:
    """Middleware: bodies over ``max_bytes`` are answered with 413 and a problems list."""

    def __init__(self, app: ASGIApp, max_bytes: int = MAX_BODY):
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = _content_length(scope)
        if declared is not None and declared > self.max_bytes:
            await _refuse(send, too_large_message(declared, self.max_bytes))
            return
        chunks: list[bytes] = []
        size = 0
        while True:
            message = await receive()
            if message["type"] != "http.request":  # the client left before sending it all
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.max_bytes:
                await _refuse(send, too_large_message(None, self.max_bytes))
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(chunks)
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def _content_length(scope: Scope) -> int | None:
    for name, value in scope.get("headers", ()):
        if name == b"content-length":
            try:
                return int(value)
            except ValueError:
                return None
    return None


async def _refuse(send: Send, message: str) -> None:
    body = json.dumps({"problems": [{"kind": "scene", "index": None, "attribute": None,
                                     "message": message, "line": None}]}).encode()
    await send({"type": "http.response.start", "status": 413,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})
