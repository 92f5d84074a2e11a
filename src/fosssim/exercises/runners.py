"""Where an exercise's code runs: a user's (or a reference.py's) module, in the sandbox or in
this process, behind one small interface.

A :class:`CodeRunner` loads a scene and then either runs it from its initial state
(:meth:`CodeRunner.run`, for a reference trajectory) or takes one step from each of a list
of states (:meth:`CodeRunner.step_from`, for the per-step check). A failure of the code
becomes :class:`CodeFailure` with the message at its line (``CodeProblem`` fields); the
states computed before it are kept.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from fosssim.impulse import Impulse

if TYPE_CHECKING:
    from fosssim.sandbox import SandboxRun, WorkerPool
    from fosssim.simulation import Simulation
    from fosssim.usercode import UserCode

__all__ = ["SceneInfo", "Step", "CodeFailure", "CodeRunner", "LocalRunner", "SandboxRunner",
           "problem_text", "BUILTIN"]

FloatArray = NDArray[np.float64]

BUILTIN = None
"""The ``source`` of the built-ins' runner (the reference when a folder has no reference.py)."""

# Steps asked of the sandbox in one request when a reference runs from its initial state.
_RUN_BATCH = 500


@dataclass(frozen=True)
class SceneInfo:
    """What a loaded scene says about its run: steps, dt, whether impulses are recorded,
    and whether they are compared with their normals (continuous-time)."""

    steps: int
    dt: float
    records_impulses: bool
    continuous: bool


@dataclass
class Step:
    """The state after one step: flat ``x``, ``v`` (2N,) and the step's impulses."""

    x: FloatArray
    v: FloatArray
    impulses: list[Impulse] = field(default_factory=list)


def problem_text(problem: dict[str, Any]) -> str:
    """A code problem in one line: ``line 14: ZeroDivisionError: ... (during step 3)``."""
    message = str(problem.get("message") or "the code failed")
    line = problem.get("line")
    during = problem.get("during")
    text = f"line {line}: {message}" if line else message
    return f"{text} (during {during})" if during else text


class CodeFailure(Exception):
    """The code failed or hit a limit; ``steps`` holds what it computed before."""

    def __init__(self, problem: dict[str, Any], steps: list[Step] | None = None,
                 alive: bool = True):
        super().__init__(problem_text(problem))
        self.problem = problem
        self.steps = steps or []
        self.alive = alive


class SceneRejected(Exception):
    """The scene cannot be loaded with this code (its forces' declarations differ, say)."""


class CodeRunner(Protocol):
    def load(self, scene_path: Path) -> SceneInfo:
        """Load a scene file (read with this code's catalogue)."""
        ...

    def run(self, steps: int) -> list[Step]:
        """Frame 0 and ``steps`` steps from the scene's initial state."""
        ...

    def step_from(self, xs: FloatArray, vs: FloatArray, start: int) -> list[Step]:
        """One step from each of the states ``xs``, ``vs`` ((K, 2N)); K results."""
        ...

    def close(self) -> None: ...


class LocalRunner:
    """The built-ins (``source`` None) or a trusted module, run in this process."""

    def __init__(self, source: str | None, filename: str = "solution.py"):
        from fosssim.catalogue import Catalogue
        self.filename = filename
        self.code: UserCode | None = None
        self.sim: Simulation | None = None
        if source is None:
            self.catalogue = Catalogue.builtin()
            return
        from fosssim.usercode import load_user_code, problem_of
        try:
            self.code = load_user_code(source, filename)
        except BaseException as exc:  # noqa: BLE001 - the module's own failure, at its line
            raise CodeFailure(problem_of(exc, filename, "loading the code")) from None
        self.catalogue = self.code.catalogue

    def load(self, scene_path: Path) -> SceneInfo:
        from fosssim.io import load_scene
        from fosssim.scene import SceneError
        from fosssim.simulation import Simulation
        from fosssim.usercode import problem_of
        try:
            scene = load_scene(scene_path, None, self.catalogue)
            self.sim = Simulation(scene, self.catalogue)  # type: ignore[arg-type]
        except SceneError as exc:
            raise SceneRejected(str(exc)) from None
        except BaseException as exc:  # noqa: BLE001 - a user's force failed while built
            raise CodeFailure(problem_of(exc, self.filename,
                                         "building the scene's forces")) from None
        s = self.sim.scene
        return SceneInfo(self.sim.num_steps, float(s.integrator.dt), bool(s.records_impulses),
                         s.collision_type == "continuous-time")

    def _fail(self, exc: BaseException, k: int, done: list[Step]) -> CodeFailure:
        from fosssim.usercode import problem_of
        return CodeFailure(problem_of(exc, self.filename, f"step {k + 1}"), done)

    def run(self, steps: int) -> list[Step]:
        sim = self.sim
        assert sim is not None
        out = [Step(sim.x.copy(), sim.v.copy())]
        try:
            for k in range(steps):
                sim.step()
                out.append(Step(sim.x.copy(), sim.v.copy(), list(sim.impulses)))
        except Exception as exc:  # noqa: BLE001
            raise self._fail(exc, sim.step_index, out) from None
        return out

    def step_from(self, xs: FloatArray, vs: FloatArray, start: int) -> list[Step]:
        sim = self.sim
        assert sim is not None
        out: list[Step] = []
        k = start
        try:
            for j in range(len(xs)):
                k = start + j
                sim.set_state(xs[j], vs[j], k)
                with np.errstate(all="ignore"):
                    sim.step()
                out.append(Step(sim.x.copy(), sim.v.copy(), list(sim.impulses)))
        except Exception as exc:  # noqa: BLE001
            raise self._fail(exc, k, out) from None
        return out

    def close(self) -> None:
        self.sim = None


