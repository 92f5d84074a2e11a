"""Compare runs through the WebSocket: variants stepped in lock-step, frames tagged with
their variant, one variant failing while the others go on, the single run left as it was."""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from starlette.testclient import TestClient

from fosssim.demos import load_demo
from fosssim.io.json import scene_from_dict, scene_to_dict
from fosssim.sandbox import Limits
from fosssim.scene import Scene
from fosssim.server import protocol as P
from fosssim.server.app import create_app
from fosssim.server.compare import target_step
from fosssim.simulation import Simulation
from server.conftest import Frame, Socket, decode


@dataclass
class Tagged:
    variant: int
    frame: Frame


def receive(sock: Socket) -> dict[str, Any] | Frame | Tagged:
    """The next message: JSON, a single run's frame, or a variant's frame (prefix read)."""
    msg = sock.ws.receive()
    data = msg.get("bytes")
    if data is None:
        return json.loads(msg["text"])
    kind, variant = struct.unpack_from(P.VARIANT_PREFIX_FORMAT, data, 0)
    if kind == P.FRAME_KIND_VARIANT:
        return Tagged(variant, decode(data[P.VARIANT_PREFIX_BYTES:], sock.n, sock.triangles))
    return decode(data, sock.n, sock.triangles)


def until(sock: Socket, kind: str) -> tuple[dict[str, Any], list[Tagged], list[dict[str, Any]]]:
    """Read up to the first JSON message of ``kind``: it, the variant frames and the other
    JSON messages before it."""
    tagged: list[Tagged] = []
    others: list[dict[str, Any]] = []
    for _ in range(100_000):
        m = receive(sock)
        if isinstance(m, Tagged):
            tagged.append(m)
        elif isinstance(m, Frame):
            raise AssertionError(f"a single run's frame (step {m.step}) while comparing")
        elif m["type"] == kind:
            return m, tagged, others
        elif m["type"] == "code_error" and kind != "code_error":
            raise AssertionError(f"the code failed: {m}")
        else:
            others.append(m)
    raise AssertionError(f"no {kind!r} message")


def with_integrator(scene: Scene, integrator: str | None = None, dt: float | None = None) -> Scene:
    it = scene.integrator.model_copy(update={k: v for k, v in (("type", integrator), ("dt", dt))
                                              if v is not None})
    return scene.model_copy(update={"integrator": it})


def start(sock: Socket, scene: Scene, variants: list[dict[str, Any]]
          ) -> tuple[dict[str, Any], list[Tagged]]:
    sock.load(scene_to_dict(scene))
    sock.send(type="compare", variants=variants)
    info, frames, others = until(sock, "state")
    assert not others[1:], others
    assert others and others[0]["type"] == "compare_loaded", others
    return others[0], frames


def assert_is(frame: Frame, sim: Simulation) -> None:
    """A frame is the simulation's state (positions to float32, energies exactly)."""
    assert (frame.step, frame.t) == (sim.step_index, sim.t)
    np.testing.assert_array_equal(frame.xy, sim.x.astype(np.float32))
    assert frame.kinetic == sim.kinetic_energy() and frame.potential == sim.potential_energy()


def stiff_spring() -> Scene:
    """A particle on a spring to a fixed one: omega = 10 rad/s, and dt = 0.05 gives
    omega dt = 0.5: symplectic Euler keeps its energy within [0.8, 1.34] of the first
    (it conserves a nearby quadratic form), explicit Euler's amplitude grows by
    sqrt(1 + 0.25) a step and passes float32's range near step 800."""
    return scene_from_dict({
        "duration": 60.0, "integrator": {"type": "symplectic-euler", "dt": 0.05},
        "particles": [{"m": 1, "px": 0, "py": 0, "fixed": True},
                      {"m": 1, "px": 1.5, "py": 0}],
        "edges": [{"i": 0, "j": 1}],
        "forces": [{"type": "springforce", "edge": 0, "k": 100.0, "l0": 1.0}],
    })


# ---------------------------------------------------------------------------------------


