"""Compare runs: one scene run as 2 to 4 variants (integrator and/or dt) in lock-step.

A :class:`Comparison` holds one stepper per variant (a
:class:`~fosssim.server.stepping.LocalStepper` over the built-ins, or, when the
session runs the user's code, a :class:`~fosssim.sandbox.SandboxRun` of its own
per variant: each in its own worker) and is stepped by the session in its
thread, through the same calls as a single run's stepper (``advance``,
``reset``, ``step_index``, ``num_steps``).

Time: the comparison counts *reference steps*, steps of the largest dt of its
variants (``dt``). After reference step K every running variant has been
brought to its own step ``floor(K * dt / dt_v)`` (at the end of the scene's
duration, to its last step), so each frame shows every variant at the same
time (to within its own dt), and every variant takes at least one step a frame
(``COMPARE_DT_RATIO_MAX`` bounds how many).

Frames: each run's frame, unchanged, after an 8-byte prefix naming the
variant (``protocol.pack_variant_prefix``). A variant that fails (its state
became NaN or infinite, its integrator raised, the user's code failed or hit
a limit) keeps the frames computed before the failure, is told once as a
``variant_failed`` message (:meth:`Comparison.take_news`) and takes no more
steps; the others go on. A reset starts every variant again, failed ones too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from fosssim.catalogue import Catalogue
from fosssim.io.json import scene_from_dict
from fosssim.sandbox import CodeFailed, SandboxRun, WorkerPool
from fosssim.scene import Scene, SceneError
from fosssim.server import protocol as P
from fosssim.server.stepping import LocalStepper, SimulationFailed, Stepper

__all__ = ["CodeSource", "CompareRefused", "Comparison", "VariantRun", "start_comparison",
           "variant_label", "target_step"]

# A variant's target step is floor(K dt_ref / dt_v); the ratio of two floats that should
# be a whole number may come out a hair below it.
_ROUNDING = 1e-9


class CompareRefused(Exception):
    """A comparison cannot start; the message says why, for the page."""


@dataclass(frozen=True)
class CodeSource:
    """The user's module the session runs: each variant starts it in a worker of its own."""

    pool: Callable[[], WorkerPool]
    source: str
    filename: str


def variant_label(integrator: str, dt: float) -> str:
    """How the legend names a variant: ``"symplectic-euler, dt=0.01"``."""
    return f"{integrator}, dt={dt:g}"


def target_step(ref_step: int, ref_num_steps: int, dt_ref: float, dt: float,
                num_steps: int) -> int:
    """The variant's own step at reference step ``ref_step`` (pure).

    ``dt_ref``, ``dt`` in seconds; ``num_steps``: the variant's steps of the scene's
    duration, which it reaches exactly at the comparison's last reference step.
    """
    if ref_step >= ref_num_steps:
        return num_steps
    return min(num_steps, math.floor(ref_step * dt_ref / dt + _ROUNDING))


@dataclass
class VariantRun:
    """One variant: its stepper and, once it failed, why."""

    index: int
    integrator: str
    dt: float
    stepper: Stepper
    failure: str | None = None
    problem: dict[str, Any] | None = None  # CodeProblem fields, for the user's code
    news: bool = False  # failed since the page was last told

    @property
    def label(self) -> str:
        return variant_label(self.integrator, self.dt)

    @property
    def running(self) -> bool:
        return self.failure is None

    def fail(self, message: str, problem: dict[str, Any] | None = None) -> None:
        self.failure, self.problem, self.news = message, problem, True

    def close(self) -> None:
        if isinstance(self.stepper, SandboxRun):
            self.stepper.close()


