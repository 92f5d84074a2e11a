"""The course's binary trajectory format and the .npz."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.impulse import PE, PP, Impulse
from fosssim.io.trajectory import NpzWriter, TrajectoryError, read_bin, read_npz, write_bin


def test_bin_round_trip_without_impulses(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    x, v = rng.normal(size=(5, 6)), rng.normal(size=(5, 6))
    write_bin(tmp_path / "t.bin", x, v)
    assert (tmp_path / "t.bin").stat().st_size == 5 * 3 * 32  # no header, 4N float64 a frame
    t = read_bin(tmp_path / "t.bin", 3, with_impulses=False)
    assert np.array_equal(t.x, x) and np.array_equal(t.v, v) and t.impulses is None


def test_bin_round_trip_with_impulses(tmp_path: Path) -> None:
    x, v = np.zeros((3, 4)), np.ones((3, 4))
    imps = [[], [Impulse(PP, 0, 1, (0.5, -0.25), 0.0), Impulse(PE, 1, 0, (1.0, 2.0), 0.3)], []]
    write_bin(tmp_path / "t.bin", x, v, imps)
    # 3 frames of 2 particles (64 bytes) + 3 counts (4 bytes) + 2 records of 36 bytes
    assert (tmp_path / "t.bin").stat().st_size == 3 * 64 + 3 * 4 + 2 * 36
    t = read_bin(tmp_path / "t.bin", 2, with_impulses=True)
    assert t.impulses == imps and np.array_equal(t.v, v)


def test_bin_of_the_wrong_size_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "t.bin").write_bytes(b"\0" * 100)
    with pytest.raises(TrajectoryError, match="not a whole number of frames for 3 particles"):
        read_bin(tmp_path / "t.bin", 3, with_impulses=False)
    with pytest.raises(TrajectoryError, match="cut short|claims"):
        read_bin(tmp_path / "t.bin", 1, with_impulses=True)


def test_npz_holds_time_states_and_energies(tmp_path: Path) -> None:
    w = NpzWriter(dt=0.1, n=1, with_impulses=True)
    w.write(0.0, np.zeros(2), np.ones(2), 1.0, 2.0, np.ones(2))
    w.write(0.1, np.ones(2), np.ones(2), 1.5, 1.5, np.ones(2), [Impulse(2, 0, 0, (0.0, 1.0))])
    w.save(tmp_path / "t.npz")
    z = np.load(tmp_path / "t.npz")
    assert np.allclose(z["t"], [0, 0.1]) and np.allclose(z["total"], [3.0, 3.0])
    assert z["x"].shape == (2, 2) and z["impulses"].shape == (1, 6)
    t = read_npz(tmp_path / "t.npz")
    assert t.impulses == [[], [Impulse(2, 0, 0, (0.0, 1.0), 0.0)]]
