"""The fluid's binary frame for the web page (the page draws, the server simulates).

A frame is the protocol's 48-byte header (``server.protocol.FRAME_HEADER_FORMAT``)
with kind ``FRAME_KIND_FLUID``: step, t, kinetic energy, potential energy (0: a
fluid has none), momentum (h² Σu, h² Σv); then four float32 layers of N x N values,
one per fluid cell, row-major with row 0 at the top wall (the grid's i = 1):

    dye, u at the cell centres, v at the cell centres (downwards), pressure

(4·16·N² bytes: 64 KiB at N = 64). Centre velocities are the means of the two
faces of each cell; the pressure is the last projection's (for the optional layer).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.fluids.state import FluidState

__all__ = ["FRAME_KIND_FLUID", "FLUID_LAYERS", "encode_fluid_frame", "decode_fluid_frame",
           "FluidFrame", "cell_velocities"]

FRAME_KIND_FLUID = 2
FLUID_LAYERS = ("dye", "u", "v", "pressure")
_HEADER = "<IIddddd"  # the same layout as protocol.FRAME_HEADER_FORMAT
_HEADER_BYTES = struct.calcsize(_HEADER)

FloatArray = NDArray[np.float64]


def cell_velocities(state: FluidState) -> tuple[FloatArray, FloatArray]:
    """(u, v) at the centres of the fluid cells, each (N, N)."""
    n = state.u.shape[1] - 1
    uc = 0.5 * (state.u[1:n + 1, 0:n] + state.u[1:n + 1, 1:n + 1])
    vc = 0.5 * (state.v[0:n, 1:n + 1] + state.v[1:n + 1, 1:n + 1])
    return uc, vc


def encode_fluid_frame(state: FluidState, dt: float, kinetic: float) -> bytes:
    """The frame of ``state`` (see the module's docstring)."""
    n = state.u.shape[1] - 1
    h2 = 1.0 / (n * n)
    with np.errstate(over="ignore", invalid="ignore"):
        uc, vc = cell_velocities(state)
        head = struct.pack(_HEADER, FRAME_KIND_FLUID, state.step, state.step * dt, kinetic, 0.0,
                           float(h2 * state.u.sum()), float(h2 * state.v.sum()))
        layers = np.stack([state.d[1:n + 1, 1:n + 1], uc, vc, state.pressure[1:n + 1, 1:n + 1]])
        return head + layers.astype("<f4").tobytes()


@dataclass
class FluidFrame:
    step: int
    t: float
    kinetic: float
    momentum: tuple[float, float]
    dye: NDArray[np.float32]       # (N, N)
    u: NDArray[np.float32]
    v: NDArray[np.float32]
    pressure: NDArray[np.float32]


def decode_fluid_frame(data: bytes, n: int) -> FluidFrame:
    """A frame back into arrays (the page's decoding, for tests)."""
    kind, step, t, ke, _pe, px, py = struct.unpack_from(_HEADER, data, 0)
    if kind != FRAME_KIND_FLUID:
        raise ValueError(f"not a fluid frame (kind {kind})")
    need = _HEADER_BYTES + 16 * n * n
    if len(data) != need:
        raise ValueError(f"a fluid frame of a {n}x{n} grid has {need} bytes, got {len(data)}")
    layers = np.frombuffer(data, dtype="<f4", offset=_HEADER_BYTES).reshape(4, n, n)
    return FluidFrame(step, t, ke, (px, py), *(layers[k].copy() for k in range(4)))
