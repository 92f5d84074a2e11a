"""Grading rigid-body trajectories as the course's reference program does.

Per step (spec, "Rigid bodies", Grading): for k = 1..K start from the file's
state(k-1), take one reference step, compare with state(k), for the centres of
mass X, angles theta, velocities V and angular velocities omega: the
accumulated residual is the sum over steps of the 2-norm over all bodies, the
maximum the largest single-body norm. Pass when every maximum <= 1e-8 and
every accumulated <= 1e-6, and when the file's M, X0, I and its per-step P,
Lcom, Lspin, Tcom, Tspin and U agree within 1e-8 with the values recomputed
(from the scene for M, X0, I; from the file's own states for the rest). A NaN
fails. A file with fewer than K + 1 frames did not run to completion.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from fosssim.grading import completion_note, nan_max, residual_row, verdict_lines
from fosssim.kinds.rigid.model import RigidModel
from fosssim.kinds.rigid.readouts import per_body, potential_energy
from fosssim.kinds.rigid.responses import ContactResponseError
from fosssim.kinds.rigid.step import step
from fosssim.kinds.rigid.trajectory import PER_STEP, RigidTrajectory

__all__ = ["RigidTolerances", "RigidGradeReport", "grade_rigid", "RIGID_TOLERANCES", "GRADED",
           "DERIVED"]

GRADED = ("X", "theta", "V", "omega")
DERIVED = ("M", "X0", "I", *PER_STEP, "U")


@dataclass(frozen=True)
class RigidTolerances:
    accumulated: float = 1e-6
    maximum: float = 1e-8
    derived: float = 1e-8


RIGID_TOLERANCES = RigidTolerances()


@dataclass
class RigidGradeReport:
    steps: int
    accumulated: dict[str, float] = field(default_factory=lambda: dict.fromkeys(GRADED, 0.0))
    maximum: dict[str, float] = field(default_factory=lambda: dict.fromkeys(GRADED, 0.0))
    derived: dict[str, float] = field(default_factory=lambda: dict.fromkeys(DERIVED, 0.0))
    first_failing_step: int | None = None
    failing_reason: str = ""
    notes: list[str] = field(default_factory=list)
    tolerances: RigidTolerances = RIGID_TOLERANCES

    @property
    def passed(self) -> bool:
        t = self.tolerances
        # written as "x <= tol" so that a NaN fails
        return (all(self.accumulated[f] <= t.accumulated and self.maximum[f] <= t.maximum
                    for f in GRADED)
                and all(self.derived[f] <= t.derived for f in DERIVED) and not self.notes)

    def summary(self) -> str:
        t = self.tolerances
        lines = [f"graded {self.steps} steps"]
        for f in GRADED:
            lines += [residual_row(f"accumulated {f}", self.accumulated[f], t.accumulated,
                                   strict=False, width=18),
                      residual_row(f"maximum {f}", self.maximum[f], t.maximum, strict=False,
                                   width=18)]
        lines += [residual_row(f"{f} in the file", self.derived[f], t.derived, strict=False,
                               width=18, what="largest difference from its recomputed value; ")
                  for f in DERIVED]
        lines += verdict_lines(self.notes, self.first_failing_step, self.failing_reason,
                               self.passed)
        return "\n".join(lines)


def _worst(a: np.ndarray, b: np.ndarray) -> float:
    with np.errstate(invalid="ignore", over="ignore"):
        diff = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))
    if diff.size == 0:
        return 0.0
    return float("nan") if np.isnan(diff).any() else float(diff.max())


def _residuals(mine: np.ndarray, theirs: np.ndarray) -> tuple[float, float]:
    """(2-norm over all bodies, largest single-body norm) of mine - theirs ((N, d))."""
    if theirs.shape[0] == 0:
        return 0.0, 0.0
    with np.errstate(invalid="ignore", over="ignore"):
        d = (np.asarray(mine) - np.asarray(theirs)).reshape(theirs.shape[0], -1)
        per = np.sqrt((d * d).sum(axis=1))
        total = float(np.sqrt((d * d).sum()))
    return total, (float("nan") if np.isnan(per).any() else float(per.max()))


def grade_rigid(model: RigidModel, num_steps: int, submission: RigidTrajectory,
                tolerances: RigidTolerances = RIGID_TOLERANCES,
                progress: Callable[[int], None] | None = None) -> RigidGradeReport:
    """Grade ``submission`` (frames 0..F-1) against ``model``'s reference step; K = ``num_steps``."""
    report = RigidGradeReport(steps=0, tolerances=tolerances)
    if submission.n != model.n:
        report.notes.append(f"the submission has {submission.n} bodies, the scene {model.n}")
        return report
    frames = submission.num_frames
    note = completion_note(frames, num_steps)
    if note is not None:
        report.notes.append(note)
    report.derived["M"] = _worst(submission.M, model.M)
    report.derived["X0"] = _worst(submission.X0, model.X0)
    report.derived["I"] = _worst(submission.I, model.I)
    for k in range(frames):
        s = submission.state(k)
        b = per_body(model, s)
        for f in PER_STEP:
            report.derived[f] = nan_max(report.derived[f],
                                        _worst(getattr(submission, f)[k], b[f]))
        report.derived["U"] = nan_max(report.derived["U"],
                                   _worst(submission.U[k], potential_energy(model, s)))
    steps = min(frames - 1, num_steps)
    report.steps = max(steps, 0)
    for k in range(1, steps + 1):
        start = submission.state(k - 1)
        try:
            with np.errstate(invalid="ignore", over="ignore"):
                mine = step(model, start)
        except ContactResponseError as exc:
            report.notes.append(f"the reference step from frame {k - 1} failed: {exc}")
            report.first_failing_step = k - 1
            report.failing_reason = "the reference could not take the step"
            break
        theirs = submission.state(k)
        reason = ""
        for f, a, b in (("X", mine.X, theirs.X), ("theta", mine.theta[:, None], theirs.theta[:, None]),
                        ("V", mine.V, theirs.V), ("omega", mine.omega[:, None], theirs.omega[:, None])):
            total, worst = _residuals(a, b)
            report.accumulated[f] += total
            report.maximum[f] = nan_max(report.maximum[f], worst)
            if not reason:
                if not worst <= tolerances.maximum:
                    reason = f"a body's {f} is off by {worst:.3e}"
                elif not report.accumulated[f] <= tolerances.accumulated:
                    reason = f"the accumulated residual of {f} crossed its tolerance"
        if reason and report.first_failing_step is None:
            report.first_failing_step = k - 1
            report.failing_reason = reason
        if progress is not None:
            progress(k)
    return report

