"""Users' code through the WebSocket: `code`, `check_derivatives`, what a failure shows.

The app runs with a 2 s time limit; its sandbox pool starts with the first `code` of the
module's client and ends with it.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from starlette.testclient import TestClient

from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from fosssim.sandbox import Limits, WorkerPool
from fosssim.server import protocol as P
from fosssim.server.app import create_app
from sandbox.procs import descends_from
from server.conftest import Frame, Socket

CALL = 2.0

SPRING = '''
import numpy as np
import fosssim
from fosssim import Param


@fosssim.register_force
class Spring(fosssim.InstanceForce):
    """The built-in spring, per instance."""

    xml_name = "springforce"
    params = (Param("edge", kind="edge"), Param("k", rule="nonnegative"),
              Param("l0", rule="nonnegative"), Param("b", default=0.0, rule="nonnegative"))

    def energy(self, x, v, p):
        return 0.5 * p["k"] * (np.linalg.norm(x[1] - x[0]) - p["l0"]) ** 2

    def gradient(self, x, v, p):
        {gradient}
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = FACTOR * p["k"] * (l - p["l0"]) * d / l
        return np.array([-g, g])

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        B = p["k"] * (np.outer(n, n) + (l - p["l0"]) / l * (np.eye(2) - np.outer(n, n)))
        return np.block([[B, -B], [-B, B]])


FACTOR = {factor}
'''


def spring_code(factor: float = 1.0, gradient: str = "pass") -> str:
    return SPRING.replace("{factor}", repr(factor)).replace("{gradient}", gradient)


def line_of(source: str, text: str) -> int:
    return next(k for k, line in enumerate(source.splitlines(), 1) if text in line)


def spring() -> dict[str, Any]:
    return scene_to_dict(load_demo("spring"))


@pytest.fixture(scope="module")
def code_app(tmp_path_factory: pytest.TempPathFactory) -> FastAPI:
    ws = tmp_path_factory.mktemp("workspace")
    return create_app(ws, static_dir=ws / "no-static", limits=Limits(call_seconds=CALL),
                      spare_workers=2)


@pytest.fixture(scope="module")
def code_client(code_app: FastAPI) -> Iterator[TestClient]:
    with TestClient(code_app) as c:
        yield c


@pytest.fixture
def sock(code_client: TestClient) -> Iterator[Socket]:
    with code_client.websocket_connect(P.WS_PATH) as ws:
        yield Socket(ws)


def until(sock: Socket, kind: str, limit: int = 10_000) -> tuple[dict[str, Any], list[Frame],
                                                                  list[dict[str, Any]]]:
    """Read up to the first message of ``kind``: it, the frames and other messages before it."""
    frames: list[Frame] = []
    others: list[dict[str, Any]] = []
    for _ in range(limit):
        m = sock.receive()
        if isinstance(m, Frame):
            frames.append(m)
        elif m["type"] == kind:
            return m, frames, others
        else:
            others.append(m)
    raise AssertionError(f"no {kind!r} message")


def send_code(sock: Socket, source: str, id: int = 1) -> dict[str, Any]:
    """Send code; its answer (code_loaded or code_error), after any output."""
    sock.send(type="code", source=source, id=id)
    while True:
        m = sock.json()
        if m["type"] in ("code_loaded", "code_error"):
            assert m["id"] == id
            return m
        assert m["type"] == "output", m


def loaded_ok(msg: dict[str, Any]) -> dict[str, Any]:
    assert msg["type"] == "code_loaded", msg  # the problem, if the code failed to start
    return msg


def announced(sock: Socket) -> Frame:
    """`loaded`, frame 0 and `state` after code that replaced the session's forces."""
    loaded = sock.json()
    assert loaded["type"] == "loaded", loaded
    sock.n, sock.triangles = loaded["n"], len(loaded["triangles"])
    f0 = sock.frame()
    assert f0.step == 0
    assert sock.json() == {"type": "state", "playing": False, "step": 0}
    return f0


