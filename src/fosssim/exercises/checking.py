"""Checking a user's code against an exercise: per scene, the course's per-step rule.

For every scene of the exercise the reference trajectory is computed once (the built-ins in
this process, or the folder's reference.py in the sandbox). Then, for every step k, the
user's code starts from the reference's state k, takes one step, and its result is compared
with the reference's state k+1: per particle |dx_i| and |dv_i|, summed over particles and
steps (accumulated) and maximised (maximum), with the course's tolerances
(:data:`fosssim.grading.TOLERANCES`), and the impulse lists of the step by (type, i1, i2)
(and their normals for continuous-time scenes). Residuals are thus the local errors of the
user's step, whatever it did at earlier steps; the first failing step is where the code
first differs, and :attr:`SceneCheck.detail` says what differs there.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fosssim.exercises.library import Exercise, ExerciseError
from fosssim.exercises.runners import (CodeFailure, CodeRunner, LocalRunner, SandboxRunner,
                                       SceneRejected, Step)
from fosssim.grading import TOLERANCES, Tolerances, nan_max
from fosssim.impulse import PE, PH, PP, Impulse

if TYPE_CHECKING:
    from fosssim.sandbox import WorkerPool

__all__ = ["SceneCheck", "CheckReport", "ReferenceTrajectory", "check_exercise",
           "reference_trajectory", "reference_trajectories", "grade_steps", "StepTally",
           "describe_report", "DEFAULT_TIME_LIMIT"]

FloatArray = NDArray[np.float64]

DEFAULT_TIME_LIMIT = 10.0
"""Seconds of wall time per request to the sandbox (loading the code, one scene's steps)."""


@dataclass
class ReferenceTrajectory:
    """The reference's run of one scene: S steps, N particles.

    ``positions``, ``velocities``: (S+1, N, 2) float64; ``t``: (S+1,) seconds;
    ``impulses``: per frame, the impulses of the step that led to it (None when the scene
    records none); ``continuous``: whether impulse normals are compared (continuous-time).
    """

    scene: str
    positions: FloatArray
    velocities: FloatArray
    t: FloatArray
    impulses: list[list[Impulse]] | None
    continuous: bool = False

    @property
    def x(self) -> FloatArray:
        """Flat positions (S+1, 2N), particle i at [2i, 2i+1]."""
        return self.positions.reshape(len(self.positions), -1)

    @property
    def v(self) -> FloatArray:
        return self.velocities.reshape(len(self.velocities), -1)

    @property
    def steps(self) -> int:
        return len(self.positions) - 1


@dataclass
class SceneCheck:
    """The check of one scene."""

    scene: str
    """The scene's file name."""
    passed: bool
    steps: int
    """Steps graded."""
    max_position_residual: float
    max_velocity_residual: float
    accumulated_position_residual: float
    accumulated_velocity_residual: float
    first_failing_step: int | None
    """k of the first step (from frame k to k+1) over a tolerance, or where the code failed."""
    detail: str
    """What differs at the first failing step, in words ('' on a pass)."""
    error: str | None = None
    """The user's code failure or the limit it hit, with its line."""

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: residuals that are NaN or infinite become None."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, float) and not math.isfinite(v):
                d[k] = None
        return d


@dataclass
class CheckReport:
    """The check of an exercise: one :class:`SceneCheck` per scene, passed only if all pass."""

    exercise: str
    passed: bool
    scenes: list[SceneCheck] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {"exercise": self.exercise, "passed": self.passed,
                "scenes": [s.as_dict() for s in self.scenes]}


# --- the reference -----------------------------------------------------------------------


def _reference_runner(exercise: Exercise, pool: WorkerPool | None,
                      sandbox: bool) -> tuple[CodeRunner, Any]:
    """A runner of the exercise's reference, and a pool to close after (or None)."""
    if exercise.reference is None:
        return LocalRunner(None), None
    try:
        source = exercise.reference.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ExerciseError(f"{exercise.reference}: cannot read the reference: {exc}") from None
    try:
        if not sandbox:
            return LocalRunner(source, "reference.py"), None
        own = None
        if pool is None:
            from fosssim.sandbox import Limits, WorkerPool
            pool = own = WorkerPool(spare=0, limits=Limits(call_seconds=60.0))
        try:
            return SandboxRunner(pool, source, "reference.py"), own
        except BaseException:
            if own is not None:
                own.close()
            raise
    except CodeFailure as exc:
        raise ExerciseError(f"{exercise.reference}: the reference failed: {exc}") from None


def reference_trajectory(exercise: Exercise, scene: Path, *, pool: WorkerPool | None = None,
                         sandbox: bool = True) -> ReferenceTrajectory:
    """The reference's run of ``scene`` (one of ``exercise.scenes``).

    The built-ins run here; a reference.py runs in the sandbox (``pool``'s, or a pool made
    for the call), or in this process with ``sandbox=False``. ExerciseError if it fails.
    """
    runner, own = _reference_runner(exercise, pool, sandbox)
    try:
        return _reference(runner, scene, f"{exercise.name}'s reference")
    finally:
        runner.close()
        if own is not None:
            own.close()


def _reference(runner: CodeRunner, scene: Path, who: str) -> ReferenceTrajectory:
    try:
        info = runner.load(scene)
        frames = runner.run(info.steps)
    except SceneRejected as exc:
        raise ExerciseError(f"{scene}: {exc}") from None
    except CodeFailure as exc:
        raise ExerciseError(f"{scene}: {who} failed: {exc}") from None
    x = np.array([f.x for f in frames], dtype=np.float64)
    v = np.array([f.v for f in frames], dtype=np.float64)
    return ReferenceTrajectory(
        scene=scene.name, positions=x.reshape(len(frames), -1, 2),
        velocities=v.reshape(len(frames), -1, 2), t=info.dt * np.arange(len(frames)),
        impulses=[f.impulses for f in frames] if info.records_impulses else None,
        continuous=info.continuous)


def reference_trajectories(exercise: Exercise, *, pool: WorkerPool | None = None,
                           sandbox: bool = True) -> dict[str, ReferenceTrajectory]:
    """The reference of every scene of ``exercise``, by file name (one runner for all)."""
    runner, own = _reference_runner(exercise, pool, sandbox)
    try:
        return {s.name: _reference(runner, s, f"{exercise.name}'s reference")
                for s in exercise.scenes}
    finally:
        runner.close()
        if own is not None:
            own.close()


# --- grading -----------------------------------------------------------------------------

_KIND = {PP: "particle-particle", PE: "particle-edge", PH: "particle-halfplane"}
_OTHER = {PP: "particle", PE: "edge", PH: "halfplane"}


def _impulse_name(key: tuple[int, int, int]) -> str:
    kind, i1, i2 = key
    return f"{_KIND.get(kind, f'type {kind}')} impulse of particle {i1} with " \
           f"{_OTHER.get(kind, 'body')} {i2}"


def _impulse_difference(mine: list[Impulse], ref: list[Impulse], normals: bool,
                        tol: float) -> str:
    """'' when the step's impulses agree with the reference's, else what differs."""
    a = {imp.key: imp for imp in mine}
    b = {imp.key: imp for imp in ref}
    missing = sorted(set(b) - set(a))
    extra = sorted(set(a) - set(b))
    parts = [f"the {_impulse_name(k)} is missing" for k in missing[:3]]
    parts += [f"an unexpected {_impulse_name(k)}" for k in extra[:3]]
    more = len(missing) + len(extra) - len(parts)
    if more > 0:
        parts.append(f"{more} more impulse differences")
    if parts:
        return "; ".join(parts)
    if normals:
        for key in sorted(a):
            d = float(np.max(np.abs(np.subtract(a[key].n, b[key].n))))
            if not d <= tol:
                return (f"the normal of the {_impulse_name(key)} differs by {d:.2g} "
                        f"(tolerance {tol:.0e}): ({a[key].n[0]:.6g}, {a[key].n[1]:.6g}), "
                        f"expected ({b[key].n[0]:.6g}, {b[key].n[1]:.6g})")
    return ""


def _particle_off(what: str, d: FloatArray, worst: float, tol: float, got: FloatArray,
                  expected: FloatArray) -> str:
    """What differs at the particle whose ``what`` (position or velocity) is furthest off:
    ``d`` its per-particle distances (N,), ``got`` the step's flat (2N,), ``expected`` the
    reference's (N, 2)."""
    i = int(np.nanargmax(d)) if np.isfinite(d).any() else int(np.argmax(~np.isfinite(d)))
    return (f"{what} of particle {i} differs by {worst:.2g} (tolerance {tol:.0e}): "
            f"({got[2 * i]:.10g}, {got[2 * i + 1]:.10g}), "
            f"expected ({expected[i, 0]:.10g}, {expected[i, 1]:.10g})")


@dataclass
class StepTally:
    """Residuals summed and maximised over the steps graded so far, and the first failure
    (``first``: its step k, ``detail``: what differs there)."""

    steps: int = 0
    max_x: float = 0.0
    max_v: float = 0.0
    acc_x: float = 0.0
    acc_v: float = 0.0
    first: int | None = None
    detail: str = ""


def grade_steps(ref: ReferenceTrajectory, stepped: list[Step], start: int = 0,
                tolerances: Tolerances = TOLERANCES, tally: StepTally | None = None) -> StepTally:
    """Add the residuals of ``stepped[j]`` (one step from reference state start + j) against
    reference state start + j + 1 to ``tally``; the first failing step and what differs."""
    t = tally or StepTally()
    tol = tolerances
    with np.errstate(all="ignore"):
        for j, s in enumerate(stepped):
            k = start + j
            dx = np.linalg.norm(s.x.reshape(-1, 2) - ref.positions[k + 1], axis=1)
            dv = np.linalg.norm(s.v.reshape(-1, 2) - ref.velocities[k + 1], axis=1)
            t.steps += 1
            t.acc_x += float(dx.sum())
            t.acc_v += float(dv.sum())
            mx = float(dx.max()) if len(dx) else 0.0
            mv = float(dv.max()) if len(dv) else 0.0
            t.max_x, t.max_v = nan_max(t.max_x, mx), nan_max(t.max_v, mv)
            if t.first is not None:
                continue
            what = ""
            if not mx < tol.maximum_position:
                what = _particle_off("position", dx, mx, tol.maximum_position, s.x,
                                     ref.positions[k + 1])
            elif not mv < tol.maximum_velocity:
                what = _particle_off("velocity", dv, mv, tol.maximum_velocity, s.v,
                                     ref.velocities[k + 1])
            elif ref.impulses is not None:
                what = _impulse_difference(s.impulses, ref.impulses[k + 1], ref.continuous,
                                           tol.impulse_normal)
            if not what and not (t.acc_x < tol.accumulated_position):
                what = (f"the accumulated position residual reached {t.acc_x:.2g} "
                        f"(tolerance {tol.accumulated_position:.0e})")
            elif not what and not (t.acc_v < tol.accumulated_velocity):
                what = (f"the accumulated velocity residual reached {t.acc_v:.2g} "
                        f"(tolerance {tol.accumulated_velocity:.0e})")
            if what:
                t.first = k
                t.detail = f"step {k} (frame {k} to {k + 1}): {what}"
    return t


def _scene_check(name: str, t: StepTally, error: str | None = None,
                 tolerances: Tolerances = TOLERANCES) -> SceneCheck:
    tol = tolerances
    passed = (error is None and t.first is None and t.acc_x < tol.accumulated_position
              and t.acc_v < tol.accumulated_velocity and t.max_x < tol.maximum_position
              and t.max_v < tol.maximum_velocity)
    return SceneCheck(scene=name, passed=passed, steps=t.steps, max_position_residual=t.max_x,
                      max_velocity_residual=t.max_v, accumulated_position_residual=t.acc_x,
                      accumulated_velocity_residual=t.acc_v, first_failing_step=t.first,
                      detail=t.detail, error=error)


def _failed_scene(name: str, t: StepTally, error: str, at: int | None) -> SceneCheck:
    """A scene the code failed on (``error``) at step ``at`` (None: before any step); a
    residual over its tolerance before that stays the first failing step, with its detail."""
    if t.first is None:
        t.first = at
    return _scene_check(name, t, error)


def check_exercise(exercise: Exercise, code: str, *, pool: WorkerPool | None = None,
                   time_limit: float = DEFAULT_TIME_LIMIT, sandbox: bool = True,
                   references: Mapping[str, ReferenceTrajectory] | None = None,
                   deadline: float | None = None, filename: str = "solution.py") -> CheckReport:
    """Check ``code`` (a module's source) on every scene of ``exercise``.

    ``sandbox``: run it in a worker of ``pool`` (a pool made for the call if None, whose
    requests get ``time_limit`` seconds each: loading the code, one scene's steps); False
    runs it in this process (trusted code only: no limits). ``references``: the reference
    trajectories by scene file name, when already computed (grading many submissions);
    ``deadline``: a ``time.monotonic()`` time after which the scenes left fail unchecked.
    The code's failures are failed scenes with their message, never exceptions; an
    exercise whose reference fails raises ExerciseError.
    """
    own = None
    if sandbox and pool is None:
        from fosssim.sandbox import Limits, WorkerPool
        pool = own = WorkerPool(spare=0, limits=Limits(call_seconds=time_limit))
    try:
        refs = dict(references) if references is not None else \
            reference_trajectories(exercise, pool=pool, sandbox=sandbox)
        return _check(exercise, code, pool, sandbox, refs, deadline, filename)
    finally:
        if own is not None:
            own.close()


def _check(exercise: Exercise, code: str, pool: WorkerPool | None, sandbox: bool,
           refs: dict[str, ReferenceTrajectory], deadline: float | None,
           filename: str) -> CheckReport:
    report = CheckReport(exercise=exercise.name, passed=False)
    runner: CodeRunner | None = None
    try:
        try:
            runner = SandboxRunner(pool, code, filename) if sandbox else \
                LocalRunner(code, filename)  # type: ignore[arg-type]
        except CodeFailure as exc:
            report.scenes = [_failed_scene(s.name, StepTally(), str(exc), None)
                             for s in exercise.scenes]
            return report
        for scene in exercise.scenes:
            ref = refs.get(scene.name)
            if ref is None:
                raise ExerciseError(f"no reference trajectory for scene {scene.name} of "
                                    f"{exercise.name}")
            if deadline is not None and time.monotonic() > deadline:
                report.scenes.append(_failed_scene(
                    scene.name, StepTally(), "time: the check ran past its deadline before "
                    "this scene", None))
                continue
            report.scenes.append(_check_scene(runner, scene, ref))
        report.passed = all(s.passed for s in report.scenes)
        return report
    finally:
        if runner is not None:
            runner.close()


def _check_scene(runner: CodeRunner, scene: Path, ref: ReferenceTrajectory) -> SceneCheck:
    tally = StepTally()
    try:
        steps = runner.load(scene).steps
    except SceneRejected as exc:
        return _failed_scene(scene.name, tally, f"the scene cannot be loaded with this code: "
                             f"{exc}", None)
    except CodeFailure as exc:
        return _failed_scene(scene.name, tally, str(exc), 0)
    if steps != ref.steps:
        return _failed_scene(scene.name, tally, f"the scene takes {steps} steps with this "
                             f"code, {ref.steps} with the reference", None)
    try:
        stepped = runner.step_from(ref.x[:-1], ref.v[:-1], 0)
    except CodeFailure as exc:
        grade_steps(ref, exc.steps, 0, tally=tally)
        return _failed_scene(scene.name, tally, str(exc), len(exc.steps))
    grade_steps(ref, stepped, 0, tally=tally)
    return _scene_check(scene.name, tally)


def describe_report(report: CheckReport) -> str:
    """The report as the command line prints it: a table of scenes, details, the verdict."""
    rows = [("scene", "result", "steps", "max |dx|", "max |dv|", "sum |dx|", "sum |dv|",
             "first failing step")]
    for s in report.scenes:
        rows.append((s.scene, "PASS" if s.passed else "FAIL", str(s.steps),
                     f"{s.max_position_residual:.2e}", f"{s.max_velocity_residual:.2e}",
                     f"{s.accumulated_position_residual:.2e}",
                     f"{s.accumulated_velocity_residual:.2e}",
                     "-" if s.first_failing_step is None else str(s.first_failing_step)))
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    for s in report.scenes:
        if s.error:
            lines.append(f"{s.scene}: {s.error}")
        if s.detail and not s.passed:
            lines.append(f"{s.scene}: {s.detail}")
    passed = sum(s.passed for s in report.scenes)
    lines.append(f"{report.exercise}: {passed}/{len(report.scenes)} scenes pass: "
                 + ("PASS" if report.passed else "FAIL"))
    return "\n".join(lines)