def test_target_steps_keep_every_variant_at_the_reference_time() -> None:
    # dt 0.01 is the reference; a variant at 0.003 is at the largest step not past K * 0.01.
    for k in range(1, 50):
        s = target_step(k, 1000, 0.01, 0.003, 3334)
        assert s * 0.003 <= k * 0.01 + 1e-12 < (s + 1) * 0.003
        assert target_step(k, 1000, 0.01, 0.01, 1000) == k
    assert target_step(1000, 1000, 0.01, 0.003, 3334) == 3334  # the end: its own last step
    assert target_step(5, 1000, 0.01, 0.005, 2000) == 10  # exact ratios are not rounded down


def test_variants_step_in_lock_step_with_tagged_frames(sock: Socket) -> None:
    orbit = load_demo("orbit")
    info, f0 = start(sock, orbit, [{}, {"integrator": "explicit-euler"}])
    labels = [v["label"] for v in info["variants"]]
    assert labels == ["symplectic-euler, dt=0.005", "explicit-euler, dt=0.005"]
    assert info["n"] == 2 and info["dt"] == 0.005 and info["num_steps"] == orbit.num_steps
    assert [t.variant for t in f0] == [0, 1] and all(t.frame.step == 0 for t in f0)
    sims = [Simulation(orbit), Simulation(with_integrator(orbit, "explicit-euler"))]
    sock.send(type="step", count=30)
    for k in range(30):
        for v in (0, 1):
            m = receive(sock)
            assert isinstance(m, Tagged) and m.variant == v, m
            sims[v].step()
            assert_is(m.frame, sims[v])
    # The runs differ: the integrators are not the same.
    assert not np.array_equal(sims[0].x, sims[1].x)
    sock.send(type="pause")
    assert receive(sock) == {"type": "state", "playing": False, "step": 30}


def test_variants_of_different_dt_meet_at_the_same_times(sock: Socket) -> None:
    spring = load_demo("spring")
    info, _ = start(sock, spring, [{"dt": 0.01}, {"dt": 0.0025}, {"dt": 0.005}])
    assert info["dt"] == 0.01
    assert [v["num_steps"] for v in info["variants"]] == [2000, 8000, 4000]
    sims = [Simulation(with_integrator(spring, dt=dt)) for dt in (0.01, 0.0025, 0.005)]
    sock.send(type="step", count=5)
    for k in range(1, 6):
        for v, per in ((0, 1), (1, 4), (2, 2)):
            m = receive(sock)
            assert isinstance(m, Tagged) and m.variant == v
            for _ in range(per):
                sims[v].step()
            assert_is(m.frame, sims[v])
            assert m.frame.t == pytest.approx(0.01 * k, abs=1e-12)


def test_one_variant_blows_up_the_others_go_on(sock: Socket) -> None:
    scene = stiff_spring()
    start(sock, scene, [{}, {"integrator": "explicit-euler"}])
    good = Simulation(scene)
    sock.send(type="rate", fps=240)
    sock.send(type="speed", steps_per_frame=10)
    sock.send(type="play")
    assert receive(sock) == {"type": "state", "playing": True, "step": 0}
    failed: dict[str, Any] | None = None
    explicit_steps: list[int] = []
    good_energy: list[float] = []
    after = 0
    while after < 20:  # twenty frames of the good run after the failure
        m = receive(sock)
        if isinstance(m, dict):
            assert m["type"] == "variant_failed", m
            assert failed is None, "told twice"
            failed = m
            continue
        assert isinstance(m, Tagged)
        if m.variant == 1:
            assert failed is None, "the failed run sent a frame after its failure"
            explicit_steps.append(m.frame.step)
            assert np.isfinite(m.frame.xy).all()
            continue
        for _ in range(10):
            good.step()
        assert_is(m.frame, good)
        good_energy.append(m.frame.kinetic + m.frame.potential)
        after += failed is not None
    sock.send(type="pause")
    while not (isinstance(m := receive(sock), dict) and m["type"] == "state"):
        pass
    assert failed is not None and failed["variant"] == 1
    assert "infinite or NaN" in failed["message"] and failed["problem"] is None
    # It failed within the ten steps after its last frame: (1.25 ** 0.5) ** 800 ~ 1e38.
    assert explicit_steps[-1] < failed["step"] <= explicit_steps[-1] + 10
    assert 700 < failed["step"] < 900
    # The stable run's energy stayed bounded all the while.
    e0 = Simulation(scene).kinetic_energy() + Simulation(scene).potential_energy()
    assert max(good_energy) < 1.4 * e0 and min(good_energy) > 0.75 * e0
    # A reset brings the failed run back: frame 0 of both, then the state. (First what is
    # on its way: the play loop may have reached the end by itself before the pause.)
    sock.send(type="speed", steps_per_frame=0)
    until(sock, "error")
    sock.send(type="reset")
    _, frames, others = until(sock, "state")
    assert [(t.variant, t.frame.step) for t in frames] == [(0, 0), (1, 0)] and not others