def steps(sock: Socket, count: int) -> list[Frame]:
    sock.send(type="step", count=count)
    return [sock.frame() for _ in range(count)]


def builtin_frames(code_client: TestClient, count: int) -> list[Frame]:
    with code_client.websocket_connect(P.WS_PATH) as ws:
        s = Socket(ws)
        s.load(spring())
        return steps(s, count)


def the_pool(app: FastAPI) -> WorkerPool:
    pool = app.state.pool.pool
    assert pool is not None, "no code was sent yet"
    return pool


# ---------------------------------------------------------------------------------------


def test_code_is_loaded_then_the_scene_again(sock: Socket) -> None:
    sock.load(spring())
    msg = send_code(sock, spring_code())
    assert msg["type"] == "code_loaded" and msg["replaced"] == ["springforce"]
    assert [f["type"] for f in msg["forces"]] == ["springforce"]
    f0 = announced(sock)
    np.testing.assert_array_equal(f0.xy, [-4, 0, 4, 0])


def test_the_right_spring_gives_the_builtins_frames_a_wrong_one_does_not(
        sock: Socket, code_client: TestClient) -> None:
    want = builtin_frames(code_client, 30)
    sock.load(spring())
    loaded_ok(send_code(sock, spring_code(1.0)))
    announced(sock)
    right = steps(sock, 30)
    assert [f.step for f in right] == list(range(1, 31))
    for a, b in zip(right, want):
        np.testing.assert_array_equal(a.xy, b.xy)  # float32 positions, exactly
    loaded_ok(send_code(sock, spring_code(1.5), id=2))
    announced(sock)
    wrong = steps(sock, 30)
    assert np.abs(wrong[-1].xy - want[-1].xy).max() > 1e-3


def test_a_syntax_error_keeps_the_previous_code_running(sock: Socket) -> None:
    sock.load(spring())
    loaded_ok(send_code(sock, spring_code()))
    announced(sock)
    msg = send_code(sock, "import numpy\nx = (1,\ny = 2 +\n", id=2)
    assert msg["type"] == "code_error"
    p = msg["problem"]
    assert p["message"].startswith("SyntaxError") and p["line"] == 2 and p["column"] == 5
    assert p["during"] == "loading the code" and p["limit"] is None
    sock.send(type="play")
    assert sock.json() == {"type": "state", "playing": True, "step": 0}
    got = [sock.frame() for _ in range(3)]
    assert [f.step for f in got] == [1, 2, 3]
    sock.send(type="pause")
    state, _, _ = until(sock, "state")
    assert state["playing"] is False


def test_an_exception_while_playing(sock: Socket) -> None:
    src = spring_code(gradient="Spring.calls = getattr(Spring, 'calls', 0) + 1\n"
                               "        if Spring.calls > 5: raise ValueError('too far')")
    sock.load(spring())
    loaded_ok(send_code(sock, src))
    announced(sock)
    sock.send(type="play")
    assert sock.json()["playing"] is True
    error, frames, others = until(sock, "code_error")
    # symplectic Euler asks one gradient per step: steps 1-5 ran, step 6 failed
    assert [f.step for f in frames] == [1, 2, 3, 4, 5]
    p = error["problem"]
    assert p["message"] == "ValueError: too far" and p["line"] == line_of(src, "raise ValueError")
    assert p["during"] == "step 6" and p["limit"] is None
    assert [e["function"] for e in p["traceback"]] == ["gradient"]  # fosssim's frames cut
    assert p["traceback"][0]["text"].startswith("if Spring.calls > 5")
    state = sock.json()
    assert state == {"type": "state", "playing": False, "step": 5}


