"""Trajectories: the original's binary format and a documented .npz.

Binary (the oracle's ``-o``; spec, "Trajectory file"): no header,
little-endian; frame 0 is the initial state, then one frame per step::

    float64 x[2N], float64 v[2N]
    [int32 count, count x (int32 type, int32 i1, int32 i2, float64 n[2], float64 time)]

the bracketed part only when the scene has a collision handler that records
impulses (simple, continuous-time, hybrid).

.npz (``np.load``-able, for analysis): ``t`` (F,), ``x`` and ``v`` (F, 2N),
``kinetic``, ``potential``, ``total`` (F,), ``momentum`` (F, 2), ``dt`` and
``n`` scalars, and when impulses are recorded ``impulses`` (K, 6) rows
(frame, type, i1, i2, nx, ny) with ``impulse_time`` (K,).
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from fosssim.impulse import Impulse

__all__ = ["Trajectory", "TrajectoryError", "BinWriter", "read_bin", "write_bin",
           "read_npz", "NpzWriter", "IMPULSE_DTYPE"]

FloatArray = NDArray[np.float64]

IMPULSE_DTYPE = np.dtype([("type", "<i4"), ("i1", "<i4"), ("i2", "<i4"),
                          ("n", "<f8", (2,)), ("time", "<f8")])  # packed: 36 bytes


class TrajectoryError(ValueError):
    """A trajectory file that does not fit its scene."""


@dataclass
class Trajectory:
    """Frames of a run: ``x`` and ``v`` of shape (F, 2N); ``impulses[k]`` of frame k."""

    x: FloatArray
    v: FloatArray
    impulses: list[list[Impulse]] | None = None
    extras: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    @property
    def num_frames(self) -> int:
        return int(self.x.shape[0])


def read_trajectory_bytes(path: Path) -> bytes:
    """The bytes of the trajectory file at ``path``; TrajectoryError when it cannot be read."""
    try:
        return path.read_bytes()
    except OSError as exc:
        raise TrajectoryError(f"cannot read trajectory {path}: {exc.strerror}") from None


def load_npz(path: str | Path, need: tuple[str, ...], what: str) -> Any:
    """The arrays of the .npz at ``path`` (``np.load``'s mapping); TrajectoryError when it
    cannot be read or lacks any of ``need`` (then it is "not a fosssim ``what`` .npz")."""
    try:
        z = np.load(path)
    except (OSError, ValueError) as exc:
        raise TrajectoryError(f"cannot read {path} as .npz: {exc}") from None
    missing = [k for k in need if k not in z]
    if missing:
        raise TrajectoryError(f"{path} has no {', '.join(missing)} array(s); "
                              f"not a fosssim {what} .npz")
    return z


def save_npz(path: str | Path, arrays: Mapping[str, NDArray[np.generic]]) -> None:
    """Write ``arrays`` as an uncompressed .npz at exactly ``path`` (no suffix added)."""
    with open(path, "wb") as f:
        np.savez(f, **arrays)


def _impulses_bytes(impulses: list[Impulse]) -> bytes:
    rec = np.zeros(len(impulses), dtype=IMPULSE_DTYPE)
    for k, imp in enumerate(impulses):
        rec[k] = (imp.type, imp.i1, imp.i2, imp.n, imp.time)
    return struct.pack("<i", len(impulses)) + rec.tobytes()


class BinWriter:
    """Streams frames to the binary format as they are computed."""

    def __init__(self, f: BinaryIO, with_impulses: bool):
        self.f = f
        self.with_impulses = with_impulses

    def write(self, x: FloatArray, v: FloatArray, impulses: list[Impulse] | None = None) -> None:
        # One write a frame: an interrupt (Ctrl-C) between writes cannot leave half a frame.
        parts = [np.asarray(x, dtype="<f8").tobytes(), np.asarray(v, dtype="<f8").tobytes()]
        if self.with_impulses:
            parts.append(_impulses_bytes(impulses or []))
        self.f.write(b"".join(parts))


def write_bin(path: str | Path, x: FloatArray, v: FloatArray,
              impulses: Iterable[list[Impulse]] | None = None) -> None:
    with open(path, "wb") as f:
        w = BinWriter(f, impulses is not None)
        imps = list(impulses) if impulses is not None else [None] * len(x)
        for xk, vk, ik in zip(x, v, imps):
            w.write(xk, vk, ik)


def read_bin(path: str | Path, n: int, with_impulses: bool) -> Trajectory:
    """Read a binary trajectory of ``n`` particles; raise TrajectoryError if it doesn't fit."""
    path = Path(path)
    data = read_trajectory_bytes(path)
    if n == 0:
        raise TrajectoryError(f"{path}: the scene has no particles, so there is nothing to read")
    state = 32 * n  # x and v: 4N float64
    if not with_impulses:
        if state == 0 or len(data) % state != 0 or not data:
            raise TrajectoryError(
                f"{path}: {len(data)} bytes is not a whole number of frames for {n} particles "
                f"({state} bytes per frame); is it the trajectory of this scene?")
        arr = np.frombuffer(data, dtype="<f8").reshape(-1, 4 * n)
        return Trajectory(arr[:, : 2 * n].copy(), arr[:, 2 * n:].copy(), None)
    xs, vs, imps = [], [], []
    pos = 0
    while pos < len(data):
        if pos + state + 4 > len(data):
            raise TrajectoryError(f"{path}: frame {len(xs)} is cut short at byte {pos} "
                                  f"(expected {state} bytes of state and an impulse count)")
        frame = np.frombuffer(data, dtype="<f8", count=4 * n, offset=pos)
        xs.append(frame[: 2 * n])
        vs.append(frame[2 * n:])
        pos += state
        (count,) = struct.unpack_from("<i", data, pos)
        pos += 4
        size = count * IMPULSE_DTYPE.itemsize
        if count < 0 or pos + size > len(data):
            raise TrajectoryError(f"{path}: frame {len(xs) - 1} claims {count} impulses, "
                                  "more than the file holds; is it the trajectory of this scene?")
        rec = np.frombuffer(data, dtype=IMPULSE_DTYPE, count=count, offset=pos)
        pos += size
        imps.append([Impulse(int(r["type"]), int(r["i1"]), int(r["i2"]),
                             (float(r["n"][0]), float(r["n"][1])), float(r["time"])) for r in rec])
    if not xs:
        raise TrajectoryError(f"{path} is empty")
    return Trajectory(np.array(xs), np.array(vs), imps)


class NpzWriter:
    """Collects frames and energies, then writes the documented .npz."""

    def __init__(self, dt: float, n: int, with_impulses: bool):
        self.dt, self.n, self.with_impulses = dt, n, with_impulses
        self.t: list[float] = []
        self.x: list[FloatArray] = []
        self.v: list[FloatArray] = []
        self.kinetic: list[float] = []
        self.potential: list[float] = []
        self.momentum: list[FloatArray] = []
        self.impulses: list[tuple[int, int, int, int, float, float]] = []
        self.impulse_time: list[float] = []

    def write(self, t: float, x: FloatArray, v: FloatArray, kinetic: float, potential: float,
              momentum: FloatArray, impulses: list[Impulse] | None = None) -> None:
        frame = len(self.t)
        self.t.append(t)
        self.x.append(np.array(x))
        self.v.append(np.array(v))
        self.kinetic.append(kinetic)
        self.potential.append(potential)
        self.momentum.append(np.array(momentum))
        for imp in impulses or []:
            self.impulses.append((frame, imp.type, imp.i1, imp.i2, imp.n[0], imp.n[1]))
            self.impulse_time.append(imp.time)

    def save(self, path: str | Path) -> None:
        k, p = np.array(self.kinetic), np.array(self.potential)
        arrays: dict[str, NDArray[np.float64]] = dict(
            t=np.array(self.t), x=np.array(self.x).reshape(-1, 2 * self.n),
            v=np.array(self.v).reshape(-1, 2 * self.n), kinetic=k, potential=p, total=k + p,
            momentum=np.array(self.momentum).reshape(-1, 2), dt=np.float64(self.dt),
            n=np.int64(self.n))
        if self.with_impulses:
            arrays["impulses"] = np.array(self.impulses, dtype=np.float64).reshape(-1, 6)
            arrays["impulse_time"] = np.array(self.impulse_time, dtype=np.float64)
        save_npz(path, arrays)


def read_npz(path: str | Path) -> Trajectory:
    """Read an .npz written by :class:`NpzWriter` (impulse rows become Impulse lists)."""
    try:
        z = np.load(path)
    except (OSError, ValueError) as exc:
        raise TrajectoryError(f"cannot read {path} as .npz: {exc}") from None
    for key in ("x", "v"):
        if key not in z:
            raise TrajectoryError(f"{path} has no '{key}' array; not a fosssim .npz")
    x, v = z["x"], z["v"]
    impulses = None
    if "impulses" in z:
        impulses = [[] for _ in range(len(x))]
        for row, tm in zip(z["impulses"], z["impulse_time"]):
            impulses[int(row[0])].append(Impulse(int(row[1]), int(row[2]), int(row[3]),
                                                 (float(row[4]), float(row[5])), float(tm)))
    extras = {k: z[k] for k in z.files if k not in ("x", "v", "impulses", "impulse_time")}
    return Trajectory(x, v, impulses, extras)
