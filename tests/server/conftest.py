"""Clients for the web app's server (Starlette's TestClient, in process)."""

from __future__ import annotations

import json
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np
import pytest
from fastapi import FastAPI
from starlette.testclient import TestClient

from fosssim.server import protocol as P
from fosssim.server.app import create_app

F = TypeVar("F")


@dataclass
class Frame:
    step: int
    t: float
    kinetic: float
    potential: float
    momentum: tuple[float, float]
    xy: np.ndarray  # float32, (2N,)
    strain: np.ndarray  # float32, (T,): empty unless the scene has CST triangles


def decode(data: bytes, n: int, triangles: int = 0) -> Frame:
    kind, step, t, ke, pe, px, py = struct.unpack_from(P.FRAME_HEADER_FORMAT, data, 0)
    assert kind == P.FRAME_KIND_POSITIONS
    assert len(data) >= P.FRAME_HEADER_BYTES + 8 * n
    xy = np.frombuffer(data, dtype="<f4", count=2 * n, offset=P.FRAME_HEADER_BYTES)
    end = P.FRAME_HEADER_BYTES + 8 * n
    assert len(data) >= end + 4 * triangles
    strain = np.frombuffer(data, dtype="<f4", count=triangles, offset=end)
    return Frame(step, t, ke, pe, (px, py), xy.copy(), strain.copy())


class KindSocket(Generic[F]):
    """A test client's WebSocket on a kind's page (fluids, rigid bodies): its frames
    decoded by ``decode(data, n)`` (n from the kind's loaded message), JSON otherwise."""

    loaded_type: str = ""

    def __init__(self, sock: Socket, decode: Callable[[bytes, int], F], frame_type: type[F]):
        self.ws = sock.ws
        self.n = 0
        self._decode = decode
        self._frame_type = frame_type

    def send(self, **msg: Any) -> None:
        self.ws.send_text(json.dumps(msg))

    def receive(self) -> dict[str, Any] | F:
        msg = self.ws.receive()
        if msg.get("bytes") is not None:
            return self._decode(msg["bytes"], self.n)
        return json.loads(msg["text"])

    def frame(self) -> F:
        m = self.receive()
        assert isinstance(m, self._frame_type), m
        return m

    def json(self) -> dict[str, Any]:
        m = self.receive()
        assert isinstance(m, dict), f"a frame at step {getattr(m, 'step', '?')}"
        return m

    def load_scene(self, data: dict[str, Any]) -> tuple[dict[str, Any], F]:
        """Send ``load``; its ``loaded_type`` answer, frame 0 and the paused state follow."""
        self.send(type="load", scene=data)
        loaded = self.json()
        assert loaded["type"] == self.loaded_type, loaded
        self.n = loaded["n"]
        f0 = self.frame()
        assert self.json() == {"type": "state", "playing": False, "step": 0}
        return loaded, f0


class Socket:
    """A test client's WebSocket with the protocol's vocabulary."""

    def __init__(self, ws: Any):
        self.ws = ws
        self.n = 0
        self.triangles = 0

    def send(self, **msg: Any) -> None:
        self.ws.send_text(json.dumps(msg))

    def receive(self) -> dict[str, Any] | Frame:
        msg = self.ws.receive()
        if msg.get("bytes") is not None:
            return decode(msg["bytes"], self.n, self.triangles)
        assert msg.get("text") is not None, msg
        return json.loads(msg["text"])

    def json(self) -> dict[str, Any]:
        m = self.receive()
        assert isinstance(m, dict), f"expected a JSON message, got a frame at step {m.step}"
        return m

    def frame(self) -> Frame:
        m = self.receive()
        assert isinstance(m, Frame), f"expected a frame, got {m}"
        return m

    def load(self, scene: dict[str, Any]) -> tuple[dict[str, Any], Frame]:
        """Load ``scene``; the `loaded` message and frame 0 (and the state after them)."""
        self.send(type="load", scene=scene)
        loaded = self.json()
        assert loaded["type"] == "loaded", loaded
        self.n = loaded["n"]
        self.triangles = len(loaded["triangles"])
        f0 = self.frame()
        state = self.json()
        assert state == {"type": "state", "playing": False, "step": 0}
        return loaded, f0

    def ping(self) -> dict[str, Any]:
        """A round trip: a message the server answers at once with an error.

        Whatever arrives before the answer was sent before it; used to show
        that no frame is on its way.
        """
        self.send(type="speed", steps_per_frame=0)
        return self.json()


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    d = tmp_path / "workspace"
    d.mkdir()
    return d


@pytest.fixture
def app(workspace: Path) -> FastAPI:
    return create_app(workspace, static_dir=workspace / "no-static")


@pytest.fixture
def client(app: FastAPI) -> Iterator[TestClient]:
    with TestClient(app) as c:
        yield c


@pytest.fixture
def sock(client: TestClient) -> Iterator[Socket]:
    with client.websocket_connect(P.WS_PATH) as ws:
        yield Socket(ws)