def test_playing_stops_at_the_end_and_when_every_run_failed(sock: Socket) -> None:
    scene = stiff_spring().model_copy(update={"duration": 1.0})  # 20 steps of 0.05
    start(sock, scene, [{"dt": 0.05}, {"dt": 0.025}])
    sock.send(type="rate", fps=240)
    sock.send(type="play")
    assert receive(sock)["playing"] is True
    state, frames, _ = until(sock, "state")
    assert state == {"type": "state", "playing": False, "step": 20}
    last = {t.variant: t.frame.step for t in frames}
    assert last == {0: 20, 1: 40}
    # Every run failing stops the play loop where they stand.
    sock.send(type="compare_end")
    until(sock, "state")
    boom = stiff_spring()
    start(sock, boom, [{"integrator": "explicit-euler"}, {"integrator": "explicit-euler",
                                                          "dt": 0.1}])
    sock.send(type="speed", steps_per_frame=50)
    sock.send(type="play")
    assert receive(sock)["playing"] is True
    state, _, others = until(sock, "state")
    assert state["playing"] is False and state["step"] < boom.num_steps
    assert sorted(m["variant"] for m in others if m["type"] == "variant_failed") == [0, 1]


def test_ending_the_comparison_gives_back_the_single_run_where_it_was(sock: Socket) -> None:
    spring = load_demo("spring")
    sock.load(scene_to_dict(spring))
    sock.send(type="step", count=3)
    for _ in range(3):
        sock.frame()
    sock.send(type="compare", variants=[{}, {"integrator": "implicit-euler"}])
    until(sock, "state")
    sock.send(type="step", count=4)
    for _ in range(8):
        assert isinstance(receive(sock), Tagged)
    sock.send(type="compare_end")
    ended = receive(sock)
    assert ended["type"] == "compare_ended" and "single run" in ended["reason"]
    assert receive(sock) == {"type": "state", "playing": False, "step": 3}
    sim = Simulation(spring)
    for _ in range(4):
        sim.step()
    sock.send(type="step")
    assert_is(sock.frame(), sim)  # untagged, from step 3 on


def test_a_new_scene_ends_the_comparison(sock: Socket) -> None:
    start(sock, load_demo("spring"), [{}, {"dt": 0.02}])
    sock.send(type="load", scene=scene_to_dict(load_demo("orbit")))
    ended = receive(sock)
    assert ended == {"type": "compare_ended", "reason": "the scene changed"}
    assert receive(sock)["type"] == "loaded"


@pytest.mark.parametrize("variants, words", [
    ([{}, {"integrator": "leapfrog"}], ["run 2 (leapfrog, dt=0.01)", "leapfrog"]),
    ([{"dt": 1.0}, {"dt": 1e-4}], ["1000 times"]),
])
def test_variants_that_cannot_run_are_refused_and_the_single_run_stays(
        sock: Socket, variants: list[dict[str, Any]], words: list[str]) -> None:
    sock.load(scene_to_dict(load_demo("spring")))
    sock.send(type="compare", variants=variants)
    ended = receive(sock)
    assert ended["type"] == "compare_ended", ended
    for w in words:
        assert w in ended["reason"], ended["reason"]
    assert receive(sock) == {"type": "state", "playing": False, "step": 0}
    sock.send(type="step")
    assert sock.frame().step == 1  # the single run, untagged


