"""Physics of contacts on scenes of our own: momentum kept by collisions of free bodies,
kinetic energy kept by the generalized reflections and never gained by lcp or
velocity-projection, no contact left approaching, nothing passes through the slab."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.kinds.rigid import ContactResponseError, RigidSimulation, contact_matrix
from rigid_scenes import box_on_slab, resting_box, two_free_bodies

RESPONSES = ["lcp", "velocity-projection", "gr-lcp", "gr-velocity-projection"]


def _kinetic(sim: RigidSimulation) -> float:
    e = sim.energies()
    return e["translational"] + e["rotational"]


@pytest.mark.parametrize("response", RESPONSES)
def test_two_free_bodies_keep_linear_and_angular_momentum(response: str) -> None:
    sim = RigidSimulation(two_free_bodies(response))
    P0, L0 = sim.momentum()
    hits = 0
    for _ in sim.states():
        hits += len(sim.contacts)
        P, L = sim.momentum()
        assert np.allclose(P, P0, atol=1e-10) and L == pytest.approx(L0, abs=1e-10)
    assert hits > 0, "the bodies never met"
    # and the collision did change each body's motion
    assert not np.allclose(sim.state.V, sim.model.V0, atol=1e-3)


@pytest.mark.parametrize("response", RESPONSES)
def test_kinetic_energy_is_kept_by_reflections_and_never_gained_otherwise(response: str) -> None:
    sim = RigidSimulation(two_free_bodies(response))
    kinetic = [_kinetic(sim) for _ in sim.states()]
    k0 = kinetic[0]
    if response.startswith("gr-"):
        assert max(abs(k - k0) for k in kinetic) < 1e-9 * k0
    else:
        assert all(b <= a + 1e-12 for a, b in zip(kinetic, kinetic[1:]))
        assert kinetic[-1] < 0.99 * k0, "an inelastic collision loses energy"


@pytest.mark.parametrize("response", RESPONSES)
def test_a_box_thrown_at_a_slab_without_gravity(response: str) -> None:
    sim = RigidSimulation(box_on_slab(response, gravity=0.0, vy=-3.0, duration=0.5))
    kinetic = [_kinetic(sim) for _ in sim.states()]
    if response.startswith("gr-"):
        assert max(abs(k - kinetic[0]) for k in kinetic) < 1e-9 * kinetic[0]
        assert sim.state.V[0, 1] > 0, "an elastic box bounces back up"
    else:
        assert all(b <= a + 1e-12 for a, b in zip(kinetic, kinetic[1:]))
        assert kinetic[-1] < kinetic[0]


@pytest.mark.parametrize("response", RESPONSES)
def test_a_falling_box_never_enters_the_slab_and_leaves_no_contact_approaching(
        response: str) -> None:
    sim = RigidSimulation(box_on_slab(response))
    total = [sum(sim.energies().values())]
    contacts = 0
    for _ in sim.states():
        lowest = sim.world_vertices()[0][:, 1].min()
        assert lowest > 0.0, f"step {sim.step_index}: the box is inside the slab"
        if len(sim.contacts):
            contacts += 1
            g = contact_matrix(sim.contacts, sim.model.n).T @ sim.state.qdot()
            # lcp zeroes every approach; the projection leaves round-off; reflections separate
            floor = -1e-12 if response != "lcp" else -1e-13
            assert g.min() >= floor, f"step {sim.step_index}: a contact approaches at {g.min()}"
        total.append(sum(sim.energies().values()))
    # an inelastic box comes to rest on the slab, touching it step after step; an elastic one
    # bounces off
    assert contacts > (5 if not response.startswith("gr-") else 0)
    if not response.startswith("gr-"):
        assert all(b <= a + 1e-9 for a, b in zip(total[1:], total[2:])), "energy was gained"


def test_velocity_projection_and_lcp_give_the_same_run_on_a_single_contact_pair() -> None:
    a, b = RigidSimulation(two_free_bodies("lcp")), RigidSimulation(two_free_bodies(
        "velocity-projection"))
    for sa, sb in zip(a.states(), b.states()):
        assert np.allclose(sa.V, sb.V, atol=1e-9) and np.allclose(sa.omega, sb.omega, atol=1e-9)


def test_gr_velocity_projection_stops_with_an_error_where_the_original_loops() -> None:
    sim = RigidSimulation(resting_box("gr-velocity-projection", vy=-3e-14))
    with pytest.raises(ContactResponseError, match="still approach after 1000 passes"):
        sim.step()
    # gr-lcp reflects the same slow approach
    sim = RigidSimulation(resting_box("gr-lcp", vy=-3e-14))
    sim.step()
    assert sim.state.V[0, 1] == pytest.approx(3e-14, rel=1e-6)


@pytest.mark.parametrize("response", RESPONSES)
def test_a_fixed_body_pushes_with_the_velocity_of_its_file(response: str) -> None:
    # the slab never moves, but its file velocity (1 m/s up) is what the contacts see
    scene = resting_box(response, vy=0.0)
    scene.bodies[1].vy = 1.0
    sim = RigidSimulation(scene)
    sim.step()
    assert len(sim.contacts) == 2
    expected = 1.0 if not response.startswith("gr-") else 2.0   # inelastic: carried; elastic: bounced
    assert sim.state.V[0, 1] == pytest.approx(expected, abs=1e-9)
    assert np.array_equal(sim.state.X[1], sim.model.X0[1]) and sim.state.V[1, 1] == 1.0
