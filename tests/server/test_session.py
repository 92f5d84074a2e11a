"""The WebSocket session: loading, stepping, playing, errors, closing."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from starlette.testclient import TestClient

from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from fosssim.io.xml import read_scene
from fosssim.scene import SceneError
from fosssim.server import protocol as P
from fosssim.simulation import Simulation
from oracle import oracle_cases, oracle_path
from server.conftest import Frame, Socket


def spring() -> dict[str, Any]:
    return scene_to_dict(load_demo("spring"))


def assert_matches(frame: Frame, sim: Simulation) -> None:
    """A frame is the simulation's state: positions to float32, energies exactly."""
    assert frame.step == sim.step_index
    assert frame.t == sim.t
    np.testing.assert_array_equal(frame.xy, sim.x.astype(np.float32))
    assert frame.kinetic == sim.kinetic_energy()
    assert frame.potential == sim.potential_energy()
    assert frame.momentum == tuple(sim.momentum())


def test_load_replies_loaded_then_frame_zero(sock: Socket) -> None:
    loaded, f0 = sock.load(spring())
    scene = load_demo("spring")
    assert loaded["n"] == 2 and loaded["dt"] == scene.integrator.dt
    assert loaded["num_steps"] == scene.num_steps
    assert loaded["edges"] == [[0, 1]]
    assert loaded["scene"] == scene_to_dict(scene)
    assert_matches(f0, Simulation(scene))
    np.testing.assert_array_equal(f0.xy, [-4, 0, 4, 0])


def test_step_frames_equal_the_simulation(sock: Socket) -> None:
    sock.load(scene_to_dict(load_demo("pendulum-chain")))
    sim = Simulation(load_demo("pendulum-chain"))
    sock.send(type="step", count=7)
    for _ in range(7):
        sim.step()
        assert_matches(sock.frame(), sim)
    sock.send(type="step")  # count defaults to 1
    sim.step()
    assert_matches(sock.frame(), sim)


def test_invalid_scene_gives_problems_and_the_old_scene_goes_on(sock: Socket) -> None:
    sock.load(spring())
    sock.send(type="step", count=2)
    sock.frame(), sock.frame()
    bad = spring()
    bad["particles"][1]["m"] = -1
    bad["forces"][0]["k"] = "stiff"
    sock.send(type="load", scene=bad)
    msg = sock.json()
    assert msg["type"] == "problems"
    where = {(p["kind"], p["index"], p["attribute"]) for p in msg["problems"]}
    assert ("particle", 1, "m") in where and ("springforce", 0, "k") in where
    assert all(p["message"] for p in msg["problems"])
    # The old scene is still there, where it was.
    sim = Simulation(load_demo("spring"))
    for _ in range(3):
        sim.step()
    sock.send(type="step")
    assert_matches(sock.frame(), sim)


def test_scene_the_core_cannot_run_gives_problems(sock: Socket) -> None:
    scene = spring()
    scene["collision"] = {"type": "simple", "COR": 1.0, "k": 100.0, "thickness": 0.01,
                          "maxiters": 10}
    try:
        Simulation(load_demo("spring").model_copy(update={"collision": None}))
        from fosssim.io.json import scene_from_dict
        Simulation(scene_from_dict(scene))
    except SceneError as exc:
        sock.send(type="load", scene=scene)
        msg = sock.json()
        assert msg["type"] == "problems"
        assert [p["message"] for p in msg["problems"]] == [p.message for p in exc.problems]
    else:  # collisions are supported: the scene loads
        assert sock.load(scene)[0]["n"] == 2


def test_play_sends_frames_and_pause_stops_them(sock: Socket) -> None:
    sock.load(spring())
    sock.send(type="rate", fps=240)
    sock.send(type="play")
    assert sock.json() == {"type": "state", "playing": True, "step": 0}
    steps = [sock.frame().step for _ in range(5)]
    assert steps == [1, 2, 3, 4, 5]
    sock.send(type="pause")
    last = steps[-1]
    while True:
        m = sock.receive()
        if isinstance(m, Frame):
            assert m.step == last + 1
            last = m.step
            continue
        assert m == {"type": "state", "playing": False, "step": last}
        break
    # Nothing more is on its way: the next thing to arrive is the answer to a ping.
    time.sleep(0.1)
    assert sock.ping()["type"] == "error"


def test_speed_takes_steps_per_frame(sock: Socket) -> None:
    sock.load(spring())
    sock.send(type="speed", steps_per_frame=10)
    sock.send(type="rate", fps=240)
    sock.send(type="play")
    assert sock.json()["playing"] is True
    sim = Simulation(load_demo("spring"))
    for _ in range(3):
        for _ in range(10):
            sim.step()
        assert_matches(sock.frame(), sim)
    sock.send(type="pause")


def test_playing_stops_at_the_scene_duration(sock: Socket) -> None:
    scene = spring()
    scene["duration"] = 0.1  # 10 steps of 0.01
    sock.load(scene)
    sock.send(type="speed", steps_per_frame=4)
    sock.send(type="rate", fps=240)
    sock.send(type="play")
    assert sock.json()["playing"] is True
    assert [sock.frame().step for _ in range(3)] == [4, 8, 10]
    assert sock.json() == {"type": "state", "playing": False, "step": 10}
    sock.send(type="step")  # stepping goes on past the end
    assert sock.frame().step == 11


