"""Simple collisions: impulse physics, fixed particles, and independence of the broad phase."""

from __future__ import annotations

import numpy as np
import pytest

from collision_scenes import gas
from fosssim.impulse import PE, PP
from fosssim.scene import Collision, Edge, Integrator, Particle, Scene
from fosssim.simulation import Simulation


@pytest.mark.parametrize("cor", [0.0, 0.4, 1.0])
def test_momentum_kept_and_energy_never_gained(cor: float) -> None:
    sim = Simulation(gas(150, 1, "simple", cor=cor, walls=False, radius=0.08))
    hits = 0
    for _ in range(30):
        p0, e0 = sim.momentum(), sim.kinetic_energy()
        hits += len(sim.step())
        assert np.allclose(sim.momentum(), p0, rtol=0, atol=1e-12)
        assert sim.kinetic_energy() <= e0 * (1 + 1e-12)
    assert hits > 20


def test_head_on_equal_masses_swap_velocities_or_stick() -> None:
    for cor, expect in ((1.0, (-1.0, 1.0)), (0.0, (0.0, 0.0))):
        s = Scene(duration=1, integrator=Integrator(type="explicit-euler", dt=0.01),
                  particles=[Particle(px=-0.09, vx=1.0), Particle(px=0.09, vx=-1.0)],
                  collision=Collision(type="simple", COR=cor))
        sim = Simulation(s)
        imps = sim.step()
        assert [i.key for i in imps] == [(PP, 0, 1)] and imps[0].time == 0.0
        assert np.allclose(sim.v[[0, 2]], expect, atol=1e-15)
        assert np.allclose(imps[0].n, sim.x[2:4] - sim.x[0:2])


def test_fixed_bodies_are_infinitely_heavy() -> None:
    # a particle falls on an edge whose ends are both fixed: it bounces, the edge stays
    s = Scene(duration=1, integrator=Integrator(type="explicit-euler", dt=0.01),
              particles=[Particle(px=0.0, py=0.1, vy=-1.0), Particle(px=-1, fixed=True),
                         Particle(px=1, fixed=True)],
              edges=[Edge(i=1, j=2)], collision=Collision(type="simple"))
    sim = Simulation(s)
    imps = sim.step()
    assert [i.key for i in imps] == [(PE, 0, 0)]
    assert np.isfinite(sim.v).all()
    assert np.allclose(sim.v, [0, 1, 0, 0, 0, 0])


def test_contest_gives_the_same_run_as_allpairs() -> None:
    runs = []
    for detection in ("allpairs", "contest"):
        sim = Simulation(gas(200, 2, "simple", edges=20, detection=detection, cor=0.5,
                             gravity=True))
        frames = list(sim.frames(40))
        runs.append(frames)
    for a, b in zip(*runs):
        assert np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
        assert [i.key for i in a.impulses] == [i.key for i in b.impulses]
    assert sum(len(f.impulses) for f in runs[0]) > 10
