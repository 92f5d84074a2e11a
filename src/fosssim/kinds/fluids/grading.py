"""Grading fluid trajectories as the course's reference program does (spec, "Stable fluids").

For k = 1..S the submitted frame k-1's u, v (and that frame's viscosity) are
loaded into the reference, one step is taken, and the result is compared with
frame k: the L1 residual (sum of |difference| over every element, ghosts
included) accumulated over the steps, and the largest element difference, for
u and for v. Pass: accumulated < 1e-6 and maximum < 1e-10 for both, strictly;
a NaN fails. The residuals of the recorded intermediate fields (u_diff, u_adv...)
are reported, not graded. A file with fewer than S + 1 frames did not run to
completion; frames beyond S + 1 are not graded (as in the original).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from fosssim.grading import completion_note, nan_max, residual_row, verdict_lines
from fosssim.kinds.fluids.model import FluidModel
from fosssim.kinds.fluids.state import from_fields
from fosssim.kinds.fluids.step import kernels, step
from fosssim.kinds.fluids.trajectory import FluidTrajectory

__all__ = ["FluidTolerances", "FluidGradeReport", "grade_fluid", "FLUID_TOLERANCES"]


@dataclass(frozen=True)
class FluidTolerances:
    accumulated: float = 1e-6
    maximum: float = 1e-10


FLUID_TOLERANCES = FluidTolerances()

_GRADED = ("u", "v")
_REPORTED = ("u_diff", "v_diff", "u_adv", "v_adv")


@dataclass
class FluidGradeReport:
    steps: int
    accumulated: dict[str, float] = field(default_factory=lambda: dict.fromkeys(_GRADED + _REPORTED, 0.0))
    maximum: dict[str, float] = field(default_factory=lambda: dict.fromkeys(_GRADED + _REPORTED, 0.0))
    first_failing_step: int | None = None
    failing_reason: str = ""
    notes: list[str] = field(default_factory=list)
    tolerances: FluidTolerances = FLUID_TOLERANCES

    @property
    def passed(self) -> bool:
        t = self.tolerances
        # written as "not (x < tol)" where it matters: a NaN residual fails
        return (all(self.accumulated[f] < t.accumulated and self.maximum[f] < t.maximum
                    for f in _GRADED) and not self.notes)

    def summary(self) -> str:
        t = self.tolerances
        lines = [f"graded {self.steps} steps"]
        for f in _GRADED:
            lines += [residual_row(f"accumulated {f}", self.accumulated[f], t.accumulated),
                      residual_row(f"maximum {f}", self.maximum[f], t.maximum)]
        for f in _REPORTED:
            lines.append(f"  info {'accumulated ' + f:<22} {self.accumulated[f]:.6e}  "
                         f"(maximum {self.maximum[f]:.3e}; not graded)")
        lines += verdict_lines(self.notes, self.first_failing_step, self.failing_reason,
                               self.passed)
        return "\n".join(lines)


def grade_fluid(model: FluidModel, num_steps: int, submission: FluidTrajectory,
                tolerances: FluidTolerances = FLUID_TOLERANCES,
                progress: Callable[[int], None] | None = None,
                sweeps: ModuleType | None = None) -> FluidGradeReport:
    """Grade ``submission`` (frames 0..F-1) against ``model``'s reference step, S = ``num_steps``."""
    sw = sweeps if sweeps is not None else kernels()
    frames = submission.num_frames
    report = FluidGradeReport(steps=0, tolerances=tolerances)
    if submission.n != model.n:
        report.notes.append(f"the submission is a {submission.n}x{submission.n} grid, "
                            f"the scene's {model.n}x{model.n}")
        return report
    note = completion_note(frames, num_steps)
    if note is not None:
        report.notes.append(note)
    steps = min(frames - 1, num_steps)
    report.steps = max(steps, 0)
    for k in range(1, steps + 1):
        ref = model.with_visc(float(submission.visc[k - 1]))
        mine = step(ref, from_fields(submission.u[k - 1], submission.v[k - 1],
                                     submission.d[k - 1], k - 1), sw)
        reason = ""
        for f in _GRADED + _REPORTED:
            with np.errstate(invalid="ignore", over="ignore"):
                diff = np.abs(getattr(mine, f) - getattr(submission, f)[k])
            total, worst = float(diff.sum()), float(diff.max())
            if np.isnan(total):
                worst = total = float("nan")
            report.accumulated[f] += total
            report.maximum[f] = nan_max(report.maximum[f], worst)
            if f in _GRADED and not reason:
                if not (worst < tolerances.maximum):
                    reason = f"a value of {f} is off by {worst:.3e}"
                elif not (report.accumulated[f] < tolerances.accumulated):
                    reason = f"the accumulated residual of {f} crossed its tolerance"
        if reason and report.first_failing_step is None:
            report.first_failing_step = k - 1
            report.failing_reason = reason
        if progress is not None:
            progress(k)
    return report
