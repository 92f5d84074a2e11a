"""Every Theme 2 course scene: the reference trajectory passes grading, and a run reproduces it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.simulation import Simulation
from oracle import assert_reference_passes_grading, oracle_cases, run_oracle_scene
from oracle import oracle_reference as reference

THEME2 = oracle_cases("t2m1", "t2m2", "t2m3")

# Where round-off grows, a whole run cannot match to round-off; these scenes are compared
# more loosely or over a shorter time, each for the reason given (measured differences in
# the comments). Every other scene must agree to 1e-10 of its coordinates' size.
LOOSER: dict[str, tuple[float, float | None, str]] = {
    # scene: (tolerance relative to the scale, simulated seconds compared (None: all), why)
    "t2m1/HalfplaneTests/test02.xml": (1e-10, 5.0, "a spring bouncing erratically in a "
                                       "diamond box (chaotic): 1e-16 differences pass 1e-12 "
                                       "after ~5,400 of 20,000 steps and the runs part later"),
    "t2m1/PenaltyTests/test03.xml": (1e-6, None, "stiff penalty contacts (k = 1e4) amplify "
                                     "round-off: 1e-12 at step 183, 6e-8 at the end"),
    "t2m3/TestingScenes/test03.xml": (1e-6, None, "the same scene as t2m1 PenaltyTests/test03 "
                                      "with the grid broad phase"),
    "t2m2/ContinuousTimeTests/test07.xml": (1e-8, None, "11 particles in repeated contact "
                                            "with COR 0: 1e-10 after step 458, 1.4e-9 at the end"),
    "t2m2/HolisticTests/test02.xml": (1e-6, None, "hybrid impulses with 10 passes on a pile: "
                                      "1e-10 after step 327, 1.2e-7 at the end"),
    "t2m2/HolisticTests/test03.xml": (1e-8, None, "impact zones on a pile: 1e-10 after step "
                                      "329, 6e-10 at the end"),
}

# Steps where a contact sits exactly at the approach threshold, so that the ~1e-16
# difference the implicit integrator's solve leaves decides whether an impulse is
# recorded (the states themselves still agree to 1e-13).
THRESHOLD_CONTACTS: dict[str, set[int]] = {
    # after a COR 0 particle-particle impulse the particle-edge test at the same endpoint
    # sees a relative normal velocity of +-1e-17
    "t2m1/CORTests/test00.xml": {71},
}


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME2)
def test_reference_trajectory_passes_grading(rel: str) -> None:
    assert_reference_passes_grading(rel)


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME2)
def test_run_reproduces_reference_trajectory(rel: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    scene, ref = reference(rel)
    tol, seconds, _why = LOOSER.get(rel, (1e-10, None, ""))
    more = [] if seconds is None else ["--duration", str(seconds)]
    mine = run_oracle_scene(rel, tmp_path / "out.bin", *more)
    frames = mine.num_frames if seconds is not None else ref.num_frames
    assert mine.num_frames == frames and frames > 1
    scale = max(1.0, float(np.abs(ref.x).max()), float(np.abs(ref.v).max()))
    assert np.abs(mine.x - ref.x[:frames]).max() < tol * scale
    assert np.abs(mine.v - ref.v[:frames]).max() < tol * scale
    if scene.records_impulses:
        assert mine.impulses is not None and ref.impulses is not None
        skip = THRESHOLD_CONTACTS.get(rel, set())
        differ = [k for k in range(frames) if k not in skip and
                  {i.key for i in mine.impulses[k]} != {i.key for i in ref.impulses[k]}]
        assert not differ, f"impulses differ at frames {differ[:10]}"
        if scene.collision_type == "continuous-time":
            # Normals to 1e-9 (the original grader's rule) wherever the step started from the
            # same state to round-off; where round-off has grown, contacts move with it.
            # Times to 1e-7 only: a particle resting on an edge touches it at a near-double
            # root of the overlap polynomial, where the time is fixed to ~sqrt(eps) (measured:
            # 1.4e-9 apart in ContinuousTimeTests/test07 while the normals agree to 3e-15).
            err = np.maximum(np.abs(mine.x - ref.x[:frames]).max(axis=1),
                             np.abs(mine.v - ref.v[:frames]).max(axis=1))
            for k in range(1, frames):
                if err[k - 1] > 1e-12 * scale:
                    continue
                a = sorted(mine.impulses[k], key=lambda i: i.key)
                b = sorted(ref.impulses[k], key=lambda i: i.key)
                for ia, ib in zip(a, b):
                    assert abs(ia.time - ib.time) < 1e-7, (k, ia, ib)
                    assert np.allclose(ia.n, ib.n, rtol=0, atol=1e-9), (k, ia, ib)


def test_threshold_exceptions_are_real() -> None:
    """The one listed threshold step does differ (else the exception should go)."""
    rel = "t2m1/CORTests/test00.xml"
    if rel not in {p.values[0] for p in THEME2 if p.values[0]}:
        pytest.skip("the course's oracle is not here")
    scene, ref = reference(rel)
    sim = Simulation(scene)
    frames = list(sim.frames(72))
    mine = {i.key for i in frames[71].impulses}
    theirs = {i.key for i in ref.impulses[71]}
    assert mine != theirs and mine >= theirs
    assert np.abs(frames[71].v - ref.v[71]).max() < 1e-12


def test_grading_compares_continuous_time_normals_but_not_times() -> None:
    """As the t2m2 grader: keys both ways, normals to 1e-9, the time field ignored."""
    from dataclasses import replace

    from fosssim.grading import grade

    rel = "t2m2/ContinuousTimeTests/test00.xml"
    if rel not in {p.values[0] for p in THEME2 if p.values[0]}:
        pytest.skip("the course's oracle is not here")
    scene, ref = reference(rel)
    k = next(k for k, imps in enumerate(ref.impulses) if imps)
    first = ref.impulses[k][0]
    for change, passes in ((dict(time=first.time + 0.25), True),
                           (dict(n=(first.n[0] + 1e-7, first.n[1])), False),
                           (dict(i2=first.i2 + 1), False)):
        ref.impulses[k][0] = replace(first, **change)
        report = grade(Simulation(scene), ref)
        assert report.passed == passes, (change, report.summary())
        assert report.impulse_mismatches == (0 if passes else 1)
    ref.impulses[k][0] = first
