"""The grader: what passes, what fails and where."""

from __future__ import annotations

import numpy as np

from fosssim.grading import completion_note, grade, nan_max, residual_row
from fosssim.io.trajectory import Trajectory
from fosssim.simulation import Simulation
from helpers import spring_pair


def trajectory(scene) -> Trajectory:  # type: ignore[no-untyped-def]
    sim = Simulation(scene)
    frames = list(sim.frames())
    return Trajectory(np.array([f.x for f in frames]), np.array([f.v for f in frames]))


def test_own_trajectory_passes_with_zero_residuals() -> None:
    scene = spring_pair(integrator="symplectic-euler", b=0.5)
    report = grade(Simulation(scene), trajectory(scene))
    assert report.passed and report.maximum_position == 0.0 and report.steps == 100
    assert "PASS" in report.summary()


def test_other_integrator_fails_at_first_step() -> None:
    scene = spring_pair(integrator="symplectic-euler")
    wrong = trajectory(spring_pair(integrator="explicit-euler"))
    report = grade(Simulation(scene), wrong)
    assert not report.passed and report.first_failing_step == 0
    assert "FAIL" in report.summary()


def test_a_perturbed_frame_fails_at_that_step_only_locally() -> None:
    scene = spring_pair(integrator="explicit-euler")
    t = trajectory(scene)
    t.x[40, 0] += 1e-7
    report = grade(Simulation(scene), t)
    assert not report.passed
    assert report.first_failing_step == 39  # step 39 -> 40 lands off the submitted frame 40
    # residuals are per step, not drift: only the steps into and out of frame 40 are off
    assert 1e-7 <= report.maximum_position < 2e-7
    assert report.accumulated_position < 1e-6


def test_small_per_step_errors_that_add_up_fail_on_the_accumulated_rule() -> None:
    scene = spring_pair(integrator="explicit-euler", duration=120.0)
    scene.forces.clear()  # free particles: an offset in x changes nothing but x
    t = trajectory(scene)
    t.x[:, 0] += 9e-11 * np.arange(t.num_frames)  # each step 9e-11 off: under the maximum
    report = grade(Simulation(scene), t)
    assert report.maximum_position < 1e-10 and report.maximum_velocity == 0.0
    assert report.accumulated_position > 1e-6 and not report.passed
    assert report.first_failing_step == int(1e-6 / 9e-11)  # where the sum crosses 1e-6


def test_wrong_frame_count_fails_with_a_note() -> None:
    scene = spring_pair(integrator="explicit-euler")
    t = trajectory(scene)
    short = Trajectory(t.x[:50], t.v[:50])
    report = grade(Simulation(scene), short)
    assert not report.passed and "50 frames" in report.summary()


def test_report_rows_of_every_kind() -> None:
    """The report's lines the kinds share: the strict (< tol) and inclusive (<= tol)
    rules, NaN failing both, and the note of a short file."""
    assert residual_row("maximum u", 1e-10, 1e-10) == (
        "  FAIL maximum u" + " " * 13 + " 1.000000e-10  (must be < 1e-10)")
    assert residual_row("maximum X", 1e-8, 1e-8, strict=False, width=10).startswith(
        "  ok   maximum X  1.000000e-08  (must be <= 1e-08)")
    assert residual_row("M in the file", float("nan"), 1e-8, strict=False, width=18,
                        what="largest difference; ").endswith(
        "nan  (largest difference; must be <= 1e-08)")
    assert residual_row("x", float("nan"), 1.0).startswith("  FAIL")
    assert completion_note(11, 10) is None
    assert completion_note(5, 10) == ("did not run to completion: 5 frames, the scene takes "
                                      "10 steps (11 frames)")
    assert nan_max(1.0, 2.0) == 2.0
    assert np.isnan(nan_max(float("nan"), 2.0)) and np.isnan(nan_max(2.0, float("nan")))
