"""Stable fluids in the web app's session: loading, frames, stepping, painting, playing."""

from __future__ import annotations

from typing import Any

import numpy as np

from fosssim.kinds.fluids import DyeBlob, FluidScene, FluidSimulation
from fosssim.kinds.fluids.frames import FluidFrame, cell_velocities, decode_fluid_frame
from fosssim.server import protocol as P
from server.conftest import KindSocket, Socket


def fluid(**kw: Any) -> FluidScene:
    return FluidScene(**{"pattern": 3, "n": 32, "duration": 1.0, "visc": 1e-5, **kw})


class FluidSocket(KindSocket[FluidFrame]):
    loaded_type = "fluid_loaded"

    def __init__(self, sock: Socket):
        super().__init__(sock, decode_fluid_frame, FluidFrame)

    def load(self, scene: FluidScene) -> tuple[dict[str, Any], FluidFrame]:
        return self.load_scene(scene.model_dump(mode="json"))


def assert_is_state(frame: FluidFrame, sim: FluidSimulation) -> None:
    s = sim.state
    n = sim.model.n
    uc, vc = cell_velocities(s)
    assert frame.step == s.step and frame.t == sim.t
    assert frame.kinetic == sim.kinetic_energy()
    np.testing.assert_array_equal(frame.dye, s.d[1:n + 1, 1:n + 1].astype(np.float32))
    np.testing.assert_array_equal(frame.u, uc.astype(np.float32))
    np.testing.assert_array_equal(frame.v, vc.astype(np.float32))
    np.testing.assert_array_equal(frame.pressure, s.pressure[1:n + 1, 1:n + 1].astype(np.float32))


def test_a_fluid_scene_loads_and_steps_as_the_library(sock: Socket) -> None:
    fs = FluidSocket(sock)
    scene = fluid(dye=[DyeBlob(x=0.5, y=0.5, radius=0.2)])
    loaded, f0 = fs.load(scene)
    assert loaded["n"] == 32 and loaded["dt"] == 0.01 and loaded["num_steps"] == 100
    assert FluidScene.model_validate(loaded["scene"]) == scene
    sim = FluidSimulation(scene)
    assert_is_state(f0, sim)
    fs.send(type="step", count=3)
    for _ in range(3):
        sim.step()
        assert_is_state(fs.frame(), sim)


def test_painting_adds_dye_that_the_flow_carries(sock: Socket) -> None:
    fs = FluidSocket(sock)
    fs.load(fluid(pattern=0))
    fs.send(type="paint", x=0.5, y=0.5, radius=0.1, dye=1.0, du=0.0, dv=5.0)
    painted = fs.frame()  # paused: the paint is shown at once
    assert painted.step == 0 and painted.dye.max() > 0.5 and painted.v.max() > 0
    rows = np.arange(32)[:, None]
    centre0 = (painted.dye * rows).sum() / painted.dye.sum()
    fs.send(type="step", count=20)
    last = [fs.frame() for _ in range(20)][-1]
    assert (last.dye * rows).sum() / last.dye.sum() > centre0 + 0.5  # pushed down, dye followed


def test_play_runs_and_paint_while_playing_sends_no_extra_frame(sock: Socket) -> None:
    fs = FluidSocket(sock)
    fs.load(fluid(duration=0.05))
    fs.send(type="play")
    assert fs.json() == {"type": "state", "playing": True, "step": 0}
    fs.send(type="paint", x=0.2, y=0.2, dye=1.0)
    frames = []
    while True:
        m = fs.receive()
        if isinstance(m, dict):
            assert m == {"type": "state", "playing": False, "step": 5}
            break
        frames.append(m)
    assert [f.step for f in frames] == [1, 2, 3, 4, 5]
    assert frames[-1].dye.max() > 0


def test_paint_and_derivatives_are_refused_where_they_do_not_apply(sock: Socket) -> None:
    from fosssim.demos import load_demo
    from fosssim.io.json import scene_to_dict
    sock.load(scene_to_dict(load_demo("spring")))
    sock.send(type="paint", x=0.5, y=0.5)
    assert "paint is for stable-fluids scenes" in sock.json()["message"]
    fs = FluidSocket(sock)
    fs.load(fluid())
    fs.send(type="check_derivatives")
    assert "stable-fluids scene" in fs.json()["message"]
    fs.send(type="paint", x=2.0, y=0.5)
    assert fs.json()["type"] == "error"  # outside the box: the message is not understood


def test_bad_fluid_scenes_come_back_as_problems(sock: Socket) -> None:
    sock.send(type="load", scene={"simtype": "stable-fluids", "visc": -1.0})
    msg = sock.json()
    assert msg["type"] == "problems"
    assert msg["problems"][0]["kind"] == "viscosity"


def test_the_frame_layout_is_the_protocols() -> None:
    sim = FluidSimulation(fluid(n=8))
    from fosssim.kinds.fluids.frames import encode_fluid_frame
    data = encode_fluid_frame(sim.state, 0.01, 0.0)
    assert len(data) == P.FRAME_HEADER_BYTES + 4 * len(P.FLUID_LAYERS) * 8 * 8
    assert int.from_bytes(data[:4], "little") == P.FRAME_KIND_FLUID
