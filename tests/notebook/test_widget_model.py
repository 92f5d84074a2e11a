"""The notebook player's Python side, without a browser: frames on request, what it draws,
how a blow-up ends the run, and the errors of bad scenes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("anywidget")

import fosssim
from fosssim.demos import load_demo
from fosssim.io import save_scene
from fosssim.notebook.widget import BATCH_FRAMES, MAX_FRAMES, drawing_of
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.simulation import Simulation


def test_frames_are_the_simulation_states() -> None:
    w = fosssim.widget("spring")
    scene = load_demo("spring")
    assert w.num_frames == scene.num_steps + 1 and w.steps_per_frame == 1
    msg, (pos, sc) = w.frames(0, 30)
    assert msg["from"] == 0 and msg["count"] == 30 and msg["n"] == 2
    xy = np.frombuffer(pos, dtype="<f4").reshape(30, 4)
    scal = np.frombuffer(sc, dtype="<f8").reshape(30, 3)
    ref = Simulation(scene).run(steps=29)
    np.testing.assert_array_equal(xy, ref.x.reshape(30, 4).astype(np.float32))
    np.testing.assert_array_equal(scal[:, 0], ref.t)
    np.testing.assert_array_equal(scal[:, 1], ref.kinetic)
    # an earlier range again is served from what was kept
    msg2, (pos2, _) = w.frames(10, 20)
    assert msg2["count"] == 10 and pos2 == xy[10:20].tobytes()


def test_requests_are_batched_and_long_runs_strided() -> None:
    w = fosssim.widget("spring")
    sent: list[tuple[dict, list[bytes]]] = []
    w.send = lambda msg, buffers=None: sent.append((msg, buffers))  # type: ignore[method-assign]
    w._on_message(w, {"type": "frames", "from": 0, "to": 10_000}, [])
    assert sent[0][0]["count"] == BATCH_FRAMES
    w._on_message(w, {"type": "nonsense"}, [])
    w._on_message(w, {"type": "frames", "from": "x"}, [])
    assert len(sent) == 1
    long = Scene(duration=100.0, integrator=Integrator(type="symplectic-euler", dt=0.001),
                 particles=[Particle(px=0, py=0)])
    lw = fosssim.widget(long)
    assert lw.steps_per_frame == 21 and lw.num_frames <= MAX_FRAMES


def test_a_blow_up_ends_the_run_with_its_reason() -> None:
    scene = Scene(duration=2000.0, integrator=Integrator(type="explicit-euler", dt=1.5),
                  particles=[Particle(px=0, py=0, fixed=True), Particle(px=1, py=0, vy=0.5)],
                  edges=[Edge(i=0, j=1)],
                  forces=[ForceSpec(type="springforce", edge=0, k=1.0, l0=0.0, b=0.0)])
    w = fosssim.widget(scene)
    msg, _ = w.frames(0, 2000)
    assert "infinite or NaN" in w.error and msg["num_frames"] == w.computed < 1335


def test_drawing_uses_the_scene_colours_and_view() -> None:
    d = drawing_of(load_demo("orbit"))
    assert d["n"] == len(d["radii"]) == len(d["colors"])
    assert all(c.startswith("#") and len(c) == 7 for c in d["colors"])
    vp = load_demo("spring").viewport
    assert drawing_of(load_demo("spring"))["view"] == {"cx": vp.cx, "cy": vp.cy, "half": vp.size}


def test_scenes_by_path_and_bad_scenes(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    save_scene(load_demo("spring"), path)
    assert fosssim.widget(path).title == "s.json"
    with pytest.raises(ValueError, match="neither a scene file nor a demo; the demos are: spring"):
        fosssim.widget("no-such-demo")
    with pytest.raises(TypeError, match="takes a Scene, a scene file's path or a demo's name"):
        fosssim.widget(42)  # type: ignore[arg-type]