def test_an_endless_loop_in_a_step_while_another_session_plays(
        sock: Socket, code_client: TestClient) -> None:
    src = spring_code(gradient="while Spring is not None: pass")
    sock.load(spring())
    loaded_ok(send_code(sock, src))
    announced(sock)
    with code_client.websocket_connect(P.WS_PATH) as ws2:
        other = Socket(ws2)
        other.load(spring())
        other.send(type="play")
        assert other.json()["playing"] is True
        seen: list[tuple[float, int]] = []
        stop = threading.Event()

        def watch() -> None:
            while not stop.is_set():
                m = other.receive()
                if isinstance(m, Frame):
                    seen.append((time.monotonic(), m.step))

        t = threading.Thread(target=watch, daemon=True)
        t.start()
        time.sleep(0.3)
        t0 = time.monotonic()
        sock.send(type="play")
        assert sock.json()["playing"] is True
        error, frames, _ = until(sock, "code_error")
        took = time.monotonic() - t0
        t1 = time.monotonic()
        time.sleep(0.2)
        stop.set()
        other.send(type="pause")
        t.join(5)
    p = error["problem"]
    assert p["limit"] == "time" and "more than 2 s" in p["message"]
    assert p["line"] == line_of(src, "while Spring") and p["during"] == "step 1"
    assert CALL <= took < CALL + 1.0
    assert sock.json() == {"type": "state", "playing": False, "step": 0}
    # The other tab went on: frames all through the hung one's two seconds.
    during = [s for at, s in seen if t0 + 0.2 <= at <= t1]
    assert len(during) > 20 and during == sorted(during)


def test_check_derivatives_names_the_planted_error(sock: Socket) -> None:
    src = spring_code(factor=1.25)  # the gradient a quarter too big, the energy right
    sock.load(spring())
    loaded_ok(send_code(sock, src))
    announced(sock)
    steps(sock, 3)
    sock.send(type="check_derivatives", id=7)
    report, _, _ = until(sock, "derivatives")
    assert report["id"] == 7 and report["ok"] is False
    worst = report["problems"][0]
    assert worst["force"] == "springforce" and worst["instance"] == 0
    assert worst["quantity"] == "gradient" and 0 <= worst["row"] < 4
    assert worst["error"] > 0.1
    assert any("springforce" in line for line in report["checked"])


def test_print_output_comes_as_an_output_message(sock: Socket) -> None:
    sock.load(spring())
    sock.send(type="code", source=spring_code(gradient="print('grad at', round(float(x[0, 0]), 3))")
              + "print('hello from the module')\n", id=3)
    out, _, _ = until(sock, "output")
    assert out["text"] == "hello from the module\n"
    assert sock.json()["type"] == "code_loaded"
    announced(sock)
    sock.send(type="step", count=2)
    out, frames, _ = until(sock, "output")  # one batch: its frames, then what it printed
    assert [f.step for f in frames] == [1, 2]
    assert out["text"].startswith("grad at -4.0\n") and out["text"].count("grad at") == 2


def test_empty_code_goes_back_to_the_builtins(sock: Socket, code_client: TestClient) -> None:
    want = builtin_frames(code_client, 10)
    sock.load(spring())
    loaded_ok(send_code(sock, spring_code(2.0)))
    announced(sock)
    msg = send_code(sock, "  \n", id=4)
    assert msg["type"] == "code_loaded" and msg["forces"] == [] and msg["replaced"] == []
    announced(sock)
    got = steps(sock, 10)
    for a, b in zip(got, want):
        np.testing.assert_array_equal(a.xy, b.xy)


def test_closing_the_socket_leaves_no_worker(code_client: TestClient, code_app: FastAPI) -> None:
    with code_client.websocket_connect(P.WS_PATH) as ws:
        s = Socket(ws)
        s.load(spring())
        loaded_ok(send_code(s, spring_code()))
        announced(s)
        pool = the_pool(code_app)
        mine = [w for w in list(pool.live) if w not in pool._spare]
        assert len(mine) == 1 and mine[0].alive
        s.send(type="play")
        assert s.json()["playing"] is True
        s.frame()  # closed while playing
    # The session ended with the socket, and with it the worker: process and folder.
    w = mine[0]
    deadline = time.monotonic() + 5
    while w in pool.live and time.monotonic() < deadline:
        time.sleep(0.05)
    assert w not in pool.live and w.proc.poll() is not None
    assert not Path(w.tmpdir).exists()
    assert not descends_from(w.proc.pid, os.getpid())
