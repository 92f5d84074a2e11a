"""fosssim.study: measured convergence orders and stability thresholds, checked against
analytic values (harmonic oscillators) and on course scenes."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from scipy.optimize import brentq

from fosssim.catalogue import Catalogue
from fosssim.scene import Collision, Edge, ForceSpec, Halfplane, Integrator, Particle, Scene
from fosssim.study import (StudyCancelled, StudyError, convergence, measured_order,
                           rk4_positions, stability)
from fosssim.system import System
from oracle import oracle_cases, oracle_reference

SPRING = "t1m2/SpringTests/test00symplectic.xml"
ORBIT = "t1m2/GravityTests/test01symplectic.xml"


def oscillator(omega: float = 1.0, duration: float = 10.0, dt: float = 0.01,
               integrator: str = "symplectic-euler") -> Scene:
    """A particle of mass 1 on a zero-rest-length spring to a fixed anchor at the origin:
    an exactly harmonic oscillator x'' = -omega^2 x, started at x = (1, 0) with
    v = (0, omega/2): an ellipse that keeps away from the anchor (where the spring's
    direction is undefined). Exact: x(t) = (cos wt, sin(wt) / 2)."""
    return Scene(
        duration=duration, integrator=Integrator(type=integrator, dt=dt),
        particles=[Particle(m=1, px=0, py=0, vx=0, vy=0, fixed=True),
                   Particle(m=1, px=1, py=0, vx=0, vy=0.5 * omega)],
        edges=[Edge(i=0, j=1)],
        forces=[ForceSpec(type="springforce", edge=0, k=omega ** 2, l0=0.0, b=0.0)],
    )


def _oracle_scene(rel: str) -> Scene:
    if oracle_cases("t1m2")[0].values[0] is None:
        pytest.skip("the course's oracle is not here; set FOSSSIM_ORACLE_DIR")
    return oracle_reference(rel)[0]


# --- convergence --------------------------------------------------------------------


@pytest.mark.oracle
@pytest.mark.parametrize("rel", [SPRING, ORBIT])
def test_euler_methods_converge_at_first_order_on_course_scenes(rel: str) -> None:
    scene = _oracle_scene(rel)
    result = convergence(scene, None, ["explicit-euler", "symplectic-euler"], levels=4,
                         end_time=2.0)
    for ic in result.integrators:
        errors = [p.error for p in ic.points]
        assert all(math.isfinite(e) and e > 0 for e in errors), (ic.integrator, errors)
        # errors fall as dt does, each halving roughly halving the error
        assert all(a > b for a, b in zip(errors, errors[1:])), (ic.integrator, errors)
        assert ic.order == pytest.approx(1.0, abs=0.1), (ic.integrator, errors)
        assert ic.fitted == [1, 2, 3]
    assert "RK4" in result.reference


@pytest.mark.oracle
def test_implicit_methods_converge_at_first_order() -> None:
    scene = _oracle_scene(SPRING)
    result = convergence(scene, None, ["linearized-implicit-euler", "implicit-euler"],
                         levels=4, end_time=1.0)
    for ic in result.integrators:
        assert ic.order == pytest.approx(1.0, abs=0.1), ic


def test_rk4_reference_is_fourth_order_against_the_analytic_solution() -> None:
    system = System(oscillator(omega=2.0, duration=1.0))
    errors, dts = [], [0.1, 0.05, 0.025]
    for dt in dts:
        x = rk4_positions(system, round(1.0 / dt), dt).reshape(-1, 2)
        errors.append(float(np.hypot(x[1, 0] - math.cos(2.0), x[1, 1] - 0.5 * math.sin(2.0))))
    order, _ = measured_order(dts, errors)
    assert order == pytest.approx(4.0, abs=0.2)


def test_error_is_measured_against_the_analytic_solution() -> None:
    """Explicit Euler on the oscillator: the study's error at T equals |x_h(T) - cos(T)|,
    computed here from the method's exact amplification matrix."""
    scene = oscillator(omega=1.0, duration=2.0, dt=0.02, integrator="explicit-euler")
    result = convergence(scene, levels=3)
    for p in result.integrators[0].points:
        A = np.array([[1.0, p.dt], [-p.dt, 1.0]])  # (x, v) -> (x + h v, v - h x)
        An = np.linalg.matrix_power(A, p.steps)   # each coordinate moves on its own
        x, _ = An @ np.array([1.0, 0.0])
        y, _ = An @ np.array([0.0, 0.5])
        exact = math.hypot(x - math.cos(2.0), y - 0.5 * math.sin(2.0))
        assert p.error == pytest.approx(exact, rel=1e-6)
    assert result.integrators[0].order == pytest.approx(1.0, abs=0.05)


def test_fine_reference_gives_the_same_order() -> None:
    scene = oscillator(omega=1.0, duration=2.0, dt=0.05)
    fine = convergence(scene, integrators=["symplectic-euler"], levels=4, reference="fine")
    assert "finest dt / 16" in fine.reference
    assert fine.integrators[0].order == pytest.approx(1.0, abs=0.1)


def test_a_blown_up_point_is_nan_and_left_out_of_the_fit() -> None:
    # dt = 2.5 blows up symplectic Euler (dt > 2/omega: x grows 4x a step, past float64's
    # range in 800 steps); the finer ones do not
    scene = oscillator(omega=1.0, duration=2000.0, dt=2.5)
    result = convergence(scene, integrators=["symplectic-euler"], levels=4)
    ic = result.integrators[0]
    assert math.isnan(ic.points[0].error) and "infinite or NaN" in ic.points[0].failure
    assert all(math.isfinite(p.error) for p in ic.points[1:])
    assert ic.fitted == [1, 2, 3] and ic.order is not None


