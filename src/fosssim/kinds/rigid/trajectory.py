"""Rigid-body trajectories: the original's binary format and a documented .npz.

Binary (the oracle's ``-o``; spec, "Trajectory file"): little-endian float64, no
header, for N bodies and K steps::

    state(0); start info; per-step(0); then state(k), per-step(k) for k = 1..K

    state      per body X.x, X.y, theta, V.x, V.y, omega                  (6N)
    start info M[N], X0[N] (x, y per body), I[N]                          (4N)
    per-step   P[N] (x, y) = M V, Lcom[N] = M (X × V), Lspin[N] = I omega,
               Tcom[N] = ½ M |V|², Tspin[N] = ½ I omega², U (one value)   (6N + 1)

Size 8 · (4N + (K + 1)(12N + 1)) bytes.

.npz (``np.load``-able): ``states`` (F, N, 6) in the state layout, ``P`` (F, N, 2),
``Lcom``, ``Lspin``, ``Tcom``, ``Tspin`` (F, N), ``U`` (F,), ``M``, ``I`` (N,), ``X0``
(N, 2), ``t`` (F,), ``dt`` scalar.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np
from numpy.typing import NDArray

from fosssim.io.trajectory import TrajectoryError, load_npz, read_trajectory_bytes, save_npz
from fosssim.kinds.rigid.model import RigidModel
from fosssim.kinds.rigid.readouts import per_body, potential_energy
from fosssim.kinds.rigid.state import RigidState

__all__ = ["RigidTrajectory", "RigidBinWriter", "RigidNpzWriter", "read_rigid_bin",
           "read_rigid_npz", "read_rigid_trajectory", "file_bytes", "PER_STEP"]

FloatArray = NDArray[np.float64]

PER_STEP = ("P", "Lcom", "Lspin", "Tcom", "Tspin")


def file_bytes(n: int, steps: int) -> int:
    """Bytes of the binary file of N bodies over K steps: 8 · (4N + (K + 1)(12N + 1))."""
    return 8 * (4 * n + (steps + 1) * (12 * n + 1))


@dataclass
class RigidTrajectory:
    """F frames of a rigid-body run (frame 0 the initial state)."""

    n: int
    M: FloatArray          # (N,)
    X0: FloatArray         # (N, 2)
    I: FloatArray          # (N,)  # noqa: E741
    states: FloatArray     # (F, N, 6): X.x, X.y, theta, V.x, V.y, omega
    P: FloatArray          # (F, N, 2)
    Lcom: FloatArray       # (F, N)
    Lspin: FloatArray
    Tcom: FloatArray
    Tspin: FloatArray
    U: FloatArray          # (F,)

    @property
    def num_frames(self) -> int:
        return int(self.states.shape[0])

    def state(self, k: int) -> RigidState:
        return RigidState.from_flat(self.states[k], k)


def _start_record(model: RigidModel) -> bytes:
    return np.concatenate([model.M, model.X0.reshape(-1), model.I]).astype("<f8").tobytes()


def _per_step_record(model: RigidModel, state: RigidState) -> bytes:
    b = per_body(model, state)
    parts = [b["P"].reshape(-1), *(b[f] for f in PER_STEP[1:]),
             np.array([potential_energy(model, state)])]
    return np.concatenate(parts).astype("<f8").tobytes()


class RigidBinWriter:
    """Streams frames to the binary format as they are computed (the first is frame 0)."""

    def __init__(self, f: BinaryIO, model: RigidModel):
        self.f, self.model = f, model
        self.frames = 0

    def write(self, state: RigidState) -> None:
        out = [state.flat().astype("<f8").tobytes()]
        if self.frames == 0:
            out.append(_start_record(self.model))
        out.append(_per_step_record(self.model, state))
        self.f.write(b"".join(out))
        self.frames += 1


class RigidNpzWriter:
    """Collects frames, then writes the documented .npz."""

    def __init__(self, model: RigidModel):
        self.model = model
        self.states: list[RigidState] = []

    def write(self, state: RigidState) -> None:
        self.states.append(state)

    def save(self, path: str | Path) -> None:
        model, n = self.model, self.model.n
        rows = [per_body(model, s) for s in self.states]
        arrays: dict[str, NDArray[np.generic]] = {
            "states": np.array([s.flat() for s in self.states]).reshape(-1, n, 6),
            "U": np.array([potential_energy(model, s) for s in self.states]),
            "M": model.M, "I": model.I, "X0": model.X0,
            "t": np.array([s.step * model.dt for s in self.states]),
            "dt": np.float64(model.dt)}
        arrays["P"] = np.array([r["P"] for r in rows]).reshape(-1, n, 2)
        for f in PER_STEP[1:]:
            arrays[f] = np.array([r[f] for r in rows]).reshape(-1, n)
        save_npz(path, arrays)


def read_rigid_bin(path: str | Path, n: int) -> RigidTrajectory:
    """Read a binary rigid-body trajectory of N bodies; TrajectoryError if it does not fit."""
    path = Path(path)
    data = read_trajectory_bytes(path)
    frame = 8 * (12 * n + 1)
    head = 8 * 4 * n
    if len(data) < head + frame or (len(data) - head) % frame:
        raise TrajectoryError(
            f"{path}: {len(data)} bytes is not a rigid-body trajectory of {n} bodies (expected "
            f"8·(4N + F·(12N + 1)) = {head} + F·{frame} bytes for F >= 1 frames); is it the "
            "trajectory of this scene?")
    frames = (len(data) - head) // frame
    values = np.frombuffer(data, dtype="<f8").astype(np.float64)
    state0 = values[:6 * n]
    start = values[6 * n:10 * n]
    rest = np.concatenate([state0, values[10 * n:]]).reshape(frames, 12 * n + 1)
    return _from_rows(n, start, rest)


def _from_rows(n: int, start: FloatArray, rows: FloatArray) -> RigidTrajectory:
    f = rows.shape[0]
    s = 6 * n
    return RigidTrajectory(
        n=n, M=start[:n].copy(), X0=start[n:3 * n].reshape(n, 2).copy(), I=start[3 * n:4 * n].copy(),
        states=rows[:, :s].reshape(f, n, 6).copy(),
        P=rows[:, s:s + 2 * n].reshape(f, n, 2).copy(),
        Lcom=rows[:, s + 2 * n:s + 3 * n].copy(), Lspin=rows[:, s + 3 * n:s + 4 * n].copy(),
        Tcom=rows[:, s + 4 * n:s + 5 * n].copy(), Tspin=rows[:, s + 5 * n:s + 6 * n].copy(),
        U=rows[:, s + 6 * n].copy())


def read_rigid_npz(path: str | Path, n: int) -> RigidTrajectory:
    """Read an .npz written by :class:`RigidNpzWriter` for N bodies."""
    z = load_npz(path, ("states", "M", "X0", "I", "U", *PER_STEP), "rigid-body")
    states = np.asarray(z["states"], np.float64)
    if states.ndim != 3 or states.shape[1:] != (n, 6):
        raise TrajectoryError(f"{path}: 'states' has shape {states.shape}, expected (F, {n}, 6) "
                              f"for a scene of {n} bodies")
    f = states.shape[0]
    shapes = {"M": (n,), "I": (n,), "X0": (n, 2), "U": (f,), "P": (f, n, 2),
              **{k: (f, n) for k in PER_STEP[1:]}}
    for k, shape in shapes.items():
        if z[k].shape != shape:
            raise TrajectoryError(f"{path}: '{k}' has shape {z[k].shape}, expected {shape}")
    return RigidTrajectory(n=n, M=np.asarray(z["M"], np.float64), X0=np.asarray(z["X0"], np.float64),
                           I=np.asarray(z["I"], np.float64), states=states,
                           U=np.asarray(z["U"], np.float64),
                           **{k: np.asarray(z[k], np.float64) for k in PER_STEP})


def read_rigid_trajectory(path: str | Path, n: int) -> RigidTrajectory:
    """By extension: ``.npz`` as fosssim's .npz, anything else as the original's binary."""
    if Path(path).suffix.lower() == ".npz":
        return read_rigid_npz(path, n)
    return read_rigid_bin(path, n)