class SandboxRunner:
    """A module run in a sandboxed worker of ``pool`` (a new worker if the last one died)."""

    def __init__(self, pool: WorkerPool, source: str, filename: str = "solution.py"):
        self.pool = pool
        self.source = source
        self.filename = filename
        self.run_: SandboxRun | None = None
        self._start()

    def _start(self) -> None:
        from fosssim.sandbox import CodeFailed, SandboxRun
        try:
            self.run_ = SandboxRun(self.pool, self.source, self.filename)
        except CodeFailed as exc:
            raise CodeFailure(exc.problem, alive=False) from None

    def load(self, scene_path: Path) -> SceneInfo:
        from fosssim.sandbox import CodeFailed
        from fosssim.scene import SceneError
        if self.run_ is None or self.run_.worker is None or not self.run_.worker.alive:
            self._start()
        assert self.run_ is not None
        try:
            text = scene_path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise SceneRejected(f"{scene_path}: cannot read it: {exc}") from None
        try:
            if scene_path.suffix.lower() == ".json":
                try:
                    data = json.loads(text)
                except ValueError as exc:
                    raise SceneRejected(f"{scene_path}: malformed JSON: {exc}") from None
                reply = self.run_.load_scene(data, file=scene_path.name)
            else:
                reply = self.run_.load_scene(xml=text, file=scene_path.name)
        except SceneError as exc:
            raise SceneRejected(str(exc)) from None
        except CodeFailed as exc:
            self._forget(exc.alive)
            raise CodeFailure(exc.problem, alive=exc.alive) from None
        scene = reply.get("scene") or {}
        collision = scene.get("collision") or {}
        return SceneInfo(int(reply["num_steps"]), float(reply["dt"]),
                         bool(reply.get("records_impulses")),
                         isinstance(collision, dict)
                         and collision.get("type") == "continuous-time")

    def _forget(self, alive: bool) -> None:
        if not alive and self.run_ is not None:
            self.run_.close()
            self.run_ = None

    @staticmethod
    def _steps(frames: list[Any]) -> list[Step]:
        return [Step(f.x, f.v, list(f.impulses)) for f in frames]

    def run(self, steps: int) -> list[Step]:
        from fosssim.sandbox import CodeFailed
        from fosssim.server.stepping import SimulationFailed
        assert self.run_ is not None
        out: list[Step] = []
        try:
            out += self._steps(self.run_.advance_full(0))
            done = 0
            while done < steps:
                k = min(_RUN_BATCH, steps - done)
                out += self._steps(self.run_.advance_full(k))
                done += k
        except SimulationFailed as exc:
            out += self._steps(exc.frames)
            raise CodeFailure({"message": str(exc), "line": None, "during": ""}, out) from None
        except CodeFailed as exc:
            self._forget(exc.alive)
            raise CodeFailure(exc.problem, out + self._steps(exc.frames), exc.alive) from None
        return out

    def step_from(self, xs: FloatArray, vs: FloatArray, start: int) -> list[Step]:
        from fosssim.sandbox import CodeFailed
        from fosssim.server.stepping import SimulationFailed
        assert self.run_ is not None
        try:
            return self._steps(self.run_.step_from(xs, vs, start))
        except SimulationFailed as exc:  # not sent by step_from; kept for a worker that does
            raise CodeFailure({"message": str(exc), "line": None, "during": ""},
                              self._steps(exc.frames)) from None
        except CodeFailed as exc:
            self._forget(exc.alive)
            raise CodeFailure(exc.problem, self._steps(exc.frames), exc.alive) from None

    def close(self) -> None:
        if self.run_ is not None:
            self.run_.close()
            self.run_ = None