def test_measured_order_fits_the_finest_points() -> None:
    dts = [0.8, 0.4, 0.2, 0.1, 0.05]
    errors = [5.0, 3.0, 0.04, 0.01, 0.0025]  # coarse points off the asymptote
    order, fitted = measured_order(dts, errors, fit_points=3)
    assert fitted == [2, 3, 4] and order == pytest.approx(2.0)
    assert measured_order([0.1, 0.05], [math.nan, 1.0]) == (None, [1])


# --- stability ----------------------------------------------------------------------


@pytest.mark.parametrize("omega", [1.0, 4.0])
def test_symplectic_euler_is_stable_up_to_two_over_omega(omega: float) -> None:
    """The analytic limit dt < 2/omega. Below it symplectic Euler keeps each coordinate's
    x^2 + v^2/w^2 - dt x v/w, so its energy stays within 1/(1 - dt*omega/2) of the start's, so the criterion (100x) trips only within 1% of it."""
    scene = oscillator(omega=omega, duration=400.0 / omega, dt=0.01 / omega)
    res = stability(scene, integrator="symplectic-euler", dt_lo=0.1 / omega, dt_hi=10.0 / omega)
    limit = 2.0 / omega
    assert res.largest_stable_dt is not None and res.smallest_unstable_dt is not None
    assert 0.98 * limit <= res.largest_stable_dt <= 1.002 * limit, res.summary
    assert res.smallest_unstable_dt / res.largest_stable_dt <= 1.001 + 1e-9
    unstable = [r for r in res.runs if not r.stable]
    assert unstable and all(r.reason for r in unstable)


def test_explicit_euler_threshold_matches_its_analytic_energy_growth() -> None:
    """Explicit Euler multiplies the oscillator's energy by exactly 1 + (dt*omega)^2 each
    step (each coordinate's (omega x, v) is turned and stretched by |1 + i dt omega|), so with the criterion |E - E0| > k E0 over T the threshold solves
    (T/dt) ln(1 + (dt*omega)^2) = ln(1 + k) (up to the rounding of T/dt to whole steps)."""
    omega, T, k = 2.0, 20.0, 100.0
    scene = oscillator(omega=omega, duration=T, dt=0.001, integrator="explicit-euler")
    res = stability(scene, integrator="explicit-euler", dt_lo=0.01, dt_hi=1.0,
                    energy_factor=k)
    expected = brentq(lambda h: T / h * math.log1p((h * omega) ** 2) - math.log1p(k), 1e-4, 1.0)
    assert res.largest_stable_dt == pytest.approx(expected, rel=0.01), (res.summary, expected)


def test_implicit_euler_is_stable_over_the_whole_range() -> None:
    scene = oscillator(omega=1.0, duration=50.0, dt=0.1, integrator="implicit-euler")
    res = stability(scene, integrator="implicit-euler", dt_lo=0.05, dt_hi=20.0)
    assert res.smallest_unstable_dt is None and res.largest_stable_dt == 20.0
    assert "stable at every dt" in res.summary


def test_unstable_at_dt_lo_is_said() -> None:
    scene = oscillator(omega=1.0, duration=100.0, dt=2.5)
    res = stability(scene, integrator="symplectic-euler", dt_lo=2.5, dt_hi=5.0)
    assert res.largest_stable_dt is None and "unstable already" in res.summary


# --- progress, cancelling, bad requests -----------------------------------------------


def test_progress_rises_to_one() -> None:
    seen: list[float] = []
    convergence(oscillator(duration=1.0, dt=0.01), levels=3,
                progress=lambda done, stage: seen.append(done))
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= a <= b <= 1.0 for a, b in zip(seen, seen[1:]))


@pytest.mark.parametrize("how", ["event", "callable"])
def test_cancelling_stops_a_study(how: str) -> None:
    event = threading.Event()
    calls = []

    def progress(done: float, stage: str) -> None:
        calls.append(done)
        if len(calls) == 3:
            event.set()

    cancel = event if how == "event" else event.is_set
    with pytest.raises(StudyCancelled):
        convergence(oscillator(duration=100.0, dt=0.01), levels=8, progress=progress,
                    cancel=cancel)
    assert len(calls) < 10  # stopped within a few checks, not after the 2.5M steps
    with pytest.raises(StudyCancelled):
        stability(oscillator(duration=1000.0, dt=0.01), cancel=lambda: True)


def test_bad_requests_are_named() -> None:
    scene = oscillator()
    with pytest.raises(StudyError, match="unknown integrator 'verlet'; expected one of"):
        convergence(scene, integrators=["verlet"])
    with pytest.raises(StudyError, match="does not divide the end time"):
        convergence(scene, end_time=0.0123)
    with pytest.raises(StudyError, match="levels must be"):
        convergence(scene, levels=1)
    with pytest.raises(StudyError, match="dt_lo < dt_hi"):
        stability(scene, dt_lo=1.0, dt_hi=0.5)
    with pytest.raises(StudyError, match="more than the limit"):
        stability(scene, dt_lo=1e-9)
    box = scene.model_copy(update={"collision": Collision(type="simple"),
                                   "halfplanes": [Halfplane(px=0, py=-2, nx=0, ny=1)]})
    with pytest.raises(StudyError, match="RK4 reference ignores collisions"):
        convergence(box, reference="rk4")
    assert "finest dt" in convergence(box, levels=2, end_time=0.1).reference


def test_catalogue_integrators_are_studied() -> None:
    """An integrator from a catalogue (a user's) is studied like a built-in one."""
    cat = Catalogue.builtin()
    cat.add_integrator(cat.integrator("symplectic-euler"), "my-euler")
    result = convergence(oscillator(duration=1.0, dt=0.02), cat, ["my-euler"], levels=3)
    assert result.integrators[0].order == pytest.approx(1.0, abs=0.1)
