"""Grading as the course's reference program does it (spec, "Grading").

For every step k the submitted state k is loaded into the reference
simulation, one step is taken, and the result is compared with submitted state
k+1. Residuals are per-step local errors, not drift: per particle |dx_i|_2 and
|dv_i|_2, summed over particles and steps ("accumulated") and maximised
("maximum"). Impulse lists must agree by (type, i1, i2) at every step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from fosssim.impulse import Impulse
from fosssim.io.trajectory import Trajectory
from fosssim.simulation import Simulation

__all__ = ["Tolerances", "GradeReport", "grade", "TOLERANCES"]


@dataclass(frozen=True)
class Tolerances:
    accumulated_position: float = 1e-6
    accumulated_velocity: float = 1e-6
    maximum_position: float = 1e-10
    maximum_velocity: float = 1e-10
    impulse_normal: float = 1e-9  # continuous-time only, as the t2m2 grader


TOLERANCES = Tolerances()


@dataclass
class GradeReport:
    steps: int
    accumulated_position: float = 0.0
    accumulated_velocity: float = 0.0
    maximum_position: float = 0.0
    maximum_velocity: float = 0.0
    first_failing_step: int | None = None
    failing_reason: str = ""
    impulse_mismatches: int = 0
    notes: list[str] = field(default_factory=list)
    tolerances: Tolerances = TOLERANCES

    @property
    def passed(self) -> bool:
        t = self.tolerances
        # NaN compares false: a NaN residual fails each of these.
        return (self.accumulated_position < t.accumulated_position
                and self.accumulated_velocity < t.accumulated_velocity
                and self.maximum_position < t.maximum_position
                and self.maximum_velocity < t.maximum_velocity
                and self.impulse_mismatches == 0
                and not self.notes)

    def summary(self) -> str:
        t = self.tolerances
        row = residual_row
        lines = [
            f"graded {self.steps} steps",
            row("accumulated position", self.accumulated_position, t.accumulated_position),
            row("accumulated velocity", self.accumulated_velocity, t.accumulated_velocity),
            row("maximum position", self.maximum_position, t.maximum_position),
            row("maximum velocity", self.maximum_velocity, t.maximum_velocity),
        ]
        if self.impulse_mismatches:
            lines.append(f"  FAIL impulses differ at {self.impulse_mismatches} steps")
        lines += verdict_lines(self.notes, self.first_failing_step, self.failing_reason,
                               self.passed)
        return "\n".join(lines)


def residual_row(name: str, value: float, tol: float, strict: bool = True, width: int = 22,
                 what: str = "") -> str:
    """One line of a grading report: ok or FAIL, ``name``, ``value`` and its tolerance.

    ``strict``: the rule is value < tol (else value <= tol); either way a NaN fails.
    ``what``: what the value is, said before the rule.
    """
    ok = value < tol if strict else value <= tol
    return (f"  {'ok  ' if ok else 'FAIL'} {name:<{width}} {value:.6e}  "
            f"({what}must be {'<' if strict else '<='} {tol:.0e})")


def completion_note(frames: int, num_steps: int) -> str | None:
    """The note of a submission with fewer frames than the scene's steps + 1, else None."""
    if frames < num_steps + 1:
        return (f"did not run to completion: {frames} frames, the scene takes "
                f"{num_steps} steps ({num_steps + 1} frames)")
    return None


def nan_max(a: float, b: float) -> float:
    """The larger residual, where NaN is the worst of all (``max`` may drop it)."""
    if math.isnan(a) or math.isnan(b):
        return math.nan
    return max(a, b)


def verdict_lines(notes: list[str], first_failing_step: int | None, failing_reason: str,
                  passed: bool) -> list[str]:
    """The end of every kind's grading report: its notes, the first failing step, the verdict."""
    lines = [f"  FAIL {n}" for n in notes]
    if first_failing_step is not None:
        lines.append(f"first failing step: {first_failing_step} (from frame "
                     f"{first_failing_step} to {first_failing_step + 1}): {failing_reason}")
    lines.append("PASS" if passed else "FAIL")
    return lines


