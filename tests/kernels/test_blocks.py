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


def test_listed_ends_are_gathered_globally_and_added_locally() -> None:
    _, m, _, edges, _ = cloth_arrays(250)
    i, j = edges[:, 0], edges[:, 1]
    b = split(i, j, len(m), 2)
    assert np.array_equal(b.gi, i[b.pairs]) and np.array_equal(b.gj, j[b.pairs])
    for t in range(2):
        e = slice(b.offsets[t], b.offsets[t + 1])
        lo, hi = b.starts[t], b.starts[t + 1]
        for ends, local in ((b.gi[e], b.si[e]), (b.gj[e], b.sj[e])):
            owned = (ends >= lo) & (ends < hi)
            assert np.array_equal(local[owned], ends[owned] - lo)
            assert np.all(local[~owned] == -1)
        # every listed pair has at least one end the block owns
        assert np.all((b.si[e] >= 0) | (b.sj[e] >= 0))


def test_one_block_where_a_split_does_not_pay() -> None:
    _, m, _, edges, _ = cloth_arrays(20)
    assert split(edges[:, 0], edges[:, 1], len(m), 2).count == 1  # small
    assert split(edges[:, 0], edges[:, 1], len(m), 1).count == 1  # one thread
    rng = np.random.default_rng(0)
    n = PARALLEL_THRESHOLD
    i = rng.integers(0, n, 2 * n)
    j = (i + 1 + rng.integers(0, n - 1, 2 * n)) % n
    assert split(i, j, n, 2).count == 1  # pairs joining far-apart particles
