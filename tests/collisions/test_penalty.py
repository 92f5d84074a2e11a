"""The penalty force: energy and gradient agree, forces balance, it joins the force loop."""

from __future__ import annotations

import numpy as np

from collision_scenes import gas
from fosssim.collisions import forces_for, handler_for
from fosssim.collisions.penalty import PenaltyForce
from fosssim.system import System


def test_gradient_is_the_derivative_of_the_energy() -> None:
    system = System(gas(40, 3, "penalty", edges=8, radius=0.15, k=50.0, thickness=0.05))
    (f,) = [f for f in system.forces if isinstance(f, PenaltyForce)]
    x, v = system.x0, system.v0
    g = np.zeros_like(x)
    f.add_gradient(x, v, g)
    assert np.abs(g).max() > 1.0  # there are contacts
    h = 1e-6
    for k in np.flatnonzero(np.abs(g) > 0)[:30]:
        e = np.zeros_like(x)
        e[k] = h
        fd = (f.energy(x + e, v) - f.energy(x - e, v)) / (2 * h)
        assert abs(fd - g[k]) < 1e-5 * (1 + abs(g[k]))


def test_forces_balance_without_halfplanes() -> None:
    system = System(gas(60, 4, "penalty", edges=10, radius=0.15, walls=False))
    g = np.zeros(2 * system.n)
    system.forces[-1].add_gradient(system.x0, system.v0, g)
    assert np.abs(g).max() > 0.1
    assert np.allclose(g.reshape(-1, 2).sum(axis=0), 0.0, atol=1e-12)


def test_penalty_joins_the_force_loop_last() -> None:
    system = System(gas(5, 0, "penalty", gravity=True))
    assert isinstance(system.forces[-1], PenaltyForce) and system.forces[-1].order == 6
    assert handler_for(system) is None
    hybrid = System(gas(5, 0, "hybrid"))
    (p,) = forces_for(hybrid)
    assert isinstance(p, PenaltyForce) and (p.k, p.h) == (10.0, 0.1)
    assert forces_for(System(gas(5, 0, "simple"))) == []


def test_contest_gives_the_same_force_as_allpairs() -> None:
    grads = []
    for detection in ("allpairs", "contest"):
        system = System(gas(300, 8, "penalty", edges=30, radius=0.06, detection=detection,
                            k=1000.0, thickness=0.02))
        g = np.zeros(2 * system.n)
        system.forces[-1].add_gradient(system.x0, system.v0, g)
        grads.append(g)
    assert np.abs(grads[0]).max() > 1.0
    assert np.array_equal(grads[0], grads[1])  # same pairs, added in the same order
