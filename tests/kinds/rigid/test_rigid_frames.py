"""The rigid bodies' binary frame (kinds/rigid/frames.py): what the encoder writes decodes
back to the simulation's state, energies, momenta and contacts, at the documented offsets."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from fosssim.kinds.rigid import RigidSimulation
from fosssim.kinds.rigid.demos import box_stack
from fosssim.kinds.rigid.frames import (FRAME_KIND_RIGID, RIGID_BODIES_OFFSET, decode_rigid_frame,
                                        encode_rigid_frame, rigid_frame_bytes)
from fosssim.server import protocol as P
from fosssim.server.rigid_stepping import RigidStepper


def test_the_header_is_the_protocols_and_the_kind_its_own() -> None:
    assert P.FRAME_KIND_RIGID == FRAME_KIND_RIGID
    kinds = {P.FRAME_KIND_POSITIONS, P.FRAME_KIND_FLUID, P.FRAME_KIND_VARIANT}
    assert FRAME_KIND_RIGID not in kinds
    data = encode_rigid_frame(7, 0.07, [[1, 2]], [0.5], [[3, 4]], [6], translational=1.5,
                              rotational=2.5, potential=-3.0, momentum=[8, 9],
                              angular_momentum=10.0)
    assert struct.unpack_from(P.FRAME_HEADER_FORMAT, data) == (FRAME_KIND_RIGID, 7, 0.07, 4.0,
                                                               -3.0, 8.0, 9.0)
    assert struct.unpack_from("<ddd", data, 48) == (1.5, 2.5, 10.0)
    assert list(np.frombuffer(data, "<f4", 6, RIGID_BODIES_OFFSET)) == [1, 2, 0.5, 3, 4, 6]
    assert struct.unpack_from("<I", data, RIGID_BODIES_OFFSET + 24) == (0,)
    assert len(data) == rigid_frame_bytes(1, 0) == 72 + 24 + 4


def test_a_frame_of_a_stack_in_contact_decodes_to_the_simulations_state() -> None:
    stepper = RigidStepper(box_stack())
    stepper.advance(600, 600)  # 0.6 s: the bottom box has landed on the slab
    sim = stepper.sim
    c = sim.contacts
    assert len(c) > 0
    f = decode_rigid_frame(stepper.frame(), stepper.n)
    s = sim.state
    e = sim.energies()
    p, L = sim.momentum()
    assert (f.step, f.t) == (600, sim.t)
    assert f.translational == e["translational"] and f.rotational == e["rotational"]
    assert f.kinetic == e["translational"] + e["rotational"] and f.potential == e["potential"]
    assert f.momentum == (p[0], p[1]) and f.angular_momentum == L
    np.testing.assert_array_equal(f.X, s.X.astype(np.float32))
    np.testing.assert_array_equal(f.theta, s.theta.astype(np.float32))
    np.testing.assert_array_equal(f.V, s.V.astype(np.float32))
    np.testing.assert_array_equal(f.omega, s.omega.astype(np.float32))
    np.testing.assert_array_equal(f.contact_positions, c.positions.astype(np.float32))
    np.testing.assert_array_equal(f.contact_normals, c.normals.astype(np.float32))
    np.testing.assert_array_equal(f.contact_pairs, c.pairs)
    assert (f.contact_pairs[:, 0] < f.contact_pairs[:, 1]).all()
    np.testing.assert_allclose(np.linalg.norm(f.contact_normals, axis=1), 1.0, rtol=1e-6)


def test_frame_zero_has_no_contacts_and_reset_returns_to_it() -> None:
    stepper = RigidStepper(box_stack())
    first = stepper.frame()
    assert decode_rigid_frame(first, stepper.n).contact_positions.shape == (0, 2)
    stepper.advance(10, 5)
    stepper.reset()
    assert stepper.frame() == first


def test_bad_frames_are_refused_with_the_reason() -> None:
    data = encode_rigid_frame(0, 0.0, np.zeros((2, 2)), np.zeros(2), np.zeros((2, 2)),
                              np.zeros(2), translational=0, rotational=0, potential=0,
                              momentum=[0, 0], angular_momentum=0,
                              contact_positions=[[0, 0]], contact_normals=[[0, 1]],
                              contact_pairs=[[0, 1]])
    assert decode_rigid_frame(data, 2).contact_pairs.tolist() == [[0, 1]]
    with pytest.raises(ValueError, match="2 bodies and 1 contacts has 148 bytes, got 147"):
        decode_rigid_frame(data[:-1], 2)
    with pytest.raises(ValueError, match="of 3 bodies"):
        decode_rigid_frame(data, 3)
    with pytest.raises(ValueError, match="not a rigid-body frame"):
        decode_rigid_frame(struct.pack("<I", 1) + data[4:], 2)
    with pytest.raises(ValueError, match="1 positions, 2 normals"):
        encode_rigid_frame(0, 0.0, np.zeros((1, 2)), [0], np.zeros((1, 2)), [0],
                           translational=0, rotational=0, potential=0, momentum=[0, 0],
                           angular_momentum=0, contact_positions=[[0, 0]],
                           contact_normals=[[0, 1], [1, 0]], contact_pairs=[[0, 1]])


def test_the_known_bytes_of_the_front_ends_test() -> None:
    """web/tests/rigid.test.ts decodes these very bytes: both sides read one layout."""
    data = encode_rigid_frame(3, 0.25, [[1.0, -2.0], [0.5, 4.0]], [0.125, -1.0],
                              [[0.0, -1.5], [2.0, 0.0]], [0.75, 0.0], translational=1.125,
                              rotational=0.5, potential=-2.0, momentum=[0.0, -3.0],
                              angular_momentum=1.75, contact_positions=[[0.5, 0.0]],
                              contact_normals=[[0.0, 1.0]], contact_pairs=[[0, 1]])
    assert data.hex() == KNOWN_HEX


KNOWN_HEX = (
    "0400000003000000000000000000d03f000000000000fa3f00000000000000c0"
    "000000000000000000000000000008c0000000000000f23f000000000000e03f"
    "000000000000fc3f0000803f000000c00000003e000000000000c0bf0000403f"
    "0000003f00008040000080bf000000400000000000000000010000000000003f"
    "00000000000000000000803f0000000001000000"
)
