"""A fixed split of the particles into contiguous blocks, for per-particle gathers.

Each block owns particles ``[starts[t], starts[t+1])`` and visits the pairs that touch
them, in pair order: ``pairs[offsets[t]:offsets[t+1]]`` (with one block, every pair:
``pairs`` is then empty and ``offsets`` is [0, K]). A block adds a pair's gradient to
the ends it owns only, so each particle's sum has the terms, in the order, of the numpy
path's scatter (a CSR product whose rows sum in pair order), whatever the number of
blocks: the number of blocks changes speed only, never results.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fosssim.kernels.tuning import ThreadTuner

__all__ = ["Blocks", "split", "one_block", "PARALLEL_THRESHOLD"]

IntArray = NDArray[np.int64]

# Below this many pairs + particles one block is faster: a parallel launch costs ~10 us on
# an idle machine, and up to a scheduler's time slice (milliseconds) where other processes
# hold the cores and the second thread has to wait for one.
PARALLEL_THRESHOLD = 200_000
# A split whose blocks together visit more than this many times the pairs (pairs joining
# far-apart particles) is not worth it: one block then.
MAX_OVERLAP = 1.25


@dataclass(frozen=True)
class Blocks:
    """``starts`` (B+1,) particle boundaries; ``offsets`` (B+1,) and ``pairs`` (P,): each
    block's pair indices, ascending (empty with one block: it takes pairs 0..K-1);
    ``tuner``: how many threads the blocks run on, by measuring (``kernels.tuning``)."""

    starts: IntArray
    offsets: IntArray
    pairs: IntArray
    tuner: ThreadTuner = field(default_factory=lambda: ThreadTuner(1), compare=False,
                               repr=False)

    @property
    def count(self) -> int:
        return int(self.starts.size - 1)


def one_block(n: int, k: int) -> Blocks:
    """All n particles and all k pairs in one block."""
    return Blocks(np.array([0, n], np.int64), np.array([0, k], np.int64), np.zeros(0, np.int64))


def split(i: IntArray, j: IntArray, n: int, parts: int) -> Blocks:
    """Blocks for pairs (i, j) (K,) over n particles: ``parts`` blocks of equal particle
    counts where that pays (see MAX_OVERLAP, PARALLEL_THRESHOLD), else one block."""
    k = int(i.size)
    if parts <= 1 or n < 2 * parts or k + n < PARALLEL_THRESHOLD:
        return one_block(n, k)
    starts = np.linspace(0, n, parts + 1).round().astype(np.int64)
    # block of each particle; a pair belongs to the blocks of its two ends
    owner = np.repeat(np.arange(parts, dtype=np.int64), np.diff(starts))
    bi, bj = owner[i], owner[j]
    lists = [np.flatnonzero((bi == t) | (bj == t)) for t in range(parts)]
    sizes = np.array([len(a) for a in lists], np.int64)
    if sizes.sum() > MAX_OVERLAP * k:
        return one_block(n, k)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    return Blocks(starts, offsets, np.concatenate(lists).astype(np.int64), ThreadTuner(parts))
