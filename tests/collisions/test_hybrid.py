"""Hybrid collisions: impulse passes, rigid impact zones, no pass-through."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from collision_scenes import gas, line
from fosssim.collisions.hybrid import grow_zones, rigid_zone_motion
from fosssim.collisions.narrowphase import Shapes
from fosssim.impulse import PE, PH, PP
from fosssim.simulation import Simulation
from fosssim.system import System


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-300.0, 300.0), min_size=3, max_size=7),
       st.sampled_from([0, 1, 3]))
def test_a_crowded_line_never_passes_through(vs: list[float], maxiters: int) -> None:
    n = len(vs)
    xs = list(np.linspace(-4.0, 4.0, n))
    sim = Simulation(line(xs, vs, "hybrid", radius=0.2, maxiters=maxiters, k=0.0))
    for _ in range(15):
        assert sim.step() == []  # the original's hybrid handler records no impulses
        X = sim.x.reshape(-1, 2)[:, 0]
        assert np.all(np.diff(X) > 0), X
        assert np.all(np.abs(X) < 5.0)
        assert np.isfinite(sim.v).all()


def test_zones_merge_through_shared_particles() -> None:
    s = Shapes(System(gas(6, 0, "hybrid", edges=0)))
    hit = (0.5, (1.0, 0.0))
    zones = grow_zones(s, [], [(PP, 0, 1, hit), (PP, 4, 5, hit), (PP, 1, 2, hit),
                               (PH, 5, 0, hit)])
    assert sorted((sorted(v), h) for v, h in zones) == [([0, 1, 2], False), ([4, 5], True)]
    zones = grow_zones(s, zones, [(PP, 2, 4, hit)])
    assert [(sorted(v), h) for v, h in zones] == [([0, 1, 2, 4, 5], True)]
    assert PE not in (PP, PH)


def test_a_zone_moves_rigidly_and_keeps_momentum() -> None:
    system = System(gas(4, 1, "hybrid", walls=False))
    s = Shapes(system)
    rng = np.random.default_rng(0)
    qs = rng.normal(size=(4, 2))
    qe = qs + rng.normal(size=(4, 2)) * 0.1
    v = np.zeros((4, 2))
    zone = (frozenset({0, 1, 2}), False)
    moved = qe.copy()
    rigid_zone_motion(s, qs, zone, 0.01, moved, v)
    d0 = np.linalg.norm(qs[:3, None] - qs[None, :3], axis=2)
    d1 = np.linalg.norm(moved[:3, None] - moved[None, :3], axis=2)
    assert np.allclose(d0, d1, atol=1e-12)  # distances inside the zone kept
    m = s.mass[:3, None]
    assert np.allclose((m * (moved[:3] - qs[:3])).sum(0), (m * (qe[:3] - qs[:3])).sum(0))
    assert np.array_equal(moved[3], qe[3])  # outside the zone: untouched
    assert np.allclose(v[:3], (moved[:3] - qs[:3]) / 0.01)
    # touching a halfplane: back to the start, at rest
    rigid_zone_motion(s, qs, (frozenset({0, 1}), True), 0.01, moved, v)
    assert np.array_equal(moved[:2], qs[:2]) and not v[:2].any()


def test_contest_gives_the_same_run_as_allpairs() -> None:
    runs = [list(Simulation(gas(60, 7, "hybrid", edges=6, detection=d, speed=4.0,
                                gravity=True, maxiters=2)).frames(20))
            for d in ("allpairs", "contest")]
    for a, b in zip(*runs):
        assert np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
