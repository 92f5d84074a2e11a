"""The worker: a process that runs one user's module and its simulation, and nothing else.

Started by :mod:`.pool` (through bubblewrap where the machine has it) as
``python -m fosssim.sandbox.worker IN_FD OUT_FD``. It imports everything a run
needs *before* it is handed any code, says ``ready``, and waits; the first
message, ``start``, carries its limits and the user's module. It then confines
itself (:func:`.limits.confine`: its temporary folder as root and the nobody
user where it runs as root, resource limits, seccomp), installs audit hooks that
name what was refused, and only then runs the module. From there on it answers
requests (see :func:`Worker.handle`) until the pipe closes.

What the code prints is caught (``sys.stdout``/``sys.stderr``, and file
descriptors 1 and 2 point at nothing) and sent with each answer.
"""

from __future__ import annotations

import os
import sys

# One BLAS thread: every session has a process of its own, and BLAS threads spinning
# against them make small products 1000x slower (see the server's threadpoolctl note).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
# No PARDISO (integrators/pardiso.py): on the one thread a worker has it is only a little
# faster than CHOLMOD, and MKL's libraries take about 390 MB of the address space that the
# memory limit allows the user's code.
os.environ["FOSSSIM_NO_PARDISO"] = "1"

import io  # noqa: E402
import tempfile  # noqa: E402
import json  # noqa: E402
import signal  # noqa: E402
import struct  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

# What a run can use, imported while the file system is still there: after ``confine``
# nothing can be read from disk. A user's ``import`` of these finds them in sys.modules.
import numpy.fft  # noqa: E402,F401
import numpy.linalg  # noqa: E402,F401
import numpy.random  # noqa: E402,F401
import scipy.linalg  # noqa: E402,F401
import scipy.sparse  # noqa: E402,F401
import scipy.sparse.linalg  # noqa: E402,F401
import math, random, itertools, functools, collections, dataclasses, typing, abc, enum  # noqa: E402,E401,F401
import fractions, decimal, statistics, operator, copy, string, re, textwrap, heapq, bisect  # noqa: E402,E401,F401
import linecache, traceback, warnings, contextlib, numbers, types, weakref  # noqa: E402,E401,F401
import encodings.idna, encodings.ascii, encodings.latin_1, encodings.utf_8  # noqa: E402,E401,F401

import fosssim  # noqa: E402
import fosssim.collisions  # noqa: E402,F401
# The handlers are imported where a scene needs them; here, before the files go.
import fosssim.collisions.ccd, fosssim.collisions.hybrid  # noqa: E402,E401,F401
import fosssim.collisions.penalty, fosssim.collisions.simple  # noqa: E402,E401,F401
import fosssim.forces  # noqa: E402,F401
import fosssim.integrators  # noqa: E402,F401
from fosssim.integrators.common import load_solvers  # noqa: E402
import fosssim.kernels  # noqa: E402,F401
from fosssim import derivatives as _derivatives_module  # noqa: E402,F401
from fosssim.catalogue import Catalogue  # noqa: E402
from fosssim.io.json import scene_from_dict, scene_to_dict  # noqa: E402
from fosssim.io.xml import parse_scene  # noqa: E402
from fosssim.scene import SceneError  # noqa: E402
from fosssim.server import protocol as P  # noqa: E402
from fosssim.server.stepping import LocalStepper, SimulationFailed  # noqa: E402
from fosssim.usercode import UserCode, UserCodeError, load_user_code, problem_of  # noqa: E402
from fosssim.sandbox import limits as L  # noqa: E402
from fosssim.sandbox import wire  # noqa: E402

try:  # loaded now, for after the file system is gone
    import pyseccomp  # noqa: F401
except Exception:  # noqa: BLE001 - reported by the probe; the worker goes on without
    pass

__all__ = ["main"]


class Refused(PermissionError):
    """An operation the sandbox does not allow; ``fosssim_limit`` names the limit."""

    def __init__(self, limit: str, message: str):
        super().__init__(message)
        self.fosssim_limit = limit