def test_reset_goes_back_to_frame_zero(sock: Socket) -> None:
    _, f0 = sock.load(spring())
    sock.send(type="step", count=3)
    for _ in range(3):
        sock.frame()
    sock.send(type="reset")
    again = sock.frame()
    assert again.step == 0
    np.testing.assert_array_equal(again.xy, f0.xy)
    assert sock.json() == {"type": "state", "playing": False, "step": 0}


def test_blow_up_pauses_with_an_error_and_keeps_the_scene(sock: Socket) -> None:
    scene = spring()
    # Explicit Euler grows this spring's energy about 8x a step: float32 overflows near step 80.
    scene["integrator"] = {"type": "explicit-euler", "dt": 0.02}
    scene["forces"][0]["k"] = 1e4
    scene["duration"] = 1000.0
    sock.load(scene)
    sock.send(type="speed", steps_per_frame=50)
    sock.send(type="rate", fps=240)
    sock.send(type="play")
    assert sock.json()["playing"] is True
    last = 0
    while True:
        m = sock.receive()
        if isinstance(m, Frame):
            assert np.isfinite(m.xy).all()
            last = m.step
            continue
        break
    assert m["type"] == "error" and "NaN" in m["message"], m
    state = sock.json()
    assert state["type"] == "state" and state["playing"] is False and state["step"] > last
    # Stepping on, one frame per step: the frames before the failing step all arrive.
    sock.send(type="reset")
    sock.frame(), sock.json()
    sock.send(type="speed", steps_per_frame=1)
    sock.send(type="step", count=10_000)
    steps = []
    while isinstance(m := sock.receive(), Frame):
        steps.append(m.step)
    assert m["type"] == "error"
    assert steps == list(range(1, len(steps) + 1)) and len(steps) > 50
    assert sock.json()["step"] == len(steps) + 1
    sock.send(type="reset")
    assert sock.frame().step == 0
    assert sock.json()["step"] == 0


@pytest.mark.parametrize("text, says", [
    ("not json", "message not understood"),
    ('{"type": "warp"}', "warp"),
    ('{"type": "speed", "steps_per_frame": 5000}', "steps_per_frame"),
    ('{"type": "load"}', "scene"),
])
def test_bad_messages_get_an_error_and_the_session_goes_on(sock: Socket, text: str,
                                                           says: str) -> None:
    sock.ws.send_text(text)
    msg = sock.json()
    assert msg["type"] == "error" and says in msg["message"], msg
    sock.load(spring())


def test_binary_and_commands_before_load_get_errors(sock: Socket) -> None:
    sock.ws.send_bytes(b"\x00\x01")
    assert "binary" in sock.json()["message"]
    for cmd in ("play", "step", "reset"):
        sock.send(type=cmd)
        msg = sock.json()
        assert msg["type"] == "error" and "load" in msg["message"]
    sock.load(spring())


def test_two_tabs_have_their_own_simulations(client: TestClient) -> None:
    with client.websocket_connect(P.WS_PATH) as a, client.websocket_connect(P.WS_PATH) as b:
        sa, sb = Socket(a), Socket(b)
        sa.load(spring())
        sb.load(scene_to_dict(load_demo("orbit")))
        sa.send(type="step", count=2)
        sb.send(type="step")
        assert [sa.frame().step, sa.frame().step] == [1, 2]
        assert sb.frame().step == 1 and sb.n == 2


def test_closing_the_socket_stops_its_simulation(client: TestClient, app: Any) -> None:
    with client.websocket_connect(P.WS_PATH) as ws:
        s = Socket(ws)
        s.load(scene_to_dict(load_demo("cloth")))
        s.send(type="play")
        s.json(), s.frame()
        (session,) = app.state.sessions
        threads = list(session.executor._threads)
        assert threads and all(t.is_alive() for t in threads)
    deadline = time.monotonic() + 10
    while (app.state.sessions or any(t.is_alive() for t in threads)) \
            and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not app.state.sessions, "the session outlived its socket"
    assert not any(t.is_alive() for t in threads), "the simulation thread outlived its socket"
    assert session.closed and not session.playing


@pytest.mark.oracle
@pytest.mark.parametrize("rel", oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional", "t2m1",
                                             "t2m2", "t2m3", "t4m1"))
def test_every_course_scene_loads_and_steps_like_the_core(sock: Socket, rel: str) -> None:
    scene = read_scene(oracle_path(rel))
    try:
        sim = Simulation(scene)
    except SceneError as exc:  # the core cannot run it yet: the page is told why
        sock.send(type="load", scene=scene_to_dict(scene))
        msg = sock.json()
        assert msg["type"] == "problems"
        assert [p["message"] for p in msg["problems"]] == [p.message for p in exc.problems]
        return
    _, f0 = sock.load(scene_to_dict(scene))
    assert_matches(f0, sim)
    sock.send(type="step", count=3)
    for _ in range(3):
        sim.step()
        assert_matches(sock.frame(), sim)
