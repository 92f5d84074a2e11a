"""A run of a user's module in a worker: the session's stepper, and ``fosssim run --code``'s.

:class:`SandboxRun` starts the module in a worker from the pool, loads scenes into
it and steps them, with the same interface as the in-process
:class:`~fosssim.server.stepping.LocalStepper` (frames as bytes), plus
:meth:`SandboxRun.advance_full` (whole states, for trajectory files) and
:meth:`SandboxRun.check_derivatives`. Every answer of the worker is checked
before it is used (sizes, counts), and every failure becomes a
:class:`CodeFailed` whose ``problem`` has the page's ``CodeProblem`` fields.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fosssim.impulse import Impulse
from fosssim.sandbox import wire
from fosssim.sandbox.pool import WorkerGone, WorkerPool, WorkerProcess
from fosssim.scene import Problem, SceneError
from fosssim.server import protocol as P
from fosssim.server.stepping import SimulationFailed

__all__ = ["SandboxRun", "CodeFailed", "FullFrame"]

_FULL_HEADER = struct.Struct("<IdddddI")


class CodeFailed(Exception):
    """The user's code failed or hit a limit.

    ``problem``: ``CodeProblem`` fields; ``frames``: those computed before it, still to be
    shown; ``alive``: whether the worker goes on (an exception) or is gone (a limit).
    """

    def __init__(self, problem: dict[str, Any], frames: list[bytes] | None = None,
                 alive: bool = True):
        super().__init__(problem["message"])
        self.problem = problem
        self.frames = frames or []
        self.alive = alive


@dataclass
class FullFrame:
    """One state of a run in a worker, as a trajectory file needs it."""

    step: int
    t: float
    kinetic: float
    potential: float
    momentum: tuple[float, float]
    x: NDArray[np.float64]
    v: NDArray[np.float64]
    impulses: list[Impulse] = field(default_factory=list)


class SandboxRun:
    """One user's module running in one worker."""

    def __init__(self, pool: WorkerPool, source: str, filename: str = "user.py", *,
                 chroot: bool = True):
        self.pool = pool
        self.output: list[str] = []
        self.worker: WorkerProcess | None = None
        self.n = 0
        self.dt = 0.0
        self.num_steps = 0
        self.step_index = 0
        self.triangles: list[tuple[int, int, int]] = []
        self.records_impulses = False
        self.scene: dict[str, Any] | None = None
        try:
            self.worker = pool.acquire()
        except WorkerGone as exc:
            raise CodeFailed({**exc.problem, "during": "starting the sandbox"}, alive=False) from None
        try:
            reply, _ = self._ask({"type": "start", "source": source, "filename": filename,
                                  "limits": pool.limits.to_dict(), "chroot": chroot,
                                  "seccomp": pool.caps.seccomp}, "loading the code", frames=0)
            self._expect(reply, "code_loaded")
            self.summary: dict[str, Any] = self._summary(reply)
        except BaseException:
            # Nobody holds a run that failed to start: its worker would live on, unreachable,
            # until the pool closes (one more per syntax error sent).
            self.close()
            raise

    def _summary(self, reply: dict[str, Any]) -> dict[str, Any]:
        """What the code defines, checked against the message the page will be sent."""
        fields = ("forces", "integrators", "replaced", "all_integrators")
        try:
            return P.CodeLoadedMessage.model_validate(
                {k: reply.get(k) for k in fields}).model_dump(include=set(fields))
        except ValueError:
            self._broken("a 'code_loaded' whose fields are not what the page reads")
            raise  # not reached: _broken raises

    # --- talking to the worker ---------------------------------------------------------
    def _ask(self, message: dict[str, Any], during: str,
             page: bool = True, frames: int | None = None) -> tuple[dict[str, Any], bytes]:
        """One request; a ``code_error`` answer raises CodeFailed with its frames (page
        frames, or whole states as :class:`FullFrame` with ``page`` False).

        ``frames``: how many page frames the answer may carry at most (None: no fixed
        bound, as for whole states); a worker sending more bytes is one that makes no sense.
        """
        if self.worker is None or not self.worker.alive:
            gone = self.worker.why_gone() if self.worker is not None else None
            raise CodeFailed({"message": "the code is not running any more"
                              + (f" ({gone['message']})" if gone else "")
                              + ": press Run to start it again", "line": None, "column": None,
                              "traceback": [], "limit": gone["limit"] if gone else None,
                              "during": during}, alive=False)
        limit = wire.MAX_BINARY if frames is None else frames * self._frame_bytes()
        try:
            reply, payload = self.worker.request(message, max_binary=limit)
        except WorkerGone as exc:
            self.close()
            raise CodeFailed({**exc.problem, "during": during}, alive=False) from None
        out = reply.get("output")
        if isinstance(out, str) and out:
            self.output.append(out)
        if reply.get("type") == "code_error":
            problem = P.CodeProblem.model_validate(reply.get("problem", {})).model_dump()
            problem["during"] = problem["during"] or during
            before: list[Any] = self._split(reply, payload, page=page, strict=False)
            if not page:
                before = [self._full(f) for f in before]
            if problem["limit"] == "time":
                # Interrupted anywhere (inside the simulation's own update, say): its state is
                # not to be trusted, and a time limit ends the worker, as it always did.
                self.close()
                raise CodeFailed(problem, before, alive=False)
            raise CodeFailed(problem, before)
        return reply, payload

    def _expect(self, reply: dict[str, Any], kind: str) -> None:
        if reply.get("type") != kind:
            self._broken(f"expected '{kind}', got '{reply.get('type')}'")

    def _broken(self, what: str) -> None:
        if self.worker is not None:
            self.worker.kill({"message": f"crash: the worker's answer made no sense ({what})",
                              "line": None, "column": None, "traceback": [], "limit": "crash",
                              "during": ""})
        raise CodeFailed(self.worker.why_gone() if self.worker else {"message": what},
                         alive=False)

    def _split(self, reply: dict[str, Any], payload: bytes, *, page: bool,
               strict: bool = True) -> list[bytes]:
        """The frames of an answer, each of the size a frame of this scene has."""
        sizes = reply.get("frames", [])
        if not isinstance(sizes, list) or not all(isinstance(s, int) and s >= 0 for s in sizes) \
                or sum(sizes) != len(payload):
            if strict:
                self._broken("frame sizes do not add up")
            return []
        frames, at = [], 0
        for s in sizes:
            frames.append(payload[at:at + s])
            at += s
        if page:
            want = self._frame_bytes()
            if any(len(f) != want for f in frames):
                if strict:
                    self._broken(f"a frame of {sizes[0]} bytes, expected {want}")
                return []
        return frames

    def _frame_bytes(self) -> int:
        return P.positions_frame_bytes(self.n, len(self.triangles))

    def take_output(self) -> str:
        out, self.output = "".join(self.output), []
        return out

    # --- the Stepper interface -----------------------------------------------------------
    def load_scene(self, scene: dict[str, Any] | None = None, *, xml: str | None = None,
                   file: str | None = None) -> dict[str, Any]:
        """Load a scene (its JSON form, or XML text read with the user's catalogue)."""
        msg: dict[str, Any] = {"type": "scene", "file": file}
        if xml is not None:
            msg["xml"] = xml
        else:
            msg["scene"] = scene
        reply, _ = self._ask(msg, "loading the scene", frames=0)
        if reply.get("type") == "problems":
            raise SceneError([Problem(str(p.get("kind", "scene")), p.get("index"),
                                      p.get("attribute"), str(p.get("message", "")),
                                      line=p.get("line"), file=p.get("file"))
                              for p in reply.get("problems", [])])
        self._expect(reply, "loaded")
        try:
            self.n = int(reply["n"])
            self.dt = float(reply["dt"])
            self.num_steps = int(reply["num_steps"])
            self.triangles = [(int(a), int(b), int(c)) for a, b, c in reply["triangles"]]
            self.records_impulses = bool(reply.get("records_impulses"))
            self.scene = dict(reply["scene"])
        except (KeyError, TypeError, ValueError):
            self._broken("a 'loaded' without its fields")
        self.step_index = 0
        return reply

    def advance(self, steps: int, every: int) -> list[bytes]:
        reply, payload = self._step({"type": "advance", "steps": steps, "every": every},
                                    f"step {self.step_index + 1}", page=True,
                                    frames=_frame_count(steps, every))
        return self._split(reply, payload, page=True)

    def frame(self) -> bytes:
        reply, payload = self._step({"type": "frame"}, "drawing", page=True, frames=1)
        return self._split(reply, payload, page=True)[0]

    def reset(self) -> None:
        self._step({"type": "reset"}, "reset", page=True, frames=1)
        self.step_index = 0

    def _step(self, msg: dict[str, Any], during: str, *, page: bool,
              frames: int | None = None) -> tuple[dict[str, Any], bytes]:
        reply, payload = self._ask(msg, during, page, frames if page else None)
        if reply.get("type") == "failed":
            frames: list[Any] = self._split(reply, payload, page=page, strict=False)
            if not page:
                frames = [self._full(f) for f in frames]
            self.step_index += len(frames) * int(msg.get("every", 1))
            raise SimulationFailed(str(reply.get("message", "the step failed")), frames)
        self._expect(reply, "frames")
        step = reply.get("step")
        if isinstance(step, int):
            self.step_index = step
        return reply, payload

    def advance_full(self, steps: int, every: int = 1) -> list[FullFrame]:
        """Like :meth:`advance`, with whole float64 states and impulses (``steps`` 0: now)."""
        msg = {"type": "advance", "steps": steps, "every": every, "full": True} if steps else \
            {"type": "frame", "full": True}
        reply, payload = self._step(msg, f"step {self.step_index + 1}", page=False)
        return [self._full(f) for f in self._split(reply, payload, page=False)]

    def step_from(self, xs: NDArray[np.float64], vs: NDArray[np.float64],
                  start: int = 0) -> list[FullFrame]:
        """One step from each of the K states ``xs``, ``vs`` ((K, 2N)), the first being step
        ``start``: K whole frames (the exercise checker grades each against the reference)."""
        msg = {"type": "step_from", "start": start,
               "x": np.asarray(xs, dtype=np.float64).tolist(),
               "v": np.asarray(vs, dtype=np.float64).tolist()}
        reply, payload = self._step(msg, f"step {start + 1}", page=False)
        frames = [self._full(f) for f in self._split(reply, payload, page=False)]
        if len(frames) != len(xs):
            self._broken(f"{len(frames)} frames for {len(xs)} states")
        return frames

    def _full(self, data: bytes) -> FullFrame:
        n2 = 2 * self.n
        if len(data) < _FULL_HEADER.size + 16 * n2:
            self._broken("a state frame too short")
        step, t, ke, pe, px, py, count = _FULL_HEADER.unpack_from(data, 0)
        at = _FULL_HEADER.size
        x = np.frombuffer(data, "<f8", n2, at).copy()
        v = np.frombuffer(data, "<f8", n2, at + 8 * n2).copy()
        at += 16 * n2
        if len(data) != at + 48 * count:
            self._broken("impulse records of the wrong size")
        rec = np.frombuffer(data, "<f8", 6 * count, at).reshape(-1, 6)
        imps = [Impulse(int(r[0]), int(r[1]), int(r[2]), (float(r[3]), float(r[4])), float(r[5]))
                for r in rec]
        return FullFrame(int(step), t, ke, pe, (px, py), x, v, imps)

    def check_derivatives(self) -> dict[str, Any]:
        reply, _ = self._ask({"type": "check_derivatives"}, "checking derivatives", frames=0)
        self._expect(reply, "derivatives")
        return P.DerivativesMessage.model_validate(
            {k: reply[k] for k in ("ok", "checked", "problems") if k in reply}).model_dump(
                include={"ok", "checked", "problems"})

    def close(self) -> None:
        """End the worker (the handle stays, to tell why it is gone)."""
        if self.worker is not None:
            self.pool.release(self.worker)


def _frame_count(steps: int, every: int) -> int:
    """Frames the worker sends for ``advance``: one every ``every`` steps, and the last."""
    if steps <= 0:
        return 1
    every = max(1, every)
    return steps // every + (1 if steps % every else 0)
