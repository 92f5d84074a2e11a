"""One simulation per WebSocket: the page sends commands, the session sends frames.

The session owns a :class:`Stepper` (scene in, frames out) and runs every call
on it in the session's own worker thread, so the event loop stays free to read
commands and serve other tabs. Only the stepper touches the simulation.

Without user code the stepper is a :class:`LocalStepper` over the built-ins.
A ``code`` message starts the user's module in a sandboxed worker process
(:class:`~fosssim.sandbox.SandboxRun`, from the server's pool); from then on
the session's scenes are loaded and stepped there, and this process never
imports the user's code. A failure of that code, or a limit it hits, is told
as ``code_error`` after the frames computed before it; the previous code and
scene stay when new code fails to start.

While playing, the session takes ``steps_per_frame`` steps, sends the frame,
and waits for the next tick of ``fps``; it stops by itself at the scene's
duration. ``pause`` waits for the step in progress, so the ``state`` reply
names the last frame sent. A failing step (Newton not converging, NaN) pauses
the session with an ``error`` message and keeps the scene.

``compare`` starts a :class:`~fosssim.server.compare.Comparison` (2 to 4 variants
of the scene, stepped in lock-step, frames tagged with their variant); until
``compare_end``, a ``load`` or ``code``, play, pause, step and reset act on it
and the single run waits where it was.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar, assert_never

from pydantic import TypeAdapter, ValidationError

from fosssim.catalogue import Catalogue
from fosssim.io.json import scene_from_dict
from fosssim.sandbox import CodeFailed, SandboxRun, WorkerPool
from fosssim.kinds.fluids.scene import FluidScene
from fosssim.kinds.rigid.scene import RigidScene
from fosssim.scene import Scene, SceneError
from fosssim.server import protocol as P
from fosssim.server.compare import CodeSource, Comparison, CompareRefused, start_comparison
from fosssim.server.exercises import ExerciseShelf, check_message
from fosssim.server.fluid_stepping import FluidStepper
from fosssim.server.rigid_stepping import RigidStepper
from fosssim.server.stepping import LocalStepper, SimulationFailed, Stepper
from fosssim.server.studying import StudyEnded, StudyProcess

__all__ = ["Session"]

log = logging.getLogger("fosssim.server")
T = TypeVar("T")
_CLIENT = TypeAdapter(P.ClientMessage)

# A step command sends one frame per step; it is run in batches this long so
# that frames flow while it runs and a pause is heard between batches.
_STEP_BATCH = 50


SendText = Callable[[str], Awaitable[None]]
SendBytes = Callable[[bytes], Awaitable[None]]


class Session:
    """The state of one tab: its stepper, its user code, whether it plays, how fast.

    ``catalogue``: the server's own (built-ins); ``pool``: where users' code runs
    (a callable, so that the pool starts only when some tab sends code).
    """

    def __init__(self, send_text: SendText, send_bytes: SendBytes,
                 catalogue: Catalogue | None = None,
                 pool: Callable[[], WorkerPool] | None = None,
                 exercises: ExerciseShelf | None = None):
        self._send_text = send_text
        self._send_bytes = send_bytes
        self.catalogue = catalogue if catalogue is not None else Catalogue.builtin()
        self._pool = pool
        self._send_lock = asyncio.Lock()
        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="fosssim-session")
        self.stepper: Stepper | None = None
        self.code: SandboxRun | None = None  # the user's module, when one runs
        self.code_source: tuple[str, str] | None = None  # its text and file name
        # Compare runs: while there is one, play, pause, step and reset act on it and the
        # single run (`stepper`) waits where it was.
        self.comparison: Comparison | None = None
        self.scene: Scene | None = None
        self.scene_data: dict[str, Any] | None = None  # the scene as the page sent it
        self.playing = False
        self.steps_per_frame = 1
        self.fps = P.RATE_DEFAULT
        self._activity: asyncio.Task[None] | None = None
        self.closed = False
        self.exercises = exercises
        self._check: asyncio.Task[None] | None = None  # an exercise being checked
        # A study (server/studying.py): its request's id, its process, the task relaying it.
        self._study: tuple[int, StudyProcess, asyncio.Task[None]] | None = None

    # --- plumbing ---------------------------------------------------------------
    async def _in_worker(self, fn: Callable[[], T]) -> T:
        return await asyncio.get_running_loop().run_in_executor(self.executor, fn)

    async def send(self, message: P._Message) -> None:
        async with self._send_lock:
            await self._send_text(message.model_dump_json())

    async def _send_frames(self, frames: list[bytes]) -> None:
        async with self._send_lock:
            for f in frames:
                await self._send_bytes(f)

    async def _error(self, message: str) -> None:
        await self.send(P.ErrorMessage(message=message))

    def _active(self) -> Stepper | Comparison | None:
        """What play, pause, step and reset act on: the comparison while there is one."""
        return self.comparison if self.comparison is not None else self.stepper

    async def _state(self) -> None:
        active = self._active()
        step = active.step_index if active is not None else 0
        await self.send(P.StateMessage(playing=self.playing, step=step))

    # --- commands -----------------------------------------------------------------
    async def handle_text(self, text: str) -> None:
        """Read one message from the page and act on it; bad messages get an ``error``."""
        try:
            msg = _CLIENT.validate_json(text)
        except ValidationError as exc:
            first = exc.errors()[0]
            where = ".".join(str(x) for x in first.get("loc", ()))
            await self._error(f"message not understood ({where}: {first['msg']}): {text[:200]}")
            return
        log.debug("session %x: %s", id(self), msg.type)
        match msg:
            case P.LoadMessage():
                await self._on_load(msg)
            case P.PlayMessage():
                await self._on_play(msg)
            case P.PauseMessage():
                await self._on_pause(msg)
            case P.StepMessage():
                await self._on_step(msg)
            case P.ResetMessage():
                await self._on_reset(msg)
            case P.SpeedMessage():
                self.steps_per_frame = msg.steps_per_frame
            case P.RateMessage():
                self.fps = msg.fps
            case P.CodeMessage():
                await self._on_code(msg)
            case P.CheckDerivativesMessage():
                await self._on_check_derivatives(msg)
            case P.PaintMessage():
                await self._on_paint(msg)
            case P.CompareMessage():
                await self._on_compare(msg)
            case P.CompareEndMessage():
                await self._on_compare_end()
            case P.CheckExerciseMessage():
                await self._on_check_exercise(msg)
            case P.StudyRequestMessage():
                await self._on_study_request(msg)
            case P.StudyCancelMessage():
                await self._on_study_cancel(msg)
            case _:
                assert_never(msg)

    async def _on_load(self, msg: P.LoadMessage) -> None:
        code = self.code
        try:
            stepper, scene = await self._in_worker(lambda: self._make_stepper(msg.scene, code))
        except SceneError as exc:
            await self.send(P.ProblemsMessage(problems=[P.Problem.of(p) for p in exc.problems]))
            return
        except CodeFailed as exc:
            await self._code_failed(exc)
            return
        finally:
            await self._flush_output()
        await self._stop_activity()
        await self._end_comparison("the scene changed", state=False)
        self._replace_stepper(stepper)
        self.scene, self.scene_data = scene, msg.scene
        await self._announce()

    def _make_stepper(self, data: dict[str, Any], code: SandboxRun | None) -> tuple[Stepper, Scene]:
        """(In the session's thread.) A stepper for the scene: in the worker of the user's code
        if there is one, else here; SceneError for a scene that cannot run."""
        if code is None or data.get("simtype") in ("stable-fluids", "rigid-body"):
            scene = scene_from_dict(data, catalogue=self.catalogue)
            if isinstance(scene, FluidScene):  # fluids take no user code: always run here
                return FluidStepper(scene), scene  # type: ignore[return-value]
            if isinstance(scene, RigidScene):  # nor do rigid bodies
                return RigidStepper(scene), scene  # type: ignore[return-value]
            return LocalStepper(scene, self.catalogue), scene
        reply = code.load_scene(data)
        # What the worker read, with the user's types; pydantic checks its shape only.
        return code, Scene.model_validate(reply["scene"])

    def _replace_stepper(self, stepper: Stepper) -> None:
        old, self.stepper = self.stepper, stepper
        if isinstance(old, SandboxRun) and old is not stepper and old is not self.code:
            old.close()

    async def _announce(self) -> None:
        """Tell the page what now runs: ``loaded``, frame 0 (or the current one), ``state``."""
        stepper, scene = self.stepper, self.scene
        assert stepper is not None and scene is not None
        if isinstance(stepper, FluidStepper):
            await self.send(P.FluidLoadedMessage(scene=stepper.scene, n=stepper.n, dt=stepper.dt,
                                                 num_steps=stepper.num_steps))
        elif isinstance(stepper, RigidStepper):
            await self.send(P.RigidLoadedMessage(
                scene=stepper.scene, n=stepper.n, dt=stepper.dt, num_steps=stepper.num_steps,
                bodies=[P.RigidBodyGeometry(**g) for g in stepper.geometry()]))
        else:
            await self.send(P.LoadedMessage(
                scene=scene, n=stepper.n, dt=stepper.dt, num_steps=stepper.num_steps,
                edges=[(e.i, e.j) for e in scene.edges], triangles=stepper.triangles))
        try:
            frame = await self._in_worker(stepper.frame)
        except CodeFailed as exc:
            await self._code_failed(exc)
            return
        await self._send_frames([frame])
        await self._state()

    # --- compare runs (server/compare.py) -------------------------------------------------
    async def _on_compare(self, msg: P.CompareMessage) -> None:
        """Start the variants of the session's scene (a new comparison replaces the last)."""
        if not await self._need_scene():
            return
        scene, data = self.scene, self.scene_data
        if not isinstance(scene, Scene) or data is None \
                or not isinstance(self.stepper, (LocalStepper, SandboxRun)):
            await self.send(P.CompareEndedMessage(
                reason="compare runs is for particle systems; this scene is not one"))
            return
        code = None
        if self.code is not None and self.code_source is not None and self._pool is not None:
            code = CodeSource(self._pool, *self.code_source)
        await self._stop_activity()
        await self._end_comparison("", tell=False)
        try:
            comparison = await self._in_worker(
                lambda: start_comparison(data, scene, msg.variants, self.catalogue, code))
        except CompareRefused as exc:
            await self.send(P.CompareEndedMessage(reason=str(exc)))
            await self._state()
            return
        self.comparison = comparison
        await self.send(comparison.info())
        await self._send_frames(await self._in_worker(comparison.frames))
        await self._compare_news()
        await self._state()

    async def _on_compare_end(self) -> None:
        if self.comparison is None:
            await self.send(P.CompareEndedMessage(reason="no comparison was running"))
            await self._state()
            return
        await self._end_comparison("back to the single run, as asked")

    async def _end_comparison(self, reason: str, *, tell: bool = True,
                              state: bool = True) -> None:
        """Back to the single run; the page is told (``compare_ended``, and ``state``)."""
        if self.comparison is None:
            return
        await self._stop_activity()  # before: the play loop steps whatever is active
        comparison, self.comparison = self.comparison, None
        await self._in_worker(comparison.close)
        if tell:
            await self.send(P.CompareEndedMessage(reason=reason))
            if state:
                await self._state()

    async def _compare_news(self) -> None:
        """What the comparison's variants printed, then which of them failed since last told."""
        comparison = self.comparison
        if comparison is None:
            return
        text = comparison.take_output()
        if text:
            await self.send(P.OutputMessage(text=text))
        for news in comparison.take_news():
            await self.send(news)

    # --- users' code --------------------------------------------------------------------
    async def _on_code(self, msg: P.CodeMessage) -> None:
        was_playing = self.playing
        if not msg.source.strip():
            await self._back_to_builtins(msg.id)
            return
        if self._pool is None:
            await self._code_failed(CodeFailed(_problem("this server does not run users' code",
                                                        "loading the code"), alive=False), msg.id)
            return
        pool = self._pool
        data = self.scene_data
        try:
            run = await self._in_worker(lambda: SandboxRun(pool(), msg.source, msg.filename))
        except CodeFailed as exc:
            await self._code_failed(exc, msg.id)
            return
        await self._flush(run)
        await self._stop_activity()
        await self._end_comparison("new code runs", state=False)
        old = self.code
        self.code = run
        self.code_source = (msg.source, msg.filename)
        await self.send(P.CodeLoadedMessage.model_validate({**run.summary, "id": msg.id}))
        if old is not None and old is not self.stepper:
            old.close()
        if data is None:
            return
        try:
            stepper, scene = await self._in_worker(lambda: self._make_stepper(data, run))
        except SceneError as exc:  # the scene names what the new code no longer has
            await self.send(P.ProblemsMessage(problems=[P.Problem.of(p) for p in exc.problems]))
            return
        except CodeFailed as exc:
            await self._code_failed(exc, msg.id)
            return
        finally:
            await self._flush(run)
        self._replace_stepper(stepper)
        if old is not None and old is not run:
            old.close()
        self.scene = scene
        await self._announce()
        if was_playing:
            await self._on_play(P.PlayMessage(type="play"))

    async def _back_to_builtins(self, request: int) -> None:
        await self._stop_activity()
        await self._end_comparison("back to the built-ins", state=False)
        old, self.code = self.code, None
        self.code_source = None
        await self.send(P.CodeLoadedMessage(id=request, forces=[], integrators=[], replaced=[],
                                            all_integrators=self.catalogue.integrator_names()))
        if self.scene_data is not None:
            await self._on_load(P.LoadMessage(type="load", scene=self.scene_data))
        if old is not None and old is not self.stepper:
            old.close()

    async def _on_paint(self, msg: P.PaintMessage) -> None:
        """Dye and a push into the fluid; while paused a frame shows it at once."""
        stepper = self.stepper
        if not isinstance(stepper, FluidStepper):
            await self._error("paint is for stable-fluids scenes; this scene is not one")
            return

        def paint() -> bytes | None:
            stepper.paint(msg.x, msg.y, msg.radius, msg.dye, msg.du, msg.dv)
            return None if self.playing else stepper.frame()

        frame = await self._in_worker(paint)  # between two batches of steps, never during one
        if frame is not None:
            await self._send_frames([frame])

    async def _on_check_derivatives(self, msg: P.CheckDerivativesMessage) -> None:
        if not await self._need_scene():
            return
        if isinstance(self.stepper, FluidStepper):
            await self._error("derivative checks are for the forces of particle systems; "
                              "this is a stable-fluids scene")
            return
        if isinstance(self.stepper, RigidStepper):
            await self._error("derivative checks are for the forces of particle systems; "
                              "this is a rigid-body scene")
            return
        if self.comparison is not None:
            await self._error("derivative checks are made on the single run: leave Compare "
                              "runs first")
            return
        await self._stop_activity()
        await self._state()
        stepper = self.stepper
        try:
            if isinstance(stepper, SandboxRun):
                report = await self._in_worker(stepper.check_derivatives)
            else:
                assert isinstance(stepper, LocalStepper)
                report = await self._in_worker(lambda: _local_derivatives(stepper))
        except CodeFailed as exc:
            await self._code_failed(exc, msg.id)
            return
        finally:
            await self._flush_output()
        await self.send(P.DerivativesMessage.model_validate({**report, "id": msg.id}))

    async def _on_check_exercise(self, msg: P.CheckExerciseMessage) -> None:
        """Check in a thread of its own: the scene keeps playing, messages keep being read."""
        if self._check is not None and not self._check.done():
            await self.send(P.ExerciseCheckedMessage(
                id=msg.id, message="a check of this tab is still running; wait for its result"))
            return

        async def check() -> None:
            answer = await asyncio.to_thread(check_message, self.exercises, self._pool, msg)
            if not self.closed:
                await self.send(answer)

        self._check = asyncio.create_task(check())

    async def _code_failed(self, exc: CodeFailed, request: int | None = None) -> None:
        """The user's code failed (or hit a limit): its frames, then what happened.

        ``request``: the id of the ``code`` or ``check_derivatives`` message this answers.
        """
        await self._send_frames(exc.frames)
        await self._flush_output()
        await self.send(P.CodeErrorMessage(id=request,
                                           problem=P.CodeProblem.model_validate(exc.problem)))

    async def _flush(self, run: SandboxRun) -> None:
        text = run.take_output()
        if text:
            await self.send(P.OutputMessage(text=text))

    async def _flush_output(self) -> None:
        for run in {r for r in (self.code, self.stepper) if isinstance(r, SandboxRun)}:
            await self._flush(run)

    async def _on_play(self, msg: P.PlayMessage) -> None:
        if not await self._need_scene():
            return
        if not self.playing:
            await self._stop_activity()
            self.playing = True
            self._activity = asyncio.create_task(self._play())
        await self._state()

    async def _on_pause(self, msg: P.PauseMessage) -> None:
        await self._stop_activity()
        await self._state()

    async def _on_step(self, msg: P.StepMessage) -> None:
        if not await self._need_scene():
            return
        await self._stop_activity()
        self._activity = asyncio.create_task(self._steps(msg.count))

    async def _on_reset(self, msg: P.ResetMessage) -> None:
        if not await self._need_scene():
            return
        await self._stop_activity()
        stepper = self._active()
        assert stepper is not None
        def reset() -> list[bytes]:
            stepper.reset()
            return stepper.frames() if isinstance(stepper, Comparison) else [stepper.frame()]

        try:
            frames = await self._in_worker(reset)
        except CodeFailed as exc:
            await self._code_failed(exc)
            return
        await self._send_frames(frames)
        await self._compare_news()
        await self._state()

    async def _need_scene(self) -> bool:
        if self.stepper is None:
            await self._error("no scene is loaded yet: send a 'load' message first")
            return False
        return True

    # --- activities (one at a time) ---------------------------------------------------
    async def _stop_activity(self) -> None:
        """Stop playing or stepping after the batch in progress, and wait for that."""
        self.playing = False
        task, self._activity = self._activity, None
        if task is not None and not task.done():
            self._stop_requested = True
            try:
                await task
            finally:
                self._stop_requested = False

    _stop_requested = False

    async def _run_batch(self, steps: int, every: int) -> bool:
        """One batch in the worker, frames sent; False (paused, told) when it failed."""
        stepper = self._active()
        assert stepper is not None
        try:
            frames = await self._in_worker(lambda: stepper.advance(steps, every))
        except (SimulationFailed, SceneError) as exc:
            self.playing = False
            await self._send_frames(getattr(exc, "frames", []))
            await self._flush_output()
            await self._error(str(exc))
            await self._state()
            return False
        except CodeFailed as exc:
            self.playing = False
            await self._code_failed(exc)
            await self._state()
            return False
        await self._send_frames(frames)
        await self._flush_output()
        await self._compare_news()
        return True

    async def _play(self) -> None:
        try:
            next_tick = time.perf_counter()
            while self.playing and not self._stop_requested:
                stepper = self._active()
                assert stepper is not None
                left = stepper.num_steps - stepper.step_index
                if left <= 0:
                    self.playing = False
                    await self._state()
                    return
                spf = self.steps_per_frame
                if not await self._run_batch(min(spf, left), spf):
                    return
                period = 1.0 / self.fps
                next_tick += period
                delay = next_tick - time.perf_counter()
                if delay > 0:
                    await asyncio.sleep(delay)
                else:
                    if delay < -period:  # far behind: start afresh rather than burst
                        next_tick = time.perf_counter()
                    await asyncio.sleep(0)
        except Exception:
            if not self.closed:
                log.exception("playing failed")
                self.playing = False

    async def _steps(self, count: int) -> None:
        try:
            while count > 0 and not self._stop_requested:
                batch = min(count, _STEP_BATCH)
                if not await self._run_batch(batch, 1):
                    return
                count -= batch
        except Exception:
            if not self.closed:
                log.exception("stepping failed")

    # --- studies (server/studying.py) --------------------------------------------------
    async def _on_study_request(self, msg: P.StudyRequestMessage) -> None:
        """Start a study of the current scene in a process of its own (one at a time)."""
        await self._end_study("a new study was started")
        data = self.scene_data
        if data is None:
            await self.send(P.StudyResultMessage(id=msg.id, status="failed",
                                                 message="no scene is loaded yet"))
            return
        request = msg.model_dump()
        proc = await asyncio.to_thread(StudyProcess, data, request)
        task = asyncio.create_task(self._relay_study(msg.id, proc))
        self._study = (msg.id, proc, task)

    async def _relay_study(self, request: int, proc: StudyProcess) -> None:
        """Progress and the result of a study to the page, until it ends."""
        try:
            while True:
                try:
                    item = await asyncio.to_thread(proc.receive, 0.5)
                except StudyEnded as exc:
                    if not proc.cancelled:
                        await self.send(P.StudyResultMessage(id=request, status="failed",
                                                             message=str(exc)))
                    return
                if item is None:
                    continue
                if item.get("kind") == "progress":
                    await self.send(P.StudyProgressMessage(id=request, done=item["done"],
                                                           stage=item["stage"]))
                    continue
                item.pop("kind", None)
                await self.send(P.StudyResultMessage.model_validate({**item, "id": request}))
                return
        except Exception:
            if not self.closed:
                log.exception("relaying a study failed")
        finally:
            proc.close()
            if self._study is not None and self._study[1] is proc:
                self._study = None

    async def _on_study_cancel(self, msg: P.StudyCancelMessage) -> None:
        if self._study is None or self._study[0] != msg.id:
            await self.send(P.StudyResultMessage(id=msg.id, status="cancelled",
                                                 message="no such study was running"))
            return
        await self._end_study("cancelled")

    async def _end_study(self, why: str) -> None:
        """End the running study, if any, and tell the page it was cancelled."""
        if self._study is None:
            return
        request, proc, task = self._study
        self._study = None
        await asyncio.to_thread(proc.cancel)
        try:
            await task
        except (asyncio.CancelledError, Exception):
            pass
        await self.send(P.StudyResultMessage(id=request, status="cancelled", message=why))

    # --- end --------------------------------------------------------------------
    async def close(self) -> None:
        """The tab went away: stop stepping and let the worker thread end."""
        self.closed = True
        self._stop_requested = True
        self.playing = False
        if self._check is not None:
            self._check.cancel()  # its thread finishes alone; nobody is told
        if self._study is not None:
            self._study[1].cancel()  # its process ends now; the relay sees it and stops
            self._study[2].cancel()
            self._study = None
        task = self._activity
        if task is not None and not task.done():
            task.cancel()
            try:
                await task
            except (asyncio.CancelledError, Exception):
                pass
        runs = {r for r in (self.code, self.stepper) if isinstance(r, SandboxRun)}
        self.code = None
        if self.comparison is not None:
            self.comparison.close()
            self.comparison = None
        # The worker processes end now, whatever the thread is doing with them.
        for run in runs:
            run.close()
        self.executor.shutdown(wait=False, cancel_futures=True)


def _problem(message: str, during: str) -> dict[str, Any]:
    return {"message": message, "line": None, "column": None, "traceback": [], "limit": None,
            "during": during}


def _local_derivatives(stepper: LocalStepper) -> dict[str, Any]:
    """The derivative check of built-in forces, here (their code is the server's own)."""
    from fosssim.derivatives import check_derivatives
    sim = stepper.sim
    return check_derivatives(sim.system, sim.x, sim.v).as_dict()