def _audit(tmpdir_prefix: str) -> Any:
    """An audit hook naming what is refused (the kernel refuses it anyway where it can)."""
    def hook(event: str, args: tuple[Any, ...]) -> None:
        if event in ("os.fork", "os.forkpty", "os.posix_spawn", "os.spawn", "os.exec",
                     "os.system", "subprocess.Popen", "pty.spawn", "os.startfile"):
            raise Refused("processes", "processes: the sandbox does not let the code start "
                          "processes")
        if event in ("socket.__new__", "socket.connect", "socket.bind", "socket.getaddrinfo",
                     "socket.gethostbyname", "socket.sendto"):
            raise Refused("network", "network: the sandbox has no network")
        if event == "os.kill":
            pid = args[0] if args else None
            if pid != os.getpid():
                raise Refused("processes", "processes: the sandbox does not let the code "
                              "signal other processes")
        if event == "os.killpg":  # a whole group: never only itself
            raise Refused("processes", "processes: the sandbox does not let the code "
                          "signal other processes")
        if event == "open" and args and isinstance(args[0], (str, bytes)):
            path = os.fsdecode(args[0])
            full = os.path.normpath(os.path.join(os.getcwd(), path))
            if not full.startswith(tmpdir_prefix) or (os.path.isabs(path)
                                                       and not os.path.exists(full)
                                                       and not _writes(args)):
                raise Refused("files", f"files: the code may only use files in its own "
                              f"temporary folder, and {path!r} is not there")
    return hook


def _writes(args: tuple[Any, ...]) -> bool:
    """Whether an ``open`` audit event creates or writes (mode string or os.open flags)."""
    mode = args[1] if len(args) > 1 else None
    flags = args[2] if len(args) > 2 else 0
    if isinstance(mode, str):
        return any(c in mode for c in "wax+")
    return bool(isinstance(flags, int) and flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT))


class TimeLimit(BaseException):
    """Raised in the user's code when a request ran past its time (see :class:`Deadline`).

    A BaseException, so that the code's own ``except Exception`` does not swallow it.
    """

    fosssim_limit = "time"


class Deadline:
    """The worker's own clock on each request: at ``call_seconds`` it interrupts the code
    where it is, so that the time limit is told at the user's line.

    A thread waits for the deadline and signals the main thread (SIGUSR1, to itself:
    what the seccomp filter allows); the handler raises :class:`TimeLimit` there if a
    request is still running. Code that never gives control back to Python (a long C
    call), or that catches TimeLimit, is killed by the parent a little later
    (:func:`.pool.hard_seconds`).
    """

    SIGNAL = signal.SIGUSR1

    def __init__(self, seconds: float):
        self.seconds = seconds
        self.active = False  # a request runs; set and read in the main thread only
        self._until: float | None = None
        self._fired = False
        self._cond = threading.Condition()
        self._main = threading.get_ident()
        signal.signal(self.SIGNAL, self._on_signal)
        threading.Thread(target=self._run, name="fosssim-deadline", daemon=True).start()

    def arm(self) -> None:
        with self._cond:
            self._fired = False
            self._until = time.monotonic() + self.seconds
            self._cond.notify()
        self.active = True

    def disarm(self) -> None:
        """The request is done (its answer is about to be sent: never interrupt that)."""
        self.active = False
        with self._cond:
            self._until = None

    def _run(self) -> None:
        with self._cond:
            while True:
                if self._until is None:
                    self._cond.wait()
                    continue
                left = self._until - time.monotonic()
                if left > 0:
                    self._cond.wait(left)
                    continue
                self._until = None
                self._fired = True
                signal.pthread_kill(self._main, self.SIGNAL)

    def _on_signal(self, signum: int, frame: Any) -> None:
        if self.active and self._fired:
            self._fired = False
            raise TimeLimit(f"time: the code ran for more than {self.seconds:g} s without "
                            "finishing (an endless loop?); the sandbox stopped it")


class _Capture(io.TextIOBase):
    """sys.stdout / sys.stderr of the user's code: kept until the next answer."""

    def __init__(self, limit: int):
        self.parts: list[str] = []
        self.size = 0
        self.limit = limit
        self.cut = False

    def writable(self) -> bool:
        return True

    def write(self, s: str) -> int:
        if self.size < self.limit:
            part = s[: self.limit - self.size]
            self.parts.append(part)
            self.size += len(part)
        elif not self.cut:
            self.cut = True
        return len(s)

    def take(self) -> str:
        out = "".join(self.parts)
        if self.cut:
            out += f"\n[... output cut at {self.limit} characters]\n"
        self.parts, self.size, self.cut = [], 0, False
        return out