@dataclass
class Comparison:
    """2 to 4 variants of one scene, stepped together (see the module's comment)."""

    runs: list[VariantRun]
    n: int
    triangles: int
    dt: float = field(init=False)  # the largest dt: what reference steps count
    ref_num_steps: int = field(init=False)
    step_index: int = 0  # reference steps taken

    def __post_init__(self) -> None:
        self.dt = max(r.dt for r in self.runs)
        self.ref_num_steps = max(
            math.ceil(r.stepper.num_steps * r.dt / self.dt - _ROUNDING) for r in self.runs)

    # --- what the session's play loop reads ---------------------------------------------
    @property
    def num_steps(self) -> int:
        """Reference steps of the duration; once every variant has failed, where it stands
        (so that playing stops there)."""
        return self.ref_num_steps if any(r.running for r in self.runs) else self.step_index

    def info(self) -> P.CompareLoadedMessage:
        return P.CompareLoadedMessage(
            variants=[P.VariantInfo(index=r.index, label=r.label, integrator=r.integrator,
                                    dt=r.dt, num_steps=r.stepper.num_steps) for r in self.runs],
            n=self.n, triangles=self.triangles, dt=self.dt, num_steps=self.ref_num_steps)

    # --- stepping (in the session's thread) ----------------------------------------------
    def advance(self, steps: int, every: int) -> list[bytes]:
        """Take ``steps`` reference steps (fewer at the end of the duration); after every
        ``every``-th one (and the last) a frame of each variant that still runs."""
        steps = min(steps, self.ref_num_steps - self.step_index)
        every = max(1, every)
        frames: list[bytes] = []
        taken = 0
        while taken < steps and any(r.running for r in self.runs):
            chunk = min(every, steps - taken)
            taken += chunk
            self.step_index += chunk
            for run in self.runs:
                if run.running:
                    frames += self._bring(run)
        return frames

    def _bring(self, run: VariantRun) -> list[bytes]:
        """Step ``run`` to the current reference step; its frame (or those before a failure)."""
        s = run.stepper
        target = target_step(self.step_index, self.ref_num_steps, self.dt, run.dt, s.num_steps)
        count = target - s.step_index
        if count <= 0:
            return []
        try:
            return self._tag(run, s.advance(count, count))
        except SimulationFailed as exc:
            run.fail(str(exc))
            return self._tag(run, exc.frames)
        except CodeFailed as exc:
            run.fail(_code_message(exc.problem), exc.problem)
            return self._tag(run, exc.frames)
        except SceneError as exc:
            run.fail("; ".join(p.message for p in exc.problems))
            return []

    def frames(self) -> list[bytes]:
        """The current frame of every variant that runs (frame 0 after a start or reset)."""
        out: list[bytes] = []
        for run in self.runs:
            if not run.running:
                continue
            try:
                out += self._tag(run, [run.stepper.frame()])
            except CodeFailed as exc:
                run.fail(_code_message(exc.problem), exc.problem)
        return out

    def reset(self) -> None:
        """Every variant back to step 0, failed ones too (a lost worker stays failed)."""
        self.step_index = 0
        for run in self.runs:
            run.failure = run.problem = None
            run.news = False
            try:
                run.stepper.reset()
            except CodeFailed as exc:
                run.fail(_code_message(exc.problem), exc.problem)
            except SimulationFailed as exc:
                run.fail(str(exc))

    @staticmethod
    def _tag(run: VariantRun, frames: list[bytes]) -> list[bytes]:
        prefix = P.pack_variant_prefix(run.index)
        return [prefix + f for f in frames]

    # --- what the page is told -----------------------------------------------------------
    def take_news(self) -> list[P.VariantFailedMessage]:
        """A ``variant_failed`` for each variant that failed since the last call."""
        out = []
        for run in self.runs:
            if run.news and run.failure is not None:
                run.news = False
                problem = P.CodeProblem.model_validate(run.problem) if run.problem else None
                out.append(P.VariantFailedMessage(variant=run.index, message=run.failure,
                                                  step=run.stepper.step_index, problem=problem))
        return out

    def take_output(self) -> str:
        """What the user's code printed in the variants' workers, each line after its label."""
        parts = []
        for run in self.runs:
            if isinstance(run.stepper, SandboxRun):
                text = run.stepper.take_output()
                if text:
                    parts += [f"[{run.label}] {line}\n" for line in text.splitlines()]
        return "".join(parts)

    def close(self) -> None:
        """End the variants' workers (nothing to end for built-in runs)."""
        for run in self.runs:
            run.close()


def _code_message(problem: dict[str, Any]) -> str:
    line = problem.get("line")
    where = f" (line {line})" if line else ""
    during = problem.get("during")
    return f"{problem.get('message', 'the code failed')}{where}" + (f", {during}" if during else "")


def start_comparison(data: dict[str, Any], scene: Scene, variants: list[P.Variant],
                     catalogue: Catalogue, code: CodeSource | None) -> Comparison:
    """(In the session's thread.) The variants of the session's scene, each at frame 0.

    ``data``: the scene as the page sent it; ``scene``: as it was read (for the
    integrator and dt a variant leaves out). CompareRefused, saying which variant
    and why, when one cannot run; nothing is left running then.
    """
    if not P.COMPARE_MIN <= len(variants) <= P.COMPARE_MAX:
        raise CompareRefused(f"compare runs takes {P.COMPARE_MIN} to {P.COMPARE_MAX} variants, "
                             f"not {len(variants)}")
    chosen = [(v.integrator or scene.integrator.type, v.dt or scene.integrator.dt)
              for v in variants]
    dts = [dt for _, dt in chosen]
    if max(dts) / min(dts) > P.COMPARE_DT_RATIO_MAX:
        raise CompareRefused(
            f"the time steps differ too much (dt from {min(dts):g} to {max(dts):g} s): the "
            f"largest may be at most {P.COMPARE_DT_RATIO_MAX:g} times the smallest, so that "
            f"every run keeps up with the others")
    runs: list[VariantRun] = []
    try:
        for index, (integrator, dt) in enumerate(chosen):
            vdata = {**data, "integrator": {**(data.get("integrator") or {}),
                                            "type": integrator, "dt": dt}}
            label = variant_label(integrator, dt)
            try:
                stepper = _stepper(vdata, catalogue, code)
            except SceneError as exc:
                raise CompareRefused(f"run {index + 1} ({label}): "
                                     + "; ".join(p.message for p in exc.problems)) from None
            except CodeFailed as exc:
                raise CompareRefused(f"run {index + 1} ({label}): the code could not start: "
                                     + _code_message(exc.problem)) from None
            runs.append(VariantRun(index, integrator, dt, stepper))
        sizes = {(r.stepper.n, len(r.stepper.triangles)) for r in runs}
        if len(sizes) != 1:  # the user's code could make scenes of their own sizes
            raise CompareRefused("the runs do not have the same particles: "
                                 + ", ".join(f"{r.label}: {r.stepper.n}" for r in runs))
    except BaseException:
        for r in runs:
            r.close()
        raise
    ((n, triangles),) = sizes
    return Comparison(runs, n, triangles)


def _stepper(data: dict[str, Any], catalogue: Catalogue, code: CodeSource | None) -> Stepper:
    if code is None:
        scene = scene_from_dict(data, catalogue=catalogue)
        if not isinstance(scene, Scene):
            raise CompareRefused("compare runs is for particle systems")
        return LocalStepper(scene, catalogue)
    run = SandboxRun(code.pool(), code.source, code.filename)
    try:
        run.load_scene(data)
    except BaseException:
        run.close()
        raise
    return run
