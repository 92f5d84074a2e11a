"""Fluid trajectories: the original's binary format and a documented .npz.

Binary (the oracle's ``-o``; spec, "Stable fluids"): no header, little-endian,
one frame per state (frame 0 the initial one, then one per step), for N cells
per side (245,140 bytes a frame at N = 64)::

    float64 u_diff (N+2, N+1), v_diff (N+1, N+2), u_adv, v_adv, u, v, d (N+2, N+2)
    uint8   has_fluid (N+2, N+2)          (all 1: every cell holds fluid)
    float64 diff, visc

Frame 0 holds the pattern in u, v and zeros in the recorded fields.

.npz (``np.load``-able): the same fields as arrays with a leading frame axis
(``u`` is (F, N+2, N+1) ...), ``diff`` and ``visc`` (F,), and ``t`` (F,),
``dt`` and ``n`` scalars.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from fosssim.io.trajectory import TrajectoryError, load_npz, read_trajectory_bytes, save_npz
from fosssim.kinds.fluids.state import FluidState

__all__ = ["FluidTrajectory", "FluidBinWriter", "FluidNpzWriter", "read_fluid_bin",
           "read_fluid_npz", "read_fluid_trajectory", "frame_bytes", "FIELDS"]

FloatArray = NDArray[np.float64]

FIELDS = ("u_diff", "v_diff", "u_adv", "v_adv", "u", "v", "d")


def _shapes(n: int) -> dict[str, tuple[int, int]]:
    su, sv, sc = (n + 2, n + 1), (n + 1, n + 2), (n + 2, n + 2)
    return {"u_diff": su, "v_diff": sv, "u_adv": su, "v_adv": sv, "u": su, "v": sv, "d": sc}


def frame_bytes(n: int) -> int:
    """Bytes of one frame for N cells per side."""
    floats = sum(a * b for a, b in _shapes(n).values())
    return 8 * floats + (n + 2) ** 2 + 16


@dataclass
class FluidTrajectory:
    """Frames of a fluid run; every field has a leading frame axis (F, ...)."""

    n: int
    u_diff: FloatArray
    v_diff: FloatArray
    u_adv: FloatArray
    v_adv: FloatArray
    u: FloatArray
    v: FloatArray
    d: FloatArray
    has_fluid: NDArray[np.uint8]
    diff: FloatArray
    visc: FloatArray

    @property
    def num_frames(self) -> int:
        return int(self.u.shape[0])


def _frame_record(state: FluidState, diff: float, visc: float) -> bytes:
    parts = [np.asarray(getattr(state, f), dtype="<f8").tobytes() for f in FIELDS]
    n = state.u.shape[1] - 1
    parts.append(np.ones((n + 2, n + 2), dtype=np.uint8).tobytes())
    parts.append(np.array([diff, visc], dtype="<f8").tobytes())
    return b"".join(parts)


class FluidBinWriter:
    """Streams frames to the binary format as they are computed."""

    def __init__(self, f: BinaryIO, diff: float, visc: float):
        self.f, self.diff, self.visc = f, diff, visc

    def write(self, state: FluidState) -> None:
        self.f.write(_frame_record(state, self.diff, self.visc))


class FluidNpzWriter:
    """Collects frames, then writes the documented .npz."""

    def __init__(self, dt: float, n: int, diff: float, visc: float):
        self.dt, self.n, self.diff, self.visc = dt, n, diff, visc
        self.states: list[FluidState] = []

    def write(self, state: FluidState) -> None:
        self.states.append(state)

    def save(self, path: str | Path) -> None:
        frames = len(self.states)
        n = self.n
        arrays: dict[str, NDArray[np.generic]] = {
            f: np.array([getattr(s, f) for s in self.states]).reshape((frames, *shape))
            for f, shape in _shapes(n).items()}
        arrays["has_fluid"] = np.ones((frames, n + 2, n + 2), dtype=np.uint8)
        arrays["diff"] = np.full(frames, self.diff)
        arrays["visc"] = np.full(frames, self.visc)
        arrays["t"] = np.array([s.step * self.dt for s in self.states])
        arrays["dt"] = np.float64(self.dt)
        arrays["n"] = np.int64(n)
        save_npz(path, arrays)


def read_fluid_bin(path: str | Path, n: int) -> FluidTrajectory:
    """Read a binary fluid trajectory of an N-grid; TrajectoryError if it does not fit."""
    path = Path(path)
    data = read_trajectory_bytes(path)
    size = frame_bytes(n)
    if not data or len(data) % size:
        raise TrajectoryError(
            f"{path}: {len(data)} bytes is not a whole number of fluid frames for a {n}x{n} "
            f"grid ({size} bytes per frame); is it the trajectory of this scene?")
    frames = len(data) // size
    raw = np.frombuffer(data, dtype=np.uint8).reshape(frames, size)
    out: dict[str, NDArray[np.generic]] = {}
    pos = 0
    for f, shape in _shapes(n).items():
        count = 8 * shape[0] * shape[1]
        out[f] = raw[:, pos:pos + count].copy().view("<f8").reshape((frames, *shape)).astype(np.float64)
        pos += count
    cells = (n + 2) ** 2
    has_fluid = raw[:, pos:pos + cells].reshape(frames, n + 2, n + 2).copy()
    tail = raw[:, pos + cells:].copy().view("<f8").astype(np.float64)
    return FluidTrajectory(n=n, has_fluid=has_fluid, diff=tail[:, 0], visc=tail[:, 1],
                           **out)  # type: ignore[arg-type]


def read_fluid_npz(path: str | Path, n: int) -> FluidTrajectory:
    """Read an .npz written by :class:`FluidNpzWriter` for an N-grid."""
    z = load_npz(path, (*FIELDS, "visc"), "fluid")
    frames = int(z["u"].shape[0])
    for f, shape in _shapes(n).items():
        if z[f].shape != (frames, *shape):
            raise TrajectoryError(f"{path}: '{f}' has shape {z[f].shape}, expected "
                                  f"{(frames, *shape)} for a {n}x{n} grid")
    has_fluid = z["has_fluid"] if "has_fluid" in z else np.ones((frames, n + 2, n + 2), np.uint8)
    diff = z["diff"] if "diff" in z else np.zeros(frames)
    return FluidTrajectory(n=n, has_fluid=has_fluid, diff=np.asarray(diff, np.float64),
                           visc=np.asarray(z["visc"], np.float64),
                           **{f: np.asarray(z[f], np.float64) for f in FIELDS})


def read_fluid_trajectory(path: str | Path, n: int) -> FluidTrajectory:
    """By extension: ``.npz`` as fosssim's .npz, anything else as the original's binary."""
    if Path(path).suffix.lower() == ".npz":
        return read_fluid_npz(path, n)
    return read_fluid_bin(path, n)
