"""The rigid bodies' binary frame for the web page (the page draws, the server simulates).

A frame is the protocol's 48-byte header (``server.protocol.FRAME_HEADER_FORMAT``)
with kind ``FRAME_KIND_RIGID``: step, t, kinetic energy (translational +
rotational, J), potential energy (gravity + springs, J), linear momentum
(Σ M V, kg·m/s); then, little-endian:

    offset 48        float64 translational, rotational, angular momentum
                     (L = Σ M (X × V) + I ω about the origin, kg·m²/s)
    offset 72        float32 body[N][6]: X.x, X.y, theta, V.x, V.y, omega
    offset 72 + 24N  uint32 K, the contacts of the step that made the frame
    then             float32 contact[K][4]: position x, y, normal x, y
    then             uint32 pair[K][2]: the two bodies (i0 < i1; the normal
                     points from i0 to i1)

N comes from the ``rigid_loaded`` message. The energies and momenta are float64
because the page plots their drift, which float32 would hide.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["FRAME_KIND_RIGID", "RIGID_BODY_FLOATS", "RIGID_EXTRA_OFFSET", "RIGID_BODIES_OFFSET",
           "encode_rigid_frame", "decode_rigid_frame", "RigidFrame", "rigid_frame_bytes"]

FRAME_KIND_RIGID = 4            # 3 is the particle page's compare runs (FRAME_KIND_VARIANT)
RIGID_BODY_FLOATS = 6          # X.x, X.y, theta, V.x, V.y, omega
_HEADER = "<IIddddd"           # the same layout as protocol.FRAME_HEADER_FORMAT
_HEADER_BYTES = struct.calcsize(_HEADER)
_EXTRA = "<ddd"                # translational, rotational, angular momentum
RIGID_EXTRA_OFFSET = _HEADER_BYTES
RIGID_BODIES_OFFSET = _HEADER_BYTES + struct.calcsize(_EXTRA)
assert (_HEADER_BYTES, RIGID_BODIES_OFFSET) == (48, 72)


def rigid_frame_bytes(n: int, k: int) -> int:
    """The size of a frame of ``n`` bodies and ``k`` contacts, in bytes."""
    return RIGID_BODIES_OFFSET + 4 * RIGID_BODY_FLOATS * n + 4 + 24 * k


def encode_rigid_frame(step: int, t: float, X: ArrayLike, theta: ArrayLike, V: ArrayLike,
                       omega: ArrayLike, *, translational: float, rotational: float,
                       potential: float, momentum: ArrayLike, angular_momentum: float,
                       contact_positions: ArrayLike | None = None,
                       contact_normals: ArrayLike | None = None,
                       contact_pairs: ArrayLike | None = None) -> bytes:
    """The frame of one state (see the module's docstring).

    ``X``, ``V``: (N, 2) m and m/s; ``theta``, ``omega``: (N,) rad and rad/s;
    ``momentum``: (2,); contacts: positions and normals (K, 2), pairs (K, 2) body
    indices (all three or none).
    """
    Xa = np.asarray(X, dtype=np.float64).reshape(-1, 2)
    n = Xa.shape[0]
    bodies = np.empty((n, RIGID_BODY_FLOATS), dtype="<f4")
    bodies[:, 0:2] = Xa
    bodies[:, 2] = np.asarray(theta, dtype=np.float64).reshape(n)
    bodies[:, 3:5] = np.asarray(V, dtype=np.float64).reshape(n, 2)
    bodies[:, 5] = np.asarray(omega, dtype=np.float64).reshape(n)
    if contact_positions is None:
        pos = np.zeros((0, 2))
        nor = np.zeros((0, 2))
        pairs = np.zeros((0, 2), dtype=np.int64)
    else:
        pos = np.asarray(contact_positions, dtype=np.float64).reshape(-1, 2)
        nor = np.asarray(contact_normals, dtype=np.float64).reshape(-1, 2)
        pairs = np.asarray(contact_pairs, dtype=np.int64).reshape(-1, 2)
        if not (len(pos) == len(nor) == len(pairs)):
            raise ValueError(f"contacts: {len(pos)} positions, {len(nor)} normals and "
                             f"{len(pairs)} pairs; expected as many of each")
    p = np.asarray(momentum, dtype=np.float64).reshape(2)
    head = struct.pack(_HEADER, FRAME_KIND_RIGID, step, t, translational + rotational,
                       potential, float(p[0]), float(p[1]))
    extra = struct.pack(_EXTRA, translational, rotational, angular_momentum)
    contacts = np.concatenate([pos, nor], axis=1).astype("<f4")
    return b"".join([head, extra, bodies.tobytes(), struct.pack("<I", len(pos)),
                     contacts.tobytes(), pairs.astype("<u4").tobytes()])


@dataclass
class RigidFrame:
    """A decoded frame: float32 arrays as the page gets them."""

    step: int
    t: float
    kinetic: float
    potential: float
    momentum: tuple[float, float]
    translational: float
    rotational: float
    angular_momentum: float
    X: NDArray[np.float32]        # (N, 2)
    theta: NDArray[np.float32]    # (N,)
    V: NDArray[np.float32]        # (N, 2)
    omega: NDArray[np.float32]    # (N,)
    contact_positions: NDArray[np.float32]  # (K, 2)
    contact_normals: NDArray[np.float32]    # (K, 2)
    contact_pairs: NDArray[np.uint32]       # (K, 2)


def decode_rigid_frame(data: bytes, n: int) -> RigidFrame:
    """A frame of ``n`` bodies back into arrays (the page's decoding, for tests).

    ValueError for a frame of another kind, or whose size does not fit ``n``.
    """
    if len(data) < RIGID_BODIES_OFFSET:
        raise ValueError(f"a rigid-body frame has at least {RIGID_BODIES_OFFSET} bytes, "
                         f"got {len(data)}")
    kind, step, t, ke, pe, px, py = struct.unpack_from(_HEADER, data, 0)
    if kind != FRAME_KIND_RIGID:
        raise ValueError(f"not a rigid-body frame (kind {kind})")
    count_at = RIGID_BODIES_OFFSET + 4 * RIGID_BODY_FLOATS * n
    if len(data) < count_at + 4:
        raise ValueError(f"a rigid-body frame of {n} bodies has at least {count_at + 4} "
                         f"bytes, got {len(data)}")
    (k,) = struct.unpack_from("<I", data, count_at)
    if len(data) != rigid_frame_bytes(n, k):
        raise ValueError(f"a rigid-body frame of {n} bodies and {k} contacts has "
                         f"{rigid_frame_bytes(n, k)} bytes, got {len(data)}")
    tr, rot, L = struct.unpack_from(_EXTRA, data, RIGID_EXTRA_OFFSET)
    bodies = np.frombuffer(data, dtype="<f4", count=RIGID_BODY_FLOATS * n,
                           offset=RIGID_BODIES_OFFSET).reshape(n, RIGID_BODY_FLOATS)
    contacts = np.frombuffer(data, dtype="<f4", count=4 * k, offset=count_at + 4).reshape(k, 4)
    pairs = np.frombuffer(data, dtype="<u4", count=2 * k,
                          offset=count_at + 4 + 16 * k).reshape(k, 2)
    return RigidFrame(step, t, ke, pe, (px, py), tr, rot, L,
                      bodies[:, 0:2].copy(), bodies[:, 2].copy(), bodies[:, 3:5].copy(),
                      bodies[:, 5].copy(), contacts[:, 0:2].copy(), contacts[:, 2:4].copy(),
                      pairs.copy())
