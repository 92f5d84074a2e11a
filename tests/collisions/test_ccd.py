"""Continuous-time collisions: no tunnelling, momentum, energy, contact times."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from collision_scenes import gas, line
from fosssim.collisions.ccd import pe_polynomials
from fosssim.collisions.polynomial import evaluate
from fosssim.impulse import PE, PH
from fosssim.scene import Collision, Edge, Integrator, Particle, Scene
from fosssim.simulation import Simulation


@settings(max_examples=40, deadline=None)
@given(st.floats(-4.0, -0.5), st.floats(0.5, 4.0), st.floats(20.0, 400.0),
       st.floats(-400.0, -20.0))
def test_two_fast_discs_never_pass_through_each_other(x1: float, x2: float, v1: float,
                                                      v2: float) -> None:
    # each moves up to 4 units a step, 40 times its radius. (Walls far away: the single
    # pass of continuous-time handling answers a particle's pair contacts before its wall
    # contacts, so a particle squeezed between a wall and another particle within one step
    # can be pushed back through the particle it already answered, as in the original;
    # hybrid handling repeats its passes for that, see test_hybrid.)
    sim = Simulation(line([x1, x2], [v1, v2], "continuous-time", wall=1e3))
    for _ in range(20):
        sim.step()
        X = sim.x.reshape(-1, 2)[:, 0]
        assert X[0] < X[1]


@settings(max_examples=40, deadline=None)
@given(st.floats(-4.0, 4.0), st.floats(-400.0, 400.0))
def test_a_fast_disc_stays_between_two_walls(x: float, v: float) -> None:
    sim = Simulation(line([x], [v], "continuous-time"))
    for _ in range(20):
        sim.step()
        assert -5.0 + 0.05 - 1e-12 <= sim.x[0] <= 5.0 - 0.05 + 1e-12


def test_a_fast_particle_bounces_off_a_thin_edge() -> None:
    def scene(ctype: str) -> Scene:
        return Scene(duration=1, integrator=Integrator(type="explicit-euler", dt=0.01),
                     particles=[Particle(py=1.0, vy=-150.0, radius=0.01),
                                Particle(px=-1, py=0), Particle(px=1, py=0)],
                     edges=[Edge(i=1, j=2, radius=0.01)], collision=Collision(type=ctype))
    simple, ccd = Simulation(scene("simple")), Simulation(scene("continuous-time"))
    simple.step()
    assert simple.x[1] < -0.4  # tunnelled: simple collisions only see the end of the step
    imps = ccd.step()
    assert [i.key for i in imps] == [(PE, 0, 0)]
    # contact when the gap of 1 - 0.02 is closed by the step's 1.5: t = 0.98 / 1.5
    assert abs(imps[0].time - 0.98 / 1.5) < 1e-12
    assert np.allclose(imps[0].n, (0.0, -0.02))
    assert ccd.x[1] > 0  # and it is above the edge, moving up


@pytest.mark.parametrize("detection", ["allpairs", "contest"])
def test_momentum_conserved_with_cor_one(detection: str) -> None:
    sim = Simulation(gas(120, 4, "continuous-time", walls=False, radius=0.08, speed=6.0,
                         detection=detection))
    p0 = sim.momentum()
    hits = sum(len(sim.step()) for _ in range(25))
    assert hits > 20
    assert np.allclose(sim.momentum(), p0, rtol=0, atol=1e-11)


@pytest.mark.parametrize("cor", [0.0, 0.5, 1.0])
def test_energy_never_gained(cor: float) -> None:
    # no forces: the displacement velocity the impulses use is the state's velocity
    sim = Simulation(gas(80, 5, "continuous-time", cor=cor, radius=0.1, speed=5.0,
                         integrator="explicit-euler"))
    hits = 0
    for _ in range(25):
        e0 = sim.kinetic_energy()
        imps = sim.step()
        hits += len(imps)
        assert sim.kinetic_energy() <= e0 * (1 + 1e-12)
    assert hits > 10
    assert all(0.0 <= i.time <= 1.0 for i in imps)


def test_contest_gives_the_same_run_as_allpairs() -> None:
    runs = [list(Simulation(gas(100, 6, "continuous-time", edges=10, detection=d, cor=0.7,
                                speed=4.0, gravity=True)).frames(25))
            for d in ("allpairs", "contest")]
    for a, b in zip(*runs):
        assert np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
        assert [(i.key, i.n, i.time) for i in a.impulses] == \
            [(i.key, i.n, i.time) for i in b.impulses]
    assert {i.type for f in runs[0] for i in f.impulses} >= {PE, PH}


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_particle_edge_polynomials_are_the_geometry(seed: int) -> None:
    """The polynomials' signs are those of overlap, inside-edge and approach at any t."""
    rng = np.random.default_rng(seed)
    x1, x2, x3, d1, d2, d3 = (tuple(rng.normal(size=2)) for _ in range(6))
    r = float(rng.uniform(0.1, 2.0))
    overlap, inside_a, inside_b, approach = pe_polynomials(x1, x2, x3, d1, d2, d3, r)
    for t in np.linspace(0, 1, 7):
        p1, p2, p3 = (np.add(x, np.multiply(t, d)) for x, d in ((x1, d1), (x2, d2), (x3, d3)))
        e = p3 - p2
        alpha = np.dot(p1 - p2, e) / np.dot(e, e)
        n = p2 + alpha * e - p1
        ve = np.add(d2, alpha * np.subtract(d3, d2))
        G = np.dot(e, e)
        checks = [(overlap, (r * r - np.dot(n, n)) * G),
                  (inside_a, alpha * G), (inside_b, (1 - alpha) * G),
                  (approach, np.dot(np.subtract(d1, ve), n) * G * G)]
        for poly, value in checks:
            assert abs(evaluate(poly, t) - value) < 1e-9 * (1 + abs(value)) * 10
