"""The split of particles into blocks: every pair touching a block is in its list, in order."""

from __future__ import annotations

import numpy as np

from fosssim.demos import cloth_arrays
from fosssim.kernels.blocks import PARALLEL_THRESHOLD, split


def test_cloth_blocks_list_each_touching_spring_once_in_order() -> None:
    _, m, _, edges, _ = cloth_arrays(250)
    i, j = edges[:, 0], edges[:, 1]
    n = len(m)
    b = split(i, j, n, 3)
    assert b.count == 3 and b.starts[0] == 0 and b.starts[-1] == n
    for t in range(3):
        lst = b.pairs[b.offsets[t]:b.offsets[t + 1]]
        lo, hi = b.starts[t], b.starts[t + 1]
        touching = np.flatnonzero(((i >= lo) & (i < hi)) | ((j >= lo) & (j < hi)))
        assert np.array_equal(lst, touching)  # exactly these, ascending
    assert b.pairs.size < 1.1 * len(i)  # a cloth's blocks share few springs


def test_one_block_where_a_split_does_not_pay() -> None:
    _, m, _, edges, _ = cloth_arrays(20)
    assert split(edges[:, 0], edges[:, 1], len(m), 2).count == 1  # small
    assert split(edges[:, 0], edges[:, 1], len(m), 1).count == 1  # one thread
    rng = np.random.default_rng(0)
    n = PARALLEL_THRESHOLD
    i = rng.integers(0, n, 2 * n)
    j = (i + 1 + rng.integers(0, n - 1, 2 * n)) % n
    assert split(i, j, n, 2).count == 1  # pairs joining far-apart particles
