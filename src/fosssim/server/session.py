"""One simulation per WebSocket: the page sends commands, the session sends frames.

The session owns a :class:`Stepper` (scene in, frames out) and runs every call
on it in the session's own worker thread, so the event loop stays free to read
commands and serve other tabs. Only the stepper touches the simulation; a later
version can put it in a sandboxed process behind the same four methods.

While playing, the session takes ``steps_per_frame`` steps, sends the frame,
and waits for the next tick of ``fps``; it stops by itself at the scene's
duration. ``pause`` waits for the step in progress, so the ``state`` reply
names the last frame sent. A failing step (Newton not converging, NaN) pauses
the session with an ``error`` message and keeps the scene.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Protocol, TypeVar

import numpy as np
from pydantic import TypeAdapter, ValidationError

from fosssim.forces.elastic_cst import triangle_strain
from fosssim.io.json import scene_from_dict
from fosssim.scene import Scene, SceneError
from fosssim.server import protocol as P
from fosssim.simulation import Simulation

__all__ = ["Stepper", "LocalStepper", "SimulationFailed", "Session"]

log = logging.getLogger("fosssim.server")
T = TypeVar("T")
_CLIENT = TypeAdapter(P.ClientMessage)

# A step command sends one frame per step; it is run in batches this long so
# that frames flow while it runs and a pause is heard between batches.
_STEP_BATCH = 50
_FLOAT32_MAX = float(np.finfo(np.float32).max)


class SimulationFailed(RuntimeError):
    """A step could not be taken; the message says why, for the page.

    ``frames`` are those of the steps taken before it, still to be sent.
    """

    def __init__(self, message: str, frames: list[bytes] | None = None):
        super().__init__(message)
        self.frames = frames or []


class Stepper(Protocol):
    """What the session needs of a simulation: scene in, frames out."""

    n: int
    dt: float
    num_steps: int
    step_index: int
    triangles: list[tuple[int, int, int]]  # CST triangles; frames append their strain

    def advance(self, steps: int, every: int) -> list[bytes]:
        """Take ``steps`` steps; return a frame after every ``every``-th one (and the last)."""
        ...

    def frame(self) -> bytes:
        """The current state as a binary frame (see ``protocol.FRAME_*``)."""
        ...

    def reset(self) -> None: ...


class LocalStepper:
    """A :class:`~fosssim.simulation.Simulation` run in this process."""

    def __init__(self, scene: Scene):
        self.sim = Simulation(scene)  # raises SceneError for what it cannot run
        self.n = self.sim.system.n
        self.dt = self.sim.dt
        self.num_steps = self.sim.num_steps
        tris, _ = triangle_strain(self.sim.system, self.sim.x)
        self.triangles = [(int(a), int(b), int(c)) for a, b, c in tris.tolist()]

    @property
    def step_index(self) -> int:
        return self.sim.step_index

    def frame(self) -> bytes:
        sim = self.sim
        with np.errstate(over="ignore", invalid="ignore"):
            return self._frame(sim)

    def _frame(self, sim: Simulation) -> bytes:
        p = sim.momentum()
        head = P.pack_frame_header(sim.step_index, sim.t, sim.kinetic_energy(),
                                   sim.potential_energy(), float(p[0]), float(p[1]))
        out = head + sim.x.astype("<f4").tobytes()
        if self.triangles:  # the page colours each triangle by its strain
            out += triangle_strain(sim.system, sim.x)[1].astype("<f4").tobytes()
        return out

    def advance(self, steps: int, every: int) -> list[bytes]:
        frames: list[bytes] = []
        try:
            self._advance(steps, every, frames)
        except SimulationFailed as exc:
            exc.frames = frames
            raise
        return frames

    def _advance(self, steps: int, every: int, frames: list[bytes]) -> None:
        for k in range(1, steps + 1):
            try:
                # Overflow is found below, after the step, and told to the page once.
                with np.errstate(over="ignore", invalid="ignore"):
                    self.sim.step()
            except SceneError:
                raise
            except Exception as exc:  # the integrator's own failure, told to the page
                raise SimulationFailed(f"step {self.sim.step_index + 1} failed: {exc}") from exc
            # Frames carry float32: a state past its range is as lost as a NaN.
            if not (np.abs(self.sim.x).max(initial=0.0) < _FLOAT32_MAX
                    and np.isfinite(self.sim.v).all()):
                raise SimulationFailed(
                    f"the state became infinite or NaN at step {self.sim.step_index} "
                    f"(t = {self.sim.t:g}); try a smaller dt or another integrator")
            if k % every == 0 or k == steps:
                frames.append(self.frame())

    def reset(self) -> None:
        self.sim.reset()


SendText = Callable[[str], Awaitable[None]]
SendBytes = Callable[[bytes], Awaitable[None]]


class Session:
    """The state of one tab: its stepper, whether it plays, how fast."""

    def __init__(self, send_text: SendText, send_bytes: SendBytes,
                 make_stepper: Callable[[Scene], Stepper] = LocalStepper):
        self._send_text = send_text
        self._send_bytes = send_bytes
        self._make_stepper = make_stepper
        self._send_lock = asyncio.Lock()
        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="fosssim-session")
        self.stepper: Stepper | None = None
        self.scene: Scene | None = None
        self.playing = False
        self.steps_per_frame = 1
        self.fps = P.RATE_DEFAULT
        self._activity: asyncio.Task[None] | None = None
        self.closed = False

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

    async def _state(self) -> None:
        step = self.stepper.step_index if self.stepper is not None else 0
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
        handler = getattr(self, f"_on_{msg.type}")
        await handler(msg)

    async def _on_load(self, msg: P.LoadMessage) -> None:
        try:
            scene = scene_from_dict(msg.scene)
            stepper = await self._in_worker(lambda: self._make_stepper(scene))
        except SceneError as exc:
            await self.send(P.ProblemsMessage(problems=[P.Problem.of(p) for p in exc.problems]))
            return
        await self._stop_activity()
        self.stepper, self.scene = stepper, scene
        await self.send(P.LoadedMessage(
            scene=scene, n=stepper.n, dt=stepper.dt, num_steps=stepper.num_steps,
            edges=[(e.i, e.j) for e in scene.edges], triangles=stepper.triangles))
        await self._send_frames([await self._in_worker(stepper.frame)])
        await self._state()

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
        stepper = self.stepper
        assert stepper is not None
        def reset() -> bytes:
            stepper.reset()
            return stepper.frame()

        await self._send_frames([await self._in_worker(reset)])
        await self._state()

    async def _on_speed(self, msg: P.SpeedMessage) -> None:
        self.steps_per_frame = msg.steps_per_frame

    async def _on_rate(self, msg: P.RateMessage) -> None:
        self.fps = msg.fps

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
        stepper = self.stepper
        assert stepper is not None
        try:
            frames = await self._in_worker(lambda: stepper.advance(steps, every))
        except (SimulationFailed, SceneError) as exc:
            self.playing = False
            await self._send_frames(getattr(exc, "frames", []))
            await self._error(str(exc))
            await self._state()
            return False
        await self._send_frames(frames)
        return True

    async def _play(self) -> None:
        try:
            next_tick = time.perf_counter()
            while self.playing and not self._stop_requested:
                stepper = self.stepper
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

    # --- end --------------------------------------------------------------------
    async def close(self) -> None:
        """The tab went away: stop stepping and let the worker thread end."""
        self.closed = True
        self._stop_requested = True
        self.playing = False
        task = self._activity
        if task is not None and not task.done():
            task.cancel()
            try:
                await task
            except (asyncio.CancelledError, Exception):
                pass
        self.executor.shutdown(wait=False, cancel_futures=True)

