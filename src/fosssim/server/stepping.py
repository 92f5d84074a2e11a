"""Steppers: what a session steps, scene in and binary frames out.

:class:`LocalStepper` runs a :class:`~fosssim.simulation.Simulation` in this
process (built-in code only, in the server; users' code, in a sandboxed
worker). ``fosssim.sandbox.run.SandboxRun`` is the same interface over a worker.
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING, Protocol

import numpy as np

from fosssim.forces.elastic_cst import triangle_strain
from fosssim.scene import Scene, SceneError
from fosssim.server import protocol as P
from fosssim.simulation import Simulation

if TYPE_CHECKING:
    from fosssim.catalogue import Catalogue

__all__ = ["Stepper", "LocalStepper", "SimulationFailed", "encode_q16", "decode_q16"]

_FLOAT32_MAX = float(np.finfo(np.float32).max)


def encode_q16(x: np.ndarray) -> bytes:
    """Positions ``x`` ((N, 2), or flat (2N,) as the simulation keeps them) as a
    FRAME_KIND_POSITIONS_Q16 payload: float64 x0, y0, sx, sy,
    then uint16 q (N, 2) with ``x ~ (x0, y0) + q * (sx, sy)`` (round to nearest: error at most
    s / 2 per coordinate, s = extent / 65535; 1 where the extent is 0).

    The positions are finite here: the stepper stops a state that is not (``step_once``).
    Each coordinate is worked on as one strided column: numpy's reductions and broadcasts
    over an inner axis of length 2 are ten times slower (10 ms against 1 ms at N = 100,000)."""
    x = x.reshape(-1, 2)
    n = len(x)
    q = np.empty((n, 2))
    box: list[float] = []
    steps: list[float] = []
    for c in range(2):
        col = x[:, c]
        lo = float(col.min()) if n else 0.0
        hi = float(col.max()) if n else 0.0
        step = (hi - lo) / 65535.0 if hi > lo else 1.0
        np.subtract(col, lo, out=q[:, c])
        np.divide(q[:, c], step, out=q[:, c])
        box.append(lo)
        steps.append(step)
    np.rint(q, out=q)
    # Round-off in (x - lo) / step may land a hair past 65535: the box's far side.
    np.clip(q, 0.0, 65535.0, out=q)
    return struct.pack(P.Q16_BOX_FORMAT, *box, *steps) + q.astype("<u2").tobytes()


def decode_q16(payload: bytes, n: int, offset: int = 0) -> np.ndarray:
    """The positions (N, 2), float64, of a Q16 payload at ``offset`` (see :func:`encode_q16`)."""
    x0, y0, sx, sy = struct.unpack_from(P.Q16_BOX_FORMAT, payload, offset)
    q = np.frombuffer(payload, dtype="<u2", count=2 * n, offset=offset + P.Q16_BOX_BYTES)
    return q.reshape(n, 2) * np.array([sx, sy]) + np.array([x0, y0])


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

    def __init__(self, scene: Scene, catalogue: Catalogue | None = None):
        self.sim = Simulation(scene, catalogue)  # raises SceneError for what it cannot run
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
        q16 = self.n >= P.Q16_MIN_PARTICLES
        head = P.pack_frame_header(sim.step_index, sim.t, sim.kinetic_energy(),
                                   sim.potential_energy(), float(p[0]), float(p[1]),
                                   P.FRAME_KIND_POSITIONS_Q16 if q16 else P.FRAME_KIND_POSITIONS)
        out = head + (encode_q16(sim.x) if q16 else sim.x.astype("<f4").tobytes())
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
                self.step_once()
            except (SceneError, SimulationFailed):
                raise
            except Exception as exc:  # the integrator's own failure, told to the page
                raise SimulationFailed(f"step {self.sim.step_index + 1} failed: {exc}") from exc
            if k % every == 0 or k == steps:
                frames.append(self.frame())

    def step_once(self) -> None:
        """One step; SimulationFailed if the state is lost. Other exceptions propagate
        (in a worker they are the user's code failing, told at its line)."""
        # Overflow is found below, after the step, and told to the page once.
        with np.errstate(over="ignore", invalid="ignore"):
            self.sim.step()
        # Frames carry float32: a state past its range is as lost as a NaN.
        if not (np.abs(self.sim.x).max(initial=0.0) < _FLOAT32_MAX
                and np.isfinite(self.sim.v).all()):
            raise SimulationFailed(
                f"the state became infinite or NaN at step {self.sim.step_index} "
                f"(t = {self.sim.t:g}); try a smaller dt or another integrator")

    def reset(self) -> None:
        self.sim.reset()


