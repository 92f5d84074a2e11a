"""The pipe between the server (or ``fosssim run --code``) and a sandboxed worker.

A message is an 8-byte header (uint32 length of the JSON part, uint32 length of
the binary part, little-endian), a JSON object, then raw bytes (frames). JSON,
not pickle, in both directions: the parent reads what untrusted code may have
written, and unpickling it could run code in the parent. The reader bounds both
lengths, so a worker cannot make its parent allocate without limit.
"""

from __future__ import annotations

import json
import os
import select
import struct
import time
from typing import Any

__all__ = ["send", "receive", "WireError", "WireClosed", "WireTimeout", "MAX_JSON", "MAX_BINARY"]

_HEADER = struct.Struct("<II")
MAX_JSON = 64 << 20
MAX_BINARY = 1 << 30


class WireError(Exception):
    """The other side closed the pipe, or sent something that is not a message."""


class WireClosed(WireError):
    """The other side closed the pipe (a worker that is ending, mostly)."""


class WireTimeout(WireError):
    """No whole message arrived before the deadline."""


def send(fd: int, message: dict[str, Any], payload: bytes = b"",
         deadline: float | None = None) -> int:
    """Write one message; the JSON part's size.

    With a ``deadline`` (a ``time.monotonic()`` time) ``fd`` should be non-blocking: a
    peer that stopped reading (a worker that stopped itself, say) makes it a WireTimeout
    instead of a write blocked for ever on a full pipe.
    """
    body = json.dumps(message, separators=(",", ":"), allow_nan=True).encode("utf-8")
    data = memoryview(_HEADER.pack(len(body), len(payload)) + body + payload)
    while data:
        if deadline is not None:
            wait = deadline - time.monotonic()
            if wait <= 0 or not select.select([], [fd], [], wait)[1]:
                raise WireTimeout("the other side took nothing before the deadline")
        try:
            n = os.write(fd, data)
        except BlockingIOError:
            continue
        except BrokenPipeError:
            raise WireClosed("the other side closed the pipe") from None
        data = data[n:]
    return len(body)


def _read_exactly(fd: int, size: int, deadline: float | None) -> bytes:
    parts: list[bytes] = []
    left = size
    while left:
        if deadline is not None:
            wait = deadline - time.monotonic()
            if wait <= 0 or not select.select([fd], [], [], wait)[0]:
                raise WireTimeout("no answer before the deadline")
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            raise WireClosed("the other side closed the pipe")
        parts.append(chunk)
        left -= len(chunk)
    return b"".join(parts)


def receive(fd: int, deadline: float | None = None, *, max_json: int = MAX_JSON,
            max_binary: int = MAX_BINARY) -> tuple[dict[str, Any], bytes]:
    """Read one message; ``deadline`` is a ``time.monotonic()`` time, or None to wait.

    ``max_json`` and ``max_binary`` bound the two parts (the parent passes what the answer
    to its request can hold: a worker must not make it buffer a gigabyte it never asked for).
    """
    n_json, n_bin = _HEADER.unpack(_read_exactly(fd, _HEADER.size, deadline))
    if n_json > min(max_json, MAX_JSON) or n_bin > min(max_binary, MAX_BINARY):
        raise WireError(f"a message of {n_json + n_bin} bytes is larger than allowed")
    body = _read_exactly(fd, n_json, deadline)
    payload = _read_exactly(fd, n_bin, deadline) if n_bin else b""
    try:
        message = json.loads(body)
    except (ValueError, RecursionError):
        # RecursionError: "[[[[...]]]]" nested deeper than the decoder goes. Like any other
        # garbage it must come out as a WireError, not as an exception the caller never expects.
        raise WireError("a message that is not JSON") from None
    if not isinstance(message, dict) or not isinstance(message.get("type"), str):
        raise WireError("a message without a type")
    return message, payload