class Worker:
    """The state of one worker: the user's code, the scene's stepper."""

    def __init__(self, out_fd: int, limits: L.Limits, filename: str,
                 deadline: Deadline | None = None):
        self.out_fd = out_fd
        self.limits = limits
        self.filename = filename
        self.deadline = deadline
        self.code: UserCode | None = None
        self.stepper: LocalStepper | None = None
        self.output = _Capture(limits.output_chars)

    # --- answers -------------------------------------------------------------------
    def reply(self, message: dict[str, Any], payload: bytes = b"") -> None:
        if self.deadline is not None:
            self.deadline.disarm()
        message["output"] = self.output.take()
        try:
            wire.send(self.out_fd, message, payload)
        except (TypeError, ValueError) as exc:  # something of the user's is not JSON
            problem = problem_of(exc, self.filename, "answering")
            problem["message"] = f"the code's results cannot be sent to the page: {exc}"
            wire.send(self.out_fd, {"type": "code_error", "problem": problem, "frames": [],
                                    "output": message["output"]})

    def fail(self, exc: BaseException, during: str, frames: list[bytes] | None = None) -> None:
        problem = problem_of(exc, self.filename, during)
        self.reply({"type": "code_error", "problem": problem, "frames": _sizes(frames or [])},
                   b"".join(frames or []))

    # --- requests ------------------------------------------------------------------
    def handle(self, msg: dict[str, Any]) -> None:
        kind = msg["type"]
        if kind == "start":
            self.start(msg)
        elif kind == "scene":
            self.load_scene(msg)
        elif kind == "advance":
            self.advance(int(msg["steps"]), int(msg.get("every", 1)), bool(msg.get("full")))
        elif kind == "frame":
            self.advance(0, 1, bool(msg.get("full")))
        elif kind == "reset":
            assert self.stepper is not None
            self.stepper.reset()
            self.advance(0, 1, bool(msg.get("full")))
        elif kind == "check_derivatives":
            self.check_derivatives()
        elif kind == "step_from":
            self.step_from(msg)
        else:
            self.reply({"type": "error", "message": f"unknown request {kind!r}"})

    def start(self, msg: dict[str, Any]) -> None:
        try:
            self.code = load_user_code(str(msg["source"]), self.filename)
            summary = self.code.summary()
        # SystemExit and KeyboardInterrupt too: raised by the user's code, they are its
        # errors (no terminal can send the worker a Ctrl+C: it has a session of its own).
        except BaseException as exc:  # noqa: BLE001
            self.fail(exc, "loading the code")
            return
        self.reply({"type": "code_loaded", **summary})

    def load_scene(self, msg: dict[str, Any]) -> None:
        assert self.code is not None
        try:
            if "xml" in msg:
                scene = parse_scene(str(msg["xml"]), str(msg.get("file", "scene.xml")),
                                    catalogue=self.code.catalogue)
            else:
                scene = scene_from_dict(msg["scene"], msg.get("file"), self.code.catalogue)
            stepper = LocalStepper(scene, self.code.catalogue)
        except SceneError as exc:
            self.reply({"type": "problems", "problems": [
                {"kind": p.kind, "index": p.index, "attribute": p.attribute, "message": p.message,
                 "line": p.line, "file": p.file} for p in exc.problems]})
            return
        except BaseException as exc:  # noqa: BLE001 - the user's force failed while built
            self.fail(exc, "building the scene's forces")
            return
        self.stepper = stepper
        self.reply({"type": "loaded", "scene": scene_to_dict(scene), "n": stepper.n,
                    "dt": stepper.dt, "num_steps": stepper.num_steps,
                    "triangles": stepper.triangles, "records_impulses": scene.records_impulses})

    def advance(self, steps: int, every: int, full: bool) -> None:
        stepper = self.stepper
        assert stepper is not None
        frames: list[bytes] = []
        encode = _full_frame if full else (lambda s: s.frame())
        try:
            if steps == 0:
                frames.append(encode(stepper))
            for k in range(1, steps + 1):
                stepper.step_once()
                if k % every == 0 or k == steps:
                    frames.append(encode(stepper))
        except SimulationFailed as exc:
            self.reply({"type": "failed", "message": str(exc), "frames": _sizes(frames)},
                       b"".join(frames))
            return
        except BaseException as exc:  # noqa: BLE001 - the user's code failed in the step
            self.fail(exc, f"step {stepper.step_index + 1}", frames)
            return
        self.reply({"type": "frames", "frames": _sizes(frames), "step": stepper.step_index},
                   b"".join(frames))

    def step_from(self, msg: dict[str, Any]) -> None:
        """One step from each given state (the exercise checker's request): ``x``, ``v`` are
        lists of K flat states, ``start`` the step index of the first; answers K whole frames."""
        stepper = self.stepper
        assert stepper is not None
        sim = stepper.sim
        frames: list[bytes] = []
        start = int(msg.get("start", 0))
        k = 0
        try:
            xs = np.asarray(msg["x"], dtype=np.float64).reshape(-1, 2 * stepper.n)
            vs = np.asarray(msg["v"], dtype=np.float64).reshape(-1, 2 * stepper.n)
            for k in range(len(xs)):
                sim.set_state(xs[k], vs[k], start + k)
                with np.errstate(all="ignore"):  # a state gone NaN is graded, not warned about
                    sim.step()
                frames.append(_full_frame(stepper))
        except BaseException as exc:  # noqa: BLE001 - the user's code failed in the step
            self.fail(exc, f"step {start + k + 1}", frames)
            return
        self.reply({"type": "frames", "frames": _sizes(frames), "step": start + len(frames)},
                   b"".join(frames))

    def check_derivatives(self) -> None:
        from fosssim.derivatives import check_derivatives
        stepper = self.stepper
        assert stepper is not None
        sim = stepper.sim
        try:
            report = check_derivatives(sim.system, sim.x, sim.v)
        except BaseException as exc:  # noqa: BLE001
            self.fail(exc, "checking derivatives")
            return
        self.reply({"type": "derivatives", **report.as_dict()})


