"""Frames of large scenes carry 16-bit positions (FRAME_KIND_POSITIONS_Q16)."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from fosssim.demos import cloth
from fosssim.server import protocol as P
from fosssim.server.stepping import LocalStepper, decode_q16, encode_q16


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_round_trip_within_half_a_step_of_the_box(seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(5000, 2)) * rng.uniform(0.01, 100.0, size=2) + rng.uniform(-1e3, 1e3, size=2)
    payload = encode_q16(x)
    assert len(payload) == P.Q16_BOX_BYTES + 4 * len(x)
    y = decode_q16(payload, len(x))
    step = (x.max(axis=0) - x.min(axis=0)) / 65535.0
    err = np.abs(y - x) / step
    assert err.max() <= 0.5 + 1e-6
    # Both ends of the box are reached exactly.
    q = np.frombuffer(payload, dtype="<u2", offset=P.Q16_BOX_BYTES).reshape(-1, 2)
    assert (q.min(axis=0) == 0).all() and (q.max(axis=0) == 65535).all()


def test_a_flat_axis_and_a_single_particle() -> None:
    x = np.array([[3.0, -1.0], [5.0, -1.0]])
    np.testing.assert_allclose(decode_q16(encode_q16(x), 2), x, rtol=0, atol=2.0 / 65535)
    one = np.array([[0.25, 7.5]])
    np.testing.assert_array_equal(decode_q16(encode_q16(one), 1), one)


def _kind(frame: bytes) -> int:
    return struct.unpack_from("<I", frame, P.FRAME_OFFSETS["kind"])[0]


def test_small_scenes_keep_float32_frames() -> None:
    stepper = LocalStepper(cloth(g=20, shear=False))
    frame = stepper.advance(3, 1)[-1]
    assert _kind(frame) == P.FRAME_KIND_POSITIONS
    assert len(frame) == P.FRAME_HEADER_BYTES + 8 * stepper.n


def test_large_scenes_send_q16_frames_close_to_the_state() -> None:
    g = int(np.ceil(np.sqrt(P.Q16_MIN_PARTICLES)))
    stepper = LocalStepper(cloth(g=g, shear=False, dt=1e-4))
    assert stepper.n >= P.Q16_MIN_PARTICLES
    frame = stepper.advance(2, 1)[-1]
    assert _kind(frame) == P.FRAME_KIND_POSITIONS_Q16
    assert len(frame) == P.FRAME_HEADER_BYTES + P.Q16_BOX_BYTES + 4 * stepper.n
    step, t = struct.unpack_from("<Id", frame, P.FRAME_OFFSETS["step"])
    assert step == 2 and t == pytest.approx(2e-4)
    x = stepper.sim.x.reshape(-1, 2)
    y = decode_q16(frame, stepper.n, P.FRAME_HEADER_BYTES)
    extent = x.max(axis=0) - x.min(axis=0)
    assert (np.abs(y - x) <= extent / 65535.0 * (0.5 + 1e-6)).all()
    # Half the bytes of the float32 frame.
    assert len(frame) < 0.51 * (P.FRAME_HEADER_BYTES + 8 * stepper.n)


def test_every_frame_kind_is_its_own() -> None:
    kinds = [P.FRAME_KIND_POSITIONS, P.FRAME_KIND_POSITIONS_Q16, P.FRAME_KIND_FLUID,
             P.FRAME_KIND_VARIANT, P.FRAME_KIND_RIGID]
    assert len(set(kinds)) == len(kinds)


@pytest.mark.parametrize("g", [20, 182])
def test_the_frame_size_the_sandbox_checks_is_the_steppers(g: int) -> None:
    # A user's run steps in a worker with the same LocalStepper; the server checks each
    # frame's size against positions_frame_bytes (sandbox/run.py).
    stepper = LocalStepper(cloth(g=g, shear=False, dt=1e-4))
    assert len(stepper.frame()) == P.positions_frame_bytes(stepper.n, len(stepper.triangles))
