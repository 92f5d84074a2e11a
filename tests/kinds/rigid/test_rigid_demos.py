"""The rigid-body demos behave as their descriptions say: the stack comes to rest on the
slab, the pendulum of boxes keeps its energy, the windmill is turned by the wind."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.io.json import scene_from_dict, scene_to_dict
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.kinds.rigid import RigidSimulation, check_rigid_scene
from fosssim.kinds.rigid.demos import (RIGID_DEMOS, box_pendulum, box_stack, clockwise,
                                       load_rigid_demo, windmill)


def _area2(points: np.ndarray) -> float:
    x, y = points[:, 0], points[:, 1]
    return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.mark.parametrize("name", list(RIGID_DEMOS))
def test_every_demo_is_a_valid_clockwise_scene_that_survives_both_file_forms(name: str) -> None:
    scene = load_rigid_demo(name)
    assert check_rigid_scene(scene) == []
    assert scene.description
    for b in scene.bodies:
        pts = np.array([(scene.vertices[i].x, scene.vertices[i].y) for i in b.vertices])
        assert _area2(pts) < 0, f"{name}: a body runs counter-clockwise"
    assert parse_scene(scene_to_xml(scene), f"{name}.xml") == scene
    assert scene_from_dict(scene_to_dict(scene)) == scene


def test_clockwise_reverses_only_counter_clockwise_points() -> None:
    ccw = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    assert clockwise(ccw) == ccw[::-1]
    assert clockwise(ccw[::-1]) == ccw[::-1]
    with pytest.raises(KeyError, match="the demos are rigid-box-stack"):
        load_rigid_demo("nope")


def test_the_box_stack_settles_on_the_slab() -> None:
    scene = box_stack()
    sim = RigidSimulation(scene)
    e0 = sim.energies()["potential"]
    for _ in range(1500):  # 1.5 s: they land (within 0.5 s) and come to rest
        sim.step()
    e = sim.energies()
    kinetic = e["translational"] + e["rotational"]
    assert kinetic < 1e-6 * (e0 - e["potential"]), kinetic  # at rest, not bouncing
    ys = [sim.world_vertices()[b][:, 1] for b in range(4)]
    slab_top = ys[0].max()
    assert ys[1].min() > slab_top  # the bottom box above the slab, not through it
    for lower, upper in zip(ys[1:], ys[2:]):
        assert upper.min() > lower.max()  # each box above the one under it
        # ... and resting on it: the gap is within the two collision radii (0.05 m each)
        assert upper.min() - lower.max() < 0.1 + 1e-9
    assert ys[1].min() - slab_top < 0.2 + 1e-9
    assert np.abs(sim.state.theta[1:]).max() < 1e-6  # straight, no toppling


def test_the_box_pendulum_swings_and_keeps_its_energy() -> None:
    sim = RigidSimulation(box_pendulum())
    e = sim.energies()
    total0 = sum(e.values())
    totals = []
    for k in range(3000):  # 6 s
        sim.step()
        if k % 100 == 0:
            totals.append(sum(sim.energies().values()))
    # symplectic Euler: the energy oscillates within a band, it does not drift away
    assert np.max(np.abs(np.array(totals) - total0)) < 0.02 * abs(total0), (total0, totals)
    assert sim.energies()["translational"] > 1.0  # still swinging
    # the first box hangs from the anchor: its spring end never flies away
    assert np.linalg.norm(sim.state.X[0] - np.array([0.0, 3.0])) < 3.0


def test_the_windmill_is_turned_by_the_wind_and_not_without_it() -> None:
    scene = windmill()
    sim = RigidSimulation(scene)
    for _ in range(1000):  # 2 s
        sim.step()
    assert abs(sim.state.omega[1]) > 0.1 and abs(sim.state.theta[1]) > 0.1
    # the pin holds: the vane's centre stays at the hub
    assert np.linalg.norm(sim.state.X[1]) < 0.05
    calm = scene.model_copy(update={"winds": []})
    still = RigidSimulation(calm)
    for _ in range(1000):
        still.step()
    assert abs(still.state.omega[1]) < 1e-12


def test_fosssim_demo_lists_and_runs_the_rigid_demos(capsys: pytest.CaptureFixture[str],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    from fosssim.cli import main
    assert main(["demo", "--list"]) == 0
    listed = capsys.readouterr().out
    for name in RIGID_DEMOS:
        assert f"{name} {load_rigid_demo(name).description}" in " ".join(listed.split())
    # the first 100 steps of the windmill, run as the command runs the whole
    monkeypatch.setitem(RIGID_DEMOS, "rigid-windmill",
                        lambda: windmill().model_copy(update={"duration": 0.2}))
    assert main(["demo", "rigid-windmill"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("rigid-windmill") and "2 bodies" in out and "100 steps" in out