def _sizes(frames: list[bytes]) -> list[int]:
    return [len(f) for f in frames]


FULL_HEADER = struct.Struct("<IdddddI")  # step, t, kinetic, potential, px, py, impulse count


def _full_frame(stepper: LocalStepper) -> bytes:
    """The whole state for a trajectory file: header, float64 x, v, then impulses."""
    sim = stepper.sim
    with np.errstate(all="ignore"):
        p = sim.momentum()
        head = FULL_HEADER.pack(sim.step_index, sim.t, sim.kinetic_energy(),
                                sim.potential_energy(), float(p[0]), float(p[1]),
                                len(sim.impulses))
    imp = np.array([(i.type, i.i1, i.i2, i.n[0], i.n[1], i.time) for i in sim.impulses],
                   dtype=np.float64).reshape(-1, 6)
    return head + sim.x.astype("<f8").tobytes() + sim.v.astype("<f8").tobytes() + imp.tobytes()


def main(argv: list[str]) -> int:
    in_fd, out_fd = int(argv[0]), int(argv[1])
    as_root = os.getuid() == 0
    tmpdir = os.getcwd()
    # The compiled kernels are loaded (or compiled) now: after ``confine`` the disk cache
    # cannot be read, nor numba's threads started (one thread: see warm).
    fosssim.kernels.warm(parallel=False)
    # So are the implicit integrators' sparse solvers (their modules and native libraries).
    load_solvers()
    wire.send(out_fd, {"type": "ready", "pid": os.getpid()})
    try:
        msg, _ = wire.receive(in_fd)
    except wire.WireError:
        return 0
    if msg.get("type") != "start":
        return 2
    limits = L.Limits.from_dict(msg.get("limits", {}))
    filename = str(msg.get("filename") or "user.py")
    # Nothing the code prints may reach the parent's terminal or the pipe.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    os.close(devnull)
    missing = L.confine(limits, tmpdir, as_root=as_root and bool(msg.get("chroot", True)),
                        seccomp=bool(msg.get("seccomp", True)))
    prefix = "/" if as_root and msg.get("chroot", True) else os.path.join(os.getcwd(), "")
    # The code's temporary files go to its own folder, wherever it is mounted.
    os.environ["TMPDIR"] = os.environ["HOME"] = os.getcwd()
    tempfile.tempdir = None
    sys.addaudithook(_audit(prefix))
    worker = Worker(out_fd, limits, filename, Deadline(limits.call_seconds))
    sys.stdout = sys.stderr = worker.output  # type: ignore[assignment]
    if missing:
        worker.output.write("".join(f"[sandbox: {m}]\n" for m in missing))
    while True:
        _serve(worker, msg)
        try:
            msg, _ = wire.receive(in_fd)
        except wire.WireError:
            return 0
        if msg.get("type") == "stop":
            return 0


def _serve(worker: Worker, msg: dict[str, Any]) -> None:
    """One request under the worker's deadline."""
    assert worker.deadline is not None
    worker.deadline.arm()
    try:
        worker.handle(msg)
    except TimeLimit as exc:
        # Raised outside the user's code (in the worker's own handling of its failure):
        # nothing of the answer was sent yet, since sending disarms the deadline first.
        worker.reply({"type": "code_error", "frames": [],
                      "problem": problem_of(exc, worker.filename, str(msg.get("type", "")))})
    finally:
        worker.deadline.disarm()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
