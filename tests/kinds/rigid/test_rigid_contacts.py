"""Contacts: detection, the set's order and de-duplication, the N matrix; the LCP and QP
solvers against their optimality conditions and each other; the bounded reflections."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.kinds.rigid import (ContactResponseError, RigidBody, RigidScene, compile_model,
                                 contact_matrix, initial_state)
from fosssim.kinds.rigid.lcp import solve_lcp
from fosssim.kinds.rigid.qp import solve_qp, violation_tolerance
from fosssim.kinds.rigid.responses import (APPROACHING, generalized_reflection, lcp_response,
                                           velocity_projection)
from fosssim.kinds.rigid.state import RigidState
from fosssim.kinds.rigid.step import contacts_of
from rigid_scenes import box, polygon


def _scene(shapes: list[list[tuple[float, float]]], r: float = 0.1,
           fixed: tuple[int, ...] = ()) -> RigidScene:
    verts, bodies, k = [], [], 0
    for b, pts in enumerate(shapes):
        verts += polygon(pts)
        bodies.append(RigidBody(vertices=list(range(k, k + len(pts))), r=r, fixed=b in fixed))
        k += len(pts)
    return RigidScene(vertices=verts, bodies=bodies)


def test_a_corner_in_a_slab_is_one_contact_pointing_from_the_lower_body() -> None:
    # body 0: a slab with top at y = 0; body 1: a diamond whose lowest corner is 0.05 above it
    diamond = [(-0.2, 1.0), (0.3, 1.5), (0.8, 1.0), (0.3, 0.05)]
    model = compile_model(_scene([box(0, -0.5, 6, 1), diamond]))
    c = contacts_of(model, initial_state(model))
    assert len(c) == 1
    assert c.pairs.tolist() == [[0, 1]]
    assert np.allclose(c.normals, [[0.0, 1.0]])                  # from the slab (0) to the box (1)
    assert c.distances[0] == pytest.approx(0.05)
    assert np.allclose(c.positions, [[0.3, 0.0]])                # the point on the slab's edge
    assert np.allclose(c.r1 + model.X0[1], [[0.3, 0.05]])        # the vertex


def test_corner_to_corner_is_found_once() -> None:
    # two squares touching corner to corner (0.05 apart along the diagonal): the vertex
    # meets both edges of the other at their shared end, from both sides: one contact
    d = 0.05 / np.sqrt(2)
    model = compile_model(_scene([box(-0.5, -0.5, 1, 1), box(0.5 + d, 0.5 + d, 1, 1)]))
    c = contacts_of(model, initial_state(model))
    assert len(c) == 1
    assert np.allclose(c.normals, [[np.sqrt(0.5), np.sqrt(0.5)]])
    assert c.distances[0] == pytest.approx(0.05)


def test_contacts_are_in_the_sets_order() -> None:
    model = compile_model(_scene([box(0, 0, 1, 1), box(0, 0.95, 1, 0.8), box(1.02, 0, 1, 1)]))
    c = contacts_of(model, initial_state(model))
    assert len(c) >= 4
    keys = [tuple(c.pairs[k]) + tuple(c.r0[k]) + tuple(c.r1[k]) + tuple(c.normals[k])
            for k in range(len(c))]
    assert keys == sorted(keys)
    assert (c.pairs[:, 0] < c.pairs[:, 1]).all()


@pytest.mark.parametrize("seed", range(4))
def test_the_n_matrix_gives_the_normal_speed_at_each_contact(seed: int) -> None:
    rng = np.random.default_rng(seed)
    model = compile_model(_scene([box(0, 0, 1, 1), box(0.3, 1.05, 1, 1),
                                  [(1.05, 0.6), (1.8, 0.2), (1.05, -0.4)]], r=0.08))
    state = initial_state(model)
    state = RigidState(state.X, rng.normal(0, 0.02, 3), rng.normal(0, 1, (3, 2)),
                       rng.normal(0, 1, 3))
    c = contacts_of(model, state)
    assert len(c) > 0
    N = contact_matrix(c, 3)
    g = N.T @ state.qdot()

    def point_velocity(b: int, r: np.ndarray) -> np.ndarray:
        return state.V[b] + state.omega[b] * np.array([-r[1], r[0]])

    for k in range(len(c)):
        i0, i1 = c.pairs[k]
        rel = point_velocity(i1, c.r1[k]) - point_velocity(i0, c.r0[k])
        assert g[k] == pytest.approx(float(rel @ c.normals[k]), abs=1e-12)


def _random_contacts(rng: np.random.Generator, bodies: int, k: int,
                     fixed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    N = np.zeros((3 * bodies, k))
    for col in range(k):
        i0, i1 = sorted(rng.choice(bodies, 2, replace=False))
        n = rng.normal(size=2)
        n /= np.linalg.norm(n)
        r0, r1 = rng.normal(size=2), rng.normal(size=2)
        N[3 * i0:3 * i0 + 2, col] = -n
        N[3 * i0 + 2, col] = -(r0[0] * n[1] - r0[1] * n[0])
        N[3 * i1:3 * i1 + 2, col] = n
        N[3 * i1 + 2, col] = r1[0] * n[1] - r1[1] * n[0]
    mass = np.repeat(rng.uniform(0.5, 3, bodies), 3)
    mass[2::3] = rng.uniform(0.2, 2, bodies)
    free = np.ones(bodies, dtype=bool)
    free[:fixed] = False
    return N, mass, np.repeat(free, 3), rng.normal(0, 2, 3 * bodies)


@pytest.mark.parametrize("seed", range(12))
def test_lcp_meets_its_conditions(seed: int) -> None:
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(rng.integers(2, 7), rng.integers(2, 9)))
    A = B.T @ B                                        # PSD, often singular
    b = B.T @ rng.normal(size=B.shape[0])              # as b = Nᵀ q̇: the LCP has a solution
    lam = solve_lcp(A, b)
    w = A @ lam + b
    assert (lam >= 0).all() and (w >= -1e-9).all()
    assert abs(float(w @ lam)) < 1e-9


@pytest.mark.parametrize("seed", range(12))
def test_qp_meets_its_optimality_conditions(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 7)), int(rng.integers(1, 10))
    B = rng.normal(size=(n, n))
    G = B @ B.T + n * np.eye(n)
    g0, CI, ci0 = rng.normal(size=n), rng.normal(size=(n, m)), rng.normal(size=m)
    x = solve_qp(G, g0, CI, ci0)
    s = CI.T @ x + ci0
    assert (s >= -1e-9).all()
    # KKT: G x + g0 = CI u with u >= 0 on the active constraints only
    active = s < 1e-9
    u, *_ = np.linalg.lstsq(CI[:, active], G @ x + g0, rcond=None)
    assert np.allclose(CI[:, active] @ u, G @ x + g0, atol=1e-8)
    assert (u >= -1e-8).all()


@pytest.mark.parametrize("seed", range(10))
def test_lcp_and_velocity_projection_agree(seed: int) -> None:
    # the inelastic LCP's velocity is the kinetic-metric projection onto N'v >= 0
    rng = np.random.default_rng(seed)
    N, mass, free3, qdot = _random_contacts(rng, int(rng.integers(2, 5)), int(rng.integers(1, 8)),
                                            fixed=int(rng.integers(0, 2)))
    a = lcp_response(N, mass, free3, qdot)
    b = velocity_projection(N, mass, free3, qdot)
    assert np.allclose(a, b, atol=1e-9)
    assert (N.T @ a >= -1e-9).all()
    assert np.array_equal(a[~free3], qdot[~free3])


def test_velocity_projection_leaves_approaches_below_its_tolerance_where_lcp_zeroes_them() -> None:
    N = np.array([[0.0], [1.0], [0.0]])                 # one free body on a fixed ground
    mass = np.array([2.0, 2.0, 0.5])
    free3 = np.ones(3, dtype=bool)
    tol = violation_tolerance(np.diag(mass), 1)
    assert 1e-14 < tol < 1e-11
    slow = np.array([0.3, -tol / 2, 0.1])
    assert velocity_projection(N, mass, free3, slow)[1] == pytest.approx(-tol / 2, rel=1e-6)
    assert lcp_response(N, mass, free3, slow)[1] == pytest.approx(0.0, abs=1e-18)
    fast = np.array([0.3, -3 * tol, 0.1])
    assert velocity_projection(N, mass, free3, fast)[1] == pytest.approx(0.0, abs=1e-15)


def test_a_reflection_that_cannot_end_is_stopped_with_a_clear_error() -> None:
    N = np.array([[0.0], [1.0], [0.0]])
    mass = np.array([2.0, 2.0, 0.5])
    free3 = np.ones(3, dtype=bool)
    stuck = np.array([0.0, 3 * APPROACHING, 0.0])        # -3e-14: approaching, below tolerance
    with pytest.raises(ContactResponseError) as info:
        generalized_reflection(velocity_projection, "gr-velocity-projection", N, mass, free3,
                               stuck, max_passes=50)
    text = str(info.value)
    assert "still approach after 50 passes" in text and "gr-lcp zeroes them" in text
    # gr-lcp reflects it: the speed is reversed
    out = generalized_reflection(lcp_response, "gr-lcp", N, mass, free3, stuck)
    assert out[1] == pytest.approx(-3 * APPROACHING)


def test_an_elastic_reflection_reverses_the_normal_speed() -> None:
    N = np.array([[0.0], [1.0], [0.0]])
    mass = np.array([2.0, 2.0, 0.5])
    free3 = np.ones(3, dtype=bool)
    q = np.array([0.3, -1.5, 0.2])
    for inelastic in (lcp_response, velocity_projection):
        out = generalized_reflection(inelastic, "gr", N, mass, free3, q)
        assert np.allclose(out, [0.3, 1.5, 0.2])


@pytest.mark.parametrize("seed", range(6))
def test_the_cull_of_far_pairs_changes_nothing(seed: int) -> None:
    from fosssim.kinds.rigid.contacts import detect_contacts
    rng = np.random.default_rng(seed)
    shapes = [box(float(x), float(y), float(w), float(h)) for x, y, w, h in
              zip(rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 8), rng.uniform(0.3, 1.5, 8),
                  rng.uniform(0.3, 1.5, 8))]
    model = compile_model(_scene(shapes, r=0.1))
    theta = rng.normal(0, 1, 8)
    args = (model.X0, theta, model.body_vertices, model.offsets, model.owner, model.following,
            model.r)
    a, b = detect_contacts(*args), detect_contacts(*args, cull=False)
    assert len(a) > 0 and len(a) == len(b)
    for f in ("pairs", "normals", "r0", "r1", "positions", "distances"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
