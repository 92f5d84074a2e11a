"""Studies of integrators: measured convergence order and the largest stable dt.

Two pure functions over a :class:`~fosssim.scene.Scene` and a
:class:`~fosssim.catalogue.Catalogue`; they run the scene many times and
return plain records (no I/O, no drawing):

``convergence(scene, ...) -> ConvergenceResult``
    For each integrator, runs the scene to ``end_time`` at dt, dt/2, dt/4, ...
    (``levels`` of them, or the ``dts`` given) and measures the error at the end
    time against a fine reference. **Error norm**: the largest Euclidean distance,
    over particles, between the run's and the reference's positions at the end
    time (length units of the scene). **Reference** (``reference=``):

    - ``"rk4"`` (the default for scenes without collision handling): the classical
      fourth-order Runge-Kutta method on x' = v, v' = F(x, v) / m (the rows of fixed
      particles feel no force, as in every built-in integrator), at half the finest dt.
      One reference serves every integrator; its error is O(dt^4), far below the
      first-order errors measured.
    - ``"fine"`` (the default with collisions, where RK4 would ignore them): the same
      integrator at the finest dt / 2**reference_levels (16 times smaller by default).

    **Measured order**: the least-squares slope of log(error) against log(dt) over the
    ``fit_points`` finest levels (3 by default) whose error is finite and above
    round-off (1e-14 relative to the scene's size): the finest points are the ones
    nearest the asymptotic regime. Local orders (log2 of the ratio of consecutive
    errors, for halvings) are also given.

``stability(scene, ..., integrator, dt_lo, dt_hi) -> StabilityResult``
    The largest stable dt by bisection (in log dt) between ``dt_lo`` (which must be
    stable) and ``dt_hi`` (which must not be). **Blow-up criterion**, checked after
    every step of a run to ``end_time`` (default: the scene's duration): the run is
    unstable if x or v stops being finite, if the integrator fails (Newton does not
    converge), or if the total energy drifts from its initial value by more than
    ``energy_factor`` times the initial energy scale:
    ``|E(t) - E(0)| > energy_factor * max(K(0) + |U(0)|, energy_floor)``
    (K kinetic, U potential energy). The bisection stops when dt_hi / dt_lo < 1 + rtol.

Both take ``progress(done, stage)`` (done: fraction 0..1 of the work, stage: a line
of text) and ``cancel`` (a ``threading.Event`` or a callable returning True to stop),
checked between runs and every ``_CHECK_EVERY`` steps within one: a cancelled study
raises :class:`StudyCancelled`.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from fosssim.catalogue import Catalogue
from fosssim.scene import Scene, SceneError, validate
from fosssim.simulation import Simulation
from fosssim.system import System

__all__ = [
    "ConvergencePoint", "IntegratorConvergence", "ConvergenceResult", "StabilityRun",
    "StabilityResult", "StudyCancelled", "StudyError", "convergence", "stability",
    "measured_order", "ERROR_NORM", "BLOWUP_CRITERION",
]

FloatArray = NDArray[np.float64]
Progress = Callable[[float, str], None]
Cancel = threading.Event | Callable[[], bool] | None
Reference = Literal["auto", "rk4", "fine"]

ERROR_NORM = "max over particles of |x_i(T) - x_ref_i(T)| (Euclidean position error at the end time)"
BLOWUP_CRITERION = ("unstable if x or v becomes non-finite, the integrator fails, or "
                    "|E(t) - E(0)| > {k:g} * max(K(0) + |U(0)|, {floor:g}) at any step up to "
                    "t = {end:g} s")

# Steps between two looks at the cancel flag inside one run.
_CHECK_EVERY = 256
# Errors below this (relative to the scene's size) are round-off: not fitted.
_ROUNDOFF = 1e-14


class StudyCancelled(Exception):
    """The study was cancelled (its cancel flag was set) before it ended."""


class StudyError(ValueError):
    """A study that cannot be run as asked (bad integrator, dt, levels, end time...)."""


# ---------------------------------------------------------------------------
# records


@dataclass(frozen=True)
class ConvergencePoint:
    """One run of a dt sweep: ``error`` is NaN where the run blew up or failed."""

    dt: float
    steps: int
    error: float
    failure: str = ""


@dataclass
class IntegratorConvergence:
    """The sweep of one integrator, finest dt last.

    ``order``: the measured order (None when fewer than two points can be fitted);
    ``fitted``: indices into ``points`` of the points the slope was fitted over;
    ``local_orders[k]``: log(e_k / e_{k+1}) / log(dt_k / dt_{k+1}) (NaN where undefined).
    """

    integrator: str
    points: list[ConvergencePoint]
    order: float | None
    fitted: list[int]
    local_orders: list[float]


@dataclass
class ConvergenceResult:
    """What :func:`convergence` measured, with the rules it used stated."""

    end_time: float
    reference: str            # how the reference was computed, in words
    norm: str = ERROR_NORM
    fit_rule: str = ""
    integrators: list[IntegratorConvergence] = field(default_factory=list)

    def rows(self) -> list[tuple[str, float, int, float, float | None]]:
        """(integrator, dt, steps, error, order) per integrator and dt, as the CSV has them."""
        return [(ic.integrator, p.dt, p.steps, p.error, ic.order)
                for ic in self.integrators for p in ic.points]

    def order_of(self, integrator: str) -> float | None:
        for ic in self.integrators:
            if ic.integrator == integrator:
                return ic.order
        raise KeyError(integrator)


@dataclass(frozen=True)
class StabilityRun:
    """One run of the bisection: whether dt was stable, and if not why and at which step."""

    dt: float
    stable: bool
    reason: str = ""
    step: int | None = None   # the step where the criterion was met


@dataclass
class StabilityResult:
    """What :func:`stability` found.

    ``largest_stable_dt``: the largest dt found stable (None if ``dt_lo`` already blew up);
    ``smallest_unstable_dt``: the smallest dt found unstable (None if ``dt_hi`` was stable:
    then the integrator was stable over the whole range tried).
    """

    integrator: str
    criterion: str
    dt_lo: float
    dt_hi: float
    largest_stable_dt: float | None
    smallest_unstable_dt: float | None
    runs: list[StabilityRun] = field(default_factory=list)

    @property
    def summary(self) -> str:
        if self.largest_stable_dt is None:
            first = self.runs[0] if self.runs else None
            return (f"unstable already at dt_lo = {self.dt_lo:g}"
                    + (f" ({first.reason})" if first and first.reason else ""))
        if self.smallest_unstable_dt is None:
            return f"stable at every dt tried, up to dt_hi = {self.dt_hi:g}"
        return (f"largest stable dt {self.largest_stable_dt:.6g} "
                f"(unstable at {self.smallest_unstable_dt:.6g})")


# ---------------------------------------------------------------------------
# helpers


def _cancel_check(cancel: Cancel) -> Callable[[], bool]:
    if cancel is None:
        return lambda: False
    if isinstance(cancel, threading.Event):
        return cancel.is_set
    if callable(cancel):
        return cancel
    raise TypeError(f"cancel must be a threading.Event or a callable, got {cancel!r}")


def _with(scene: Scene, integrator: str, dt: float) -> Scene:
    """The scene with another integrator and dt (everything else shared, not copied)."""
    return scene.model_copy(update={"integrator": scene.integrator.model_copy(
        update={"type": integrator, "dt": dt})})


def _steps_for(end_time: float, dt: float) -> int:
    """Steps of dt that reach end_time exactly (to 1e-9 of a step), else StudyError."""
    n = end_time / dt
    steps = round(n)
    if steps < 1 or abs(n - steps) > 1e-9 * max(1.0, n):
        raise StudyError(f"dt = {dt:g} does not divide the end time {end_time:g} s into whole "
                         f"steps ({n:.6g}); choose an end time that is a multiple of dt")
    return steps


def _check_integrators(integrators: Sequence[str], catalogue: Catalogue) -> None:
    known = catalogue.integrator_names()
    if not integrators:
        raise StudyError("no integrator to study; choose at least one of " + ", ".join(known))
    for name in integrators:
        if name not in known:
            raise StudyError(f"unknown integrator '{name}'; expected one of {', '.join(known)}")


def _scene_scale(system: System) -> float:
    """A length of the scene (its extent, at least 1), for the round-off floor of errors."""
    x = system.x0.reshape(-1, 2)
    if x.size == 0:
        return 1.0
    return max(1.0, float(np.ptp(x, axis=0).max()))


def _position_error(x: FloatArray, x_ref: FloatArray) -> float:
    """Max over particles of the Euclidean distance; NaN if either is not finite."""
    if not (np.isfinite(x).all() and np.isfinite(x_ref).all()):
        return math.nan
    d = (x - x_ref).reshape(-1, 2)
    return float(np.sqrt((d * d).sum(axis=1)).max(initial=0.0))


def _checked_steps(steps: int, stop: Callable[[], bool],
                   tick: Callable[[int], None]) -> Iterator[int]:
    """0..steps-1; every _CHECK_EVERY steps, before step k, StudyCancelled if ``stop()``
    says so, else ``tick(k)`` (the loop's caller says ``tick(steps)`` at its end)."""
    for k in range(steps):
        if k % _CHECK_EVERY == 0:
            if stop():
                raise StudyCancelled()
            tick(k)
        yield k


def _run(scene: Scene, catalogue: Catalogue | None, steps: int, stop: Callable[[], bool],
         tick: Callable[[int], None]) -> FloatArray:
    """x after ``steps`` steps of the scene (as its integrator and dt say)."""
    sim = Simulation(scene, catalogue)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for _ in _checked_steps(steps, stop, tick):
            sim.step()
            if sim.diverged_at is not None:
                break
    tick(steps)
    return sim.x


def rk4_positions(system: System, steps: int, dt: float, stop: Callable[[], bool] = lambda: False,
                  tick: Callable[[int], None] = lambda k: None) -> FloatArray:
    """x (2N,) after ``steps`` classical RK4 steps of x' = v, v' = F(x, v)/m from x0, v0.

    The reference of the convergence study: fourth order, so its own error is negligible
    next to the first-order errors it measures. Fixed particles feel no force
    (``System.force`` zeroes their rows), as in the built-in integrators.
    """
    x, v = system.x0.copy(), system.v0.copy()
    m = system.m

    def acc(x: FloatArray, v: FloatArray) -> FloatArray:
        return system.force(x, v) / m

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for _ in _checked_steps(steps, stop, tick):
            a1 = acc(x, v)
            x2, v2 = x + 0.5 * dt * v, v + 0.5 * dt * a1
            a2 = acc(x2, v2)
            x3, v3 = x + 0.5 * dt * v2, v + 0.5 * dt * a2
            a3 = acc(x3, v3)
            x4, v4 = x + dt * v3, v + dt * a3
            a4 = acc(x4, v4)
            x = x + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v = v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            if not np.isfinite(x).all():
                break
    tick(steps)
    return x


def measured_order(dts: Sequence[float], errors: Sequence[float], fit_points: int = 3,
                   floor: float = 0.0) -> tuple[float | None, list[int]]:
    """(slope of log error vs log dt over the finest usable points, their indices).

    Usable: finite and > ``floor``. ``dts`` in any order; the ``fit_points`` smallest
    usable dts are fitted (all usable ones if fewer); None when fewer than two.
    """
    usable = [k for k, e in enumerate(errors) if math.isfinite(e) and e > floor]
    usable.sort(key=lambda k: dts[k])
    chosen = sorted(usable[:max(2, fit_points)], key=lambda k: -dts[k])
    if len(chosen) < 2:
        return None, chosen
    lx = np.log([dts[k] for k in chosen])
    ly = np.log([errors[k] for k in chosen])
    slope = float(np.polyfit(lx, ly, 1)[0])
    return slope, chosen


def _local_orders(dts: Sequence[float], errors: Sequence[float]) -> list[float]:
    out = []
    for k in range(len(dts) - 1):
        e0, e1 = errors[k], errors[k + 1]
        if all(math.isfinite(e) and e > 0 for e in (e0, e1)) and dts[k] != dts[k + 1]:
            out.append(math.log(e0 / e1) / math.log(dts[k] / dts[k + 1]))
        else:
            out.append(math.nan)
    return out


# ---------------------------------------------------------------------------
# convergence


def convergence(scene: Scene, catalogue: Catalogue | None = None,
                integrators: Sequence[str] | None = None, *,
                dts: Sequence[float] | None = None, levels: int = 5,
                end_time: float | None = None, reference: Reference = "auto",
                reference_levels: int = 4, fit_points: int = 3,
                progress: Progress | None = None, cancel: Cancel = None) -> ConvergenceResult:
    """Errors at ``end_time`` of dt sweeps, and the measured order, per integrator.

    ``integrators``: names in ``catalogue`` (default: the scene's own). ``dts``: the
    time steps (default: the scene's dt halved ``levels - 1`` times, dt first); each
    must divide ``end_time`` (default: the scene's duration) into whole steps.
    ``reference``: "rk4", "fine" or "auto" (rk4 unless the scene has collision
    handling); see the module's docstring. Raises StudyError for a study that cannot
    be run, SceneError for a scene that cannot, StudyCancelled when cancelled.
    """
    catalogue = catalogue if catalogue is not None else Catalogue.builtin()
    scene = validate(scene, catalogue)
    names = list(integrators) if integrators else [scene.integrator.type]
    _check_integrators(names, catalogue)
    end = scene.duration if end_time is None else float(end_time)
    if not (math.isfinite(end) and end > 0):
        raise StudyError(f"the end time must be a number > 0 s, got {end_time!r}")
    if dts is None:
        if not (isinstance(levels, int) and 2 <= levels <= 12):
            raise StudyError(f"levels must be a whole number from 2 to 12, got {levels!r}")
        dts = [scene.integrator.dt / 2 ** k for k in range(levels)]
    dts = sorted((float(d) for d in dts), reverse=True)
    if len(dts) < 2 or any(not (math.isfinite(d) and d > 0) for d in dts):
        raise StudyError(f"a dt sweep needs at least two time steps > 0, got {dts!r}")
    steps = [_steps_for(end, d) for d in dts]
    if reference not in ("auto", "rk4", "fine"):
        raise StudyError(f"reference must be 'auto', 'rk4' or 'fine', got {reference!r}")
    has_collisions = scene.collision_type != "none"
    if reference == "auto":
        reference = "fine" if has_collisions else "rk4"
    if reference == "rk4" and has_collisions:
        raise StudyError("the RK4 reference ignores collisions; this scene has collision "
                         "handling: use reference 'fine' (the same integrator at a finer dt)")
    if not (isinstance(reference_levels, int) and 1 <= reference_levels <= 8):
        raise StudyError(f"reference_levels must be a whole number from 1 to 8, got {reference_levels!r}")

    stop = _cancel_check(cancel)
    report = progress or (lambda done, stage: None)
    ref_factor = 2 if reference == "rk4" else 2 ** reference_levels
    ref_steps = steps[-1] * ref_factor
    ref_dt = dts[-1] / ref_factor
    # Work in steps (an RK4 step costs four force evaluations: counted as four).
    per_integrator = sum(steps) + (ref_steps if reference == "fine" else 0)
    total = per_integrator * len(names) + (4 * ref_steps if reference == "rk4" else 0)
    done = 0

    def ticker(base: int, weight: int, stage: str) -> Callable[[int], None]:
        def tick(k: int) -> None:
            report(min(1.0, (base + weight * k) / total), stage)
        return tick

    system = System(scene, catalogue)
    floor = _ROUNDOFF * _scene_scale(system)
    if reference == "rk4":
        described = f"classical RK4 at dt = {ref_dt:g} (half the finest dt), one for all integrators"
        x_ref_shared = rk4_positions(system, ref_steps, ref_dt, stop,
                                     ticker(0, 4, f"reference: RK4, {ref_steps} steps"))
        done += 4 * ref_steps
    else:
        described = (f"the same integrator at dt = {ref_dt:g} "
                     f"(the finest dt / {ref_factor})")
        x_ref_shared = None

    result = ConvergenceResult(
        end_time=end, reference=described,
        fit_rule=(f"least-squares slope of log(error) vs log(dt) over the {fit_points} finest "
                  f"dts with a finite error above round-off ({floor:.1e})"))
    for name in names:
        if x_ref_shared is None:
            x_ref = _run(_with(scene, name, ref_dt), catalogue, ref_steps, stop,
                         ticker(done, 1, f"{name}: reference, {ref_steps} steps"))
            done += ref_steps
        else:
            x_ref = x_ref_shared
        points: list[ConvergencePoint] = []
        for dt, n in zip(dts, steps):
            failure = ""
            try:
                x = _run(_with(scene, name, dt), catalogue, n, stop,
                         ticker(done, 1, f"{name}: dt = {dt:g}, {n} steps"))
                err = _position_error(x, x_ref)
                if not math.isfinite(err):
                    failure = "the state became infinite or NaN"
            except (StudyCancelled, SceneError):
                raise
            except Exception as exc:  # an integrator's own failure (Newton): a point lost
                err, failure = math.nan, f"{type(exc).__name__}: {exc}"
            done += n
            points.append(ConvergencePoint(dt, n, err, failure))
        errs = [p.error for p in points]
        order, fitted = measured_order(dts, errs, fit_points, floor)
        result.integrators.append(IntegratorConvergence(name, points, order, fitted,
                                                        _local_orders(dts, errs)))
    report(1.0, "done")
    return result


# ---------------------------------------------------------------------------
# stability


def _blows_up(scene: Scene, catalogue: Catalogue | None, end: float, k: float, floor: float,
              stop: Callable[[], bool]) -> StabilityRun:
    """One run of the scene (with its integrator and dt) against the blow-up criterion."""
    dt = scene.integrator.dt
    steps = max(1, math.ceil(end / dt - 1e-9))
    sim = Simulation(scene, catalogue)
    e0 = sim.kinetic_energy() + sim.potential_energy()
    bound = k * max(sim.kinetic_energy() + abs(sim.potential_energy()), floor)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for s in range(1, steps + 1):
            if s % _CHECK_EVERY == 0 and stop():
                raise StudyCancelled()
            try:
                sim.step()
            except SceneError:
                raise
            except Exception as exc:  # Newton not converging is a blow-up of its own
                return StabilityRun(dt, False, f"{type(exc).__name__}: {exc}", s)
            if sim.diverged_at is not None:
                return StabilityRun(dt, False, "the state became infinite or NaN", s)
            e = sim.kinetic_energy() + sim.potential_energy()
            if not math.isfinite(e):
                return StabilityRun(dt, False, "the energy became infinite or NaN", s)
            if abs(e - e0) > bound:
                return StabilityRun(dt, False, f"|E - E0| = {abs(e - e0):.3g} > {bound:.3g} "
                                    f"at t = {sim.t:.4g} s", s)
    return StabilityRun(dt, True)


def stability(scene: Scene, catalogue: Catalogue | None = None, integrator: str | None = None,
              dt_lo: float | None = None, dt_hi: float | None = None, *,
              end_time: float | None = None, energy_factor: float = 100.0,
              energy_floor: float = 1e-12, rtol: float = 1e-3, max_steps: int = 2_000_000,
              progress: Progress | None = None, cancel: Cancel = None) -> StabilityResult:
    """The largest stable dt of ``integrator`` on the scene, by bisection in log dt.

    ``dt_lo`` (default: the scene's dt / 8) and ``dt_hi`` (default: the end time, i.e.
    a single step) bracket the search; ``end_time`` defaults to the scene's duration.
    The criterion is the module docstring's; ``max_steps`` bounds the run at ``dt_lo``.
    """
    catalogue = catalogue if catalogue is not None else Catalogue.builtin()
    scene = validate(scene, catalogue)
    name = integrator or scene.integrator.type
    _check_integrators([name], catalogue)
    end = scene.duration if end_time is None else float(end_time)
    if not (math.isfinite(end) and end > 0):
        raise StudyError(f"the end time must be a number > 0 s, got {end_time!r}")
    lo = scene.integrator.dt / 8 if dt_lo is None else float(dt_lo)
    hi = end if dt_hi is None else float(dt_hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise StudyError(f"need 0 < dt_lo < dt_hi, got dt_lo = {lo!r}, dt_hi = {hi!r}")
    if end / lo > max_steps:
        raise StudyError(f"a run at dt_lo = {lo:g} to t = {end:g} s takes {math.ceil(end / lo)} "
                         f"steps, more than the limit of {max_steps}; raise dt_lo or shorten "
                         "the end time")
    if not (math.isfinite(energy_factor) and energy_factor > 0):
        raise StudyError(f"energy_factor must be > 0, got {energy_factor!r}")
    if not (math.isfinite(rtol) and 0 < rtol < 1):
        raise StudyError(f"rtol must be between 0 and 1, got {rtol!r}")
    stop = _cancel_check(cancel)
    report = progress or (lambda done, stage: None)
    criterion = BLOWUP_CRITERION.format(k=energy_factor, floor=energy_floor, end=end)
    out = StabilityResult(name, criterion, lo, hi, None, None)
    iterations = max(1, math.ceil(math.log(math.log(hi / lo) / math.log1p(rtol), 2))) + 2

    def trial(dt: float) -> StabilityRun:
        if stop():
            raise StudyCancelled()
        report(min(0.99, len(out.runs) / iterations), f"{name}: trying dt = {dt:.6g}")
        run = _blows_up(_with(scene, name, dt), catalogue, end, energy_factor, energy_floor, stop)
        out.runs.append(run)
        return run

    if not trial(lo).stable:
        report(1.0, "done")
        return out
    if trial(hi).stable:
        out.largest_stable_dt = hi
        report(1.0, "done")
        return out
    while hi / lo > 1 + rtol:
        mid = math.sqrt(lo * hi)
        if trial(mid).stable:
            lo = mid
        else:
            hi = mid
    out.largest_stable_dt, out.smallest_unstable_dt = lo, hi
    report(1.0, "done")
    return out