def _impulses_differ(mine: list[Impulse], theirs: list[Impulse], compare_normals: bool,
                     tol: float) -> str:
    a = {imp.key: imp for imp in mine}
    b = {imp.key: imp for imp in theirs}
    missing = sorted(set(a) - set(b))
    extra = sorted(set(b) - set(a))
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing impulses (type, i1, i2) {missing}")
        if extra:
            parts.append(f"unexpected impulses {extra}")
        return "; ".join(parts)
    if compare_normals:
        for key, imp in a.items():
            d = np.subtract(imp.n, b[key].n)
            if float(np.max(np.abs(d))) > tol:
                return f"impulse {key} normal {b[key].n} differs from reference {imp.n}"
    return ""


def grade(sim: Simulation, submission: Trajectory, tolerances: Tolerances = TOLERANCES,
          progress: Callable[[int], None] | None = None) -> GradeReport:
    """Grade ``submission`` (frames 0..F-1) against ``sim``'s reference step.

    A NaN or infinite residual (a submitted state that is not finite, or a reference step
    from it that blows up) is a failure, reported as such; numpy's warnings about it are not.
    """
    with np.errstate(all="ignore"):
        return _grade(sim, submission, tolerances, progress)


def _grade(sim: Simulation, submission: Trajectory, tolerances: Tolerances,
           progress: Callable[[int], None] | None) -> GradeReport:
    n = sim.system.n
    frames = submission.num_frames
    expected = sim.num_steps + 1
    report = GradeReport(steps=max(frames - 1, 0), tolerances=tolerances)
    if submission.x.shape[1] != 2 * n:
        report.notes.append(f"submission has {submission.x.shape[1] // 2} particles, "
                            f"the scene has {n}")
        return report
    if frames != expected:
        report.notes.append(f"submission has {frames} frames, the scene takes {sim.num_steps} "
                            f"steps ({expected} frames)")
    check_impulses = sim.scene.records_impulses and submission.impulses is not None
    if sim.scene.records_impulses and submission.impulses is None:
        report.notes.append("the scene records impulses but the submission has none")
    compare_normals = sim.scene.collision_type == "continuous-time"
    tol = tolerances
    for k in range(frames - 1):
        sim.set_state(submission.x[k], submission.v[k], k)
        sim.step()
        dx = np.linalg.norm((sim.x - submission.x[k + 1]).reshape(-1, 2), axis=1)
        dv = np.linalg.norm((sim.v - submission.v[k + 1]).reshape(-1, 2), axis=1)
        sx, sv = float(dx.sum()), float(dv.sum())
        mx = float(dx.max()) if n else 0.0
        mv = float(dv.max()) if n else 0.0
        report.accumulated_position += sx
        report.accumulated_velocity += sv
        report.maximum_position = nan_max(report.maximum_position, mx)
        report.maximum_velocity = nan_max(report.maximum_velocity, mv)
        reason = ""
        if not (mx < tol.maximum_position) or not np.isfinite(mx):
            reason = f"a position is off by {mx:.3e}"
        elif not (mv < tol.maximum_velocity) or not np.isfinite(mv):
            reason = f"a velocity is off by {mv:.3e}"
        if check_impulses:
            assert submission.impulses is not None
            diff = _impulses_differ(sim.impulses, submission.impulses[k + 1], compare_normals,
                                    tol.impulse_normal)
            if diff:
                report.impulse_mismatches += 1
                reason = reason or diff
        if not reason and (report.accumulated_position >= tol.accumulated_position
                           or report.accumulated_velocity >= tol.accumulated_velocity):
            reason = "accumulated residual crossed its tolerance"
        if reason and report.first_failing_step is None:
            report.first_failing_step = k
            report.failing_reason = reason
        if progress is not None:
            progress(k + 1)
    return report
