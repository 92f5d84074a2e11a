"""Physics of the fluid step: projection, rest, advection, diffusion, dye."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.kinds.fluids import (DyeBlob, FluidScene, FluidSimulation, FluidSource,
                                  compile_model, initial_state, kernels, project, step)
from fosssim.kinds.fluids.advection import advect_u, advect_v
from fosssim.kinds.fluids.state import from_fields
from fosssim.kinds.fluids.step import divergence

SWEEPS = kernels()


def _max_div(u: np.ndarray, v: np.ndarray, h: float) -> float:
    return float(np.abs(divergence(u, v, h)).max())


@pytest.mark.parametrize("pattern", [1, 2, 3, 5, 8])
def test_divergence_after_projection_falls_with_more_sweeps(pattern: int) -> None:
    scene = FluidScene(pattern=pattern)
    s = initial_state(scene)
    h = 1 / scene.n
    walled = project(s.u, s.v, h, 0, SWEEPS)  # 0 sweeps: only the walls are zeroed
    before = _max_div(walled[0], walled[1], h)
    after = [_max_div(*project(s.u, s.v, h, k, SWEEPS)[:2], h) for k in (5, 20, 100, 1000)]
    assert before > 0
    assert after[0] < before
    assert all(b < a for a, b in zip(after, after[1:])), after
    assert after[-1] < 0.05 * before


def test_a_fluid_at_rest_stays_at_rest() -> None:
    scene = FluidScene(pattern=0, diff=1e-3, visc=1e-3, duration=0.2)
    sim = FluidSimulation(scene)
    for state in sim.states():
        for f in ("u", "v", "d", "u_diff", "v_diff", "u_adv", "v_adv"):
            assert not getattr(state, f).any(), (state.step, f)


def test_advection_of_a_uniform_field_is_exact() -> None:
    # dt·N = 1 and a velocity of 1/4: every trace back ends a quarter cell away, and the
    # interpolation weights (3/4, 1/4) of equal values give those values exactly.
    n = 32
    u = np.full((n + 2, n + 1), 0.25)
    v = np.full((n + 1, n + 2), -0.25)
    assert np.array_equal(advect_u(u, v, 1.0), u)
    assert np.array_equal(advect_v(u, v, 1.0), v)
    # any other uniform field and step: to round-off
    u2, v2 = np.full_like(u, 0.3), np.full_like(v, 0.7)
    np.testing.assert_allclose(advect_u(u2, v2, 0.64), u2, rtol=4e-16, atol=0)
    np.testing.assert_allclose(advect_v(u2, v2, 0.64), v2, rtol=4e-16, atol=0)


def test_a_projected_field_is_left_divergence_free_enough_to_project_again_unchanged() -> None:
    # a 16-grid, where 2000 sweeps converge (Gauss-Seidel's rate is about 1 - pi^2/N^2)
    scene = FluidScene(pattern=2, n=16)
    s = initial_state(scene)
    u, v, _ = project(s.u, s.v, 1 / 16, 2000, SWEEPS)
    u2, v2, _ = project(u, v, 1 / 16, 2000, SWEEPS)
    assert _max_div(u, v, 1 / 16) < 1e-12
    np.testing.assert_allclose(u2, u, atol=1e-10)
    np.testing.assert_allclose(v2, v, atol=1e-10)


def test_viscosity_damps_and_diff_does_not_touch_the_velocity() -> None:
    base = FluidScene(pattern=1, duration=0.05)
    energies = []
    for visc in (0.0, 1e-4, 1e-3):
        sim = FluidSimulation(base.model_copy(update={"visc": visc}))
        for _ in sim.states():
            pass
        energies.append(sim.kinetic_energy())
    assert energies[0] > energies[1] > energies[2]
    a = FluidSimulation(base)
    b = FluidSimulation(base.model_copy(update={"diff": 0.5}))
    for sa, sb in zip(a.states(), b.states()):
        assert np.array_equal(sa.u, sb.u) and np.array_equal(sa.v, sb.v)


def test_dye_moves_with_the_flow_and_stays_in_the_box() -> None:
    # a jet pushing down through the dye (v is downwards)
    scene = FluidScene(n=32, duration=0.3, dye=[DyeBlob(x=0.5, y=0.3, radius=0.15)],
                       sources=[FluidSource(x=0.5, y=0.3, radius=0.2, v=20.0)])
    sim = FluidSimulation(scene)
    rows = np.arange(scene.n + 2)[:, None]

    def centre_row() -> float:
        d = sim.state.d
        return float((d * rows).sum() / d.sum())

    start_total, start_row = sim.total_dye(), centre_row()
    for _ in sim.states():
        pass
    assert centre_row() > start_row + 1.0  # moved down by more than a cell
    assert sim.state.d.min() >= 0
    assert 0.7 * start_total < sim.total_dye() < 1.3 * start_total  # advection is not conservative


def test_dye_sources_add_dye_and_diffusion_spreads_it() -> None:
    src = FluidSource(x=0.5, y=0.5, radius=0.1, dye=10.0)
    still = FluidSimulation(FluidScene(n=32, duration=0.1, advect=False, sources=[src]))
    spread = FluidSimulation(FluidScene(n=32, duration=0.1, advect=False, diff=1e-2,
                                        sources=[src]))
    for _ in still.states():
        pass
    for _ in spread.states():
        pass
    assert still.total_dye() > 0
    assert np.count_nonzero(spread.state.d > 1e-6) > np.count_nonzero(still.state.d > 1e-6)


def test_vorticity_confinement_is_off_by_default_and_keeps_swirls_alive() -> None:
    scene = FluidScene(pattern=3, duration=0.2, visc=1e-4)
    assert compile_model(scene).vorticity == 0
    plain = FluidSimulation(scene)
    confined = FluidSimulation(scene.model_copy(update={"vorticity": 2.0}))
    for _ in plain.states():
        pass
    for _ in confined.states():
        pass
    assert confined.kinetic_energy() > plain.kinetic_energy()


@pytest.mark.parametrize("n", [16, 100, 128])
def test_other_grid_sizes_run_and_project(n: int) -> None:
    scene = FluidScene(pattern=1, n=n, duration=0.03, visc=1e-5)
    sim = FluidSimulation(scene)
    s0 = sim.state
    assert s0.u.shape == (n + 2, n + 1) and s0.v.shape == (n + 1, n + 2)
    assert s0.u.any()
    for _ in sim.states():
        pass
    assert np.isfinite(sim.state.u).all() and sim.kinetic_energy() > 0


def test_the_step_is_pure() -> None:
    scene = FluidScene(pattern=5, visc=1e-4)
    model, s = compile_model(scene), initial_state(scene)
    u, v = s.u.copy(), s.v.copy()
    a = step(model, s, SWEEPS)
    b = step(model, s, SWEEPS)
    assert np.array_equal(s.u, u) and np.array_equal(s.v, v)
    assert a.u.tobytes() == b.u.tobytes()
    c = step(model, from_fields(u, v, s.d), SWEEPS)
    assert c.u.tobytes() == a.u.tobytes()


def test_painting_adds_dye_and_pushes_where_asked() -> None:
    sim = FluidSimulation(FluidScene(n=32))
    sim.paint(0.25, 0.75, 0.1, dye=1.0, du=2.0)
    d = sim.state.d
    i, j = np.unravel_index(np.argmax(d), d.shape)
    assert abs(i - (0.5 + 0.75 * 32)) <= 1 and abs(j - (0.5 + 0.25 * 32)) <= 1
    assert sim.state.u.max() > 0 and not sim.state.v.any()