@pytest.mark.parametrize("variants", [[{}], [{}] * 5, [{}, {"dt": 0}], [{}, {"dt": -1}]])
def test_malformed_compare_messages_get_an_error(sock: Socket, variants: list[Any]) -> None:
    sock.load(scene_to_dict(load_demo("spring")))
    sock.send(type="compare", variants=variants)
    m = receive(sock)
    assert m["type"] == "error" and "variants" in m["message"], m


def test_compare_without_a_scene_and_end_without_a_comparison(sock: Socket) -> None:
    sock.send(type="compare", variants=[{}, {}])
    assert "no scene" in receive(sock)["message"]
    sock.load(scene_to_dict(load_demo("spring")))
    sock.send(type="compare_end")
    assert receive(sock)["type"] == "compare_ended"
    assert receive(sock)["type"] == "state"


# --- with the user's code: each variant in a worker of its own -------------------------

CODE = '''
import fosssim


@fosssim.register_integrator("careful-euler")
def careful_euler(system, x, v, dt):
    global calls
    calls = calls + 1
    if calls > 12:
        raise RuntimeError("careful-euler gave up")
    F = system.force(x, v)
    v = v + dt * F / system.m
    return x + dt * v, v


calls = 0
'''


@pytest.fixture(scope="module")
def code_app(tmp_path_factory: pytest.TempPathFactory) -> FastAPI:
    ws = tmp_path_factory.mktemp("workspace")
    return create_app(ws, static_dir=ws / "no-static", limits=Limits(call_seconds=5.0),
                      spare_workers=1)


@pytest.fixture
def code_sock(code_app: FastAPI) -> Iterator[Socket]:
    with TestClient(code_app) as client, client.websocket_connect(P.WS_PATH) as ws:
        yield Socket(ws)


def test_variants_run_the_users_code_each_in_its_own_worker(code_sock: Socket) -> None:
    sock = code_sock
    sock.load(scene_to_dict(load_demo("orbit")))
    sock.send(type="code", source=CODE, id=1)
    answer, _, _ = until(sock, "code_loaded")
    assert answer["integrators"] == ["careful-euler"]
    assert receive(sock)["type"] == "loaded"  # the scene again, with the code
    assert isinstance(receive(sock), Frame)
    assert receive(sock)["type"] == "state"
    sock.send(type="compare", variants=[{"integrator": "careful-euler"},
                                        {"integrator": "symplectic-euler"}])
    _, f0, others = until(sock, "state")
    assert others[0]["type"] == "compare_loaded", others
    assert [t.variant for t in f0] == [0, 1]
    sock.send(type="step", count=20)
    sim = Simulation(load_demo("orbit"))
    failed = None
    careful = []
    for _ in range(200):
        m = receive(sock)
        if isinstance(m, dict):
            assert m["type"] == "variant_failed", m
            failed = m
            continue
        assert isinstance(m, Tagged)
        if m.variant == 0:
            careful.append(m.frame)
        else:
            sim.step()
            assert_is(m.frame, sim)  # the built-in, in a worker of its own, goes on
            if sim.step_index == 20:
                break
    if failed is None:  # told after the batch's frames
        failed, rest, _ = until(sock, "variant_failed")
        assert not rest
    assert failed["variant"] == 0
    assert "careful-euler gave up" in failed["message"]
    raise_line = next(k for k, line in enumerate(CODE.splitlines(), 1) if "gave up" in line)
    assert failed["problem"]["line"] == raise_line  # in the user's module
    # careful-euler is symplectic Euler written out: the same numbers while it ran.
    ref = Simulation(load_demo("orbit"))
    assert [f.step for f in careful] == list(range(1, 13))
    for f in careful:
        ref.step()
        np.testing.assert_allclose(f.xy, ref.x.astype(np.float32), rtol=1e-6)
