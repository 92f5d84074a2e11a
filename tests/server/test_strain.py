"""Strain of constant strain triangles in the `loaded` message and in every frame."""

from __future__ import annotations

import numpy as np

from fosssim import mesh
from fosssim.demos import load_demo
from fosssim.forces.elastic_cst import triangle_strain
from fosssim.io.json import scene_to_dict
from fosssim.simulation import Simulation
from server.conftest import Socket


def _sheet() -> mesh.Scene:
    return mesh.rectangle((2.0, 1.0), (6, 3), fixed="left")


def test_loaded_names_the_triangles_and_frames_carry_their_strain(sock: Socket) -> None:
    scene = _sheet()
    sim = Simulation(scene)
    tris, strain0 = triangle_strain(sim.system, sim.x)
    loaded, f0 = sock.load(scene_to_dict(scene))
    assert loaded["triangles"] == tris.tolist() and len(tris) == 36
    np.testing.assert_array_equal(f0.strain, strain0.astype(np.float32))
    sock.send(type="step", count=20)
    for _ in range(20):
        sim.step()
        frame = sock.frame()
        assert frame.step == sim.step_index
        np.testing.assert_array_equal(frame.strain, triangle_strain(sim.system, sim.x)[1]
                                      .astype(np.float32))
    # The sheet sags under gravity: it is no longer at rest, stretched somewhere
    # and compressed somewhere (a cantilever bends).
    assert frame.strain.max() > 1e-3 and frame.strain.min() < -1e-3


def test_the_elastic_sheet_demo_has_strain(sock: Socket) -> None:
    loaded, f0 = sock.load(scene_to_dict(load_demo("elastic-sheet")))
    assert len(loaded["triangles"]) > 0
    assert f0.strain.shape == (len(loaded["triangles"]),)
    np.testing.assert_allclose(f0.strain, 0.0, atol=1e-6)  # frame 0 is the rest shape


def test_scenes_without_triangles_send_no_strain(sock: Socket) -> None:
    loaded, f0 = sock.load(scene_to_dict(load_demo("spring")))
    assert loaded["triangles"] == [] and f0.strain.size == 0
