"""A fixed split of the particles into contiguous blocks, for per-particle gathers.

Each block owns particles ``[starts[t], starts[t+1])`` and visits the pairs that touch
them, in pair order: ``pairs[offsets[t]:offsets[t+1]]`` (with one block, every pair:
``pairs`` is then empty and ``offsets`` is [0, K]). A block adds a pair's gradient to
the ends it owns only, so each particle's sum has the terms, in the order, of the numpy
path's scatter (a CSR product whose rows sum in pair order), whatever the number of
blocks: the number of blocks changes speed only, never results.

Each listed pair carries its ends twice: ``gi``, ``gj`` to gather from, and ``si``, ``sj``
relative to the block's first particle to add to (-1 for an end another block owns). So a
block's loop reads its pairs' ends in sequence, as the one-block loop does, and tests one
sign an end: on one thread, 13 % slower than the one-block loop, against 35 % when the ends
were looked up through ``pairs`` and compared with the block's bounds.
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import reduce

import numpy as np
from numpy.typing import NDArray

from fosssim.kernels.tuning import ThreadTuner

__all__ = ["Blocks", "TupleBlocks", "split", "split_tuples", "one_block", "one_tuple_block",
           "listed", "PARALLEL_THRESHOLD"]

IntArray = NDArray[np.int64]

# Below this many pairs + particles one block is faster: a parallel launch costs ~10 us on
# an idle machine, and up to a scheduler's time slice (milliseconds) where other processes
# hold the cores and the second thread has to wait for one (the tuner then picks one
# thread). Measured on two idle cores: two blocks step a 60x60 cloth (18,000 springs and
# particles) 1.4x faster than one, a 100x100 cloth 1.5x.
PARALLEL_THRESHOLD = 20_000
# A split whose blocks together visit more than this many times the pairs (pairs joining
# far-apart particles) is not worth it: one block then.
MAX_OVERLAP = 1.25


@dataclass(frozen=True)
class Blocks:
    """``starts`` (B+1,) particle boundaries; ``offsets`` (B+1,) and ``pairs`` (P,): each
    block's pair indices, ascending (empty with one block: it takes pairs 0..K-1);
    ``gi``, ``gj`` (P,): the listed pairs' ends; ``si``, ``sj`` (P,): the same less the
    block's first particle, or -1 where the end is another block's (``pairs`` and these
    four: int32, or int64 past 2^31 particles or pairs);
    ``tuner``: how many threads the blocks run on, by measuring (``kernels.tuning``)."""

    starts: IntArray
    offsets: IntArray
    pairs: NDArray[np.integer]
    gi: NDArray[np.integer]
    gj: NDArray[np.integer]
    si: NDArray[np.integer]
    sj: NDArray[np.integer]
    tuner: ThreadTuner = field(default_factory=lambda: ThreadTuner(1), compare=False,
                               repr=False)

    @property
    def count(self) -> int:
        return int(self.starts.size - 1)


def one_block(n: int, k: int) -> Blocks:
    """All n particles and all k pairs in one block."""
    none = np.zeros(0, np.int32)  # (the listed arrays' type, so that kernels compile once)
    return Blocks(np.array([0, n], np.int64), np.array([0, k], np.int64), none, none, none,
                  none, none)


def listed(i: IntArray, j: IntArray, starts: IntArray, lists: list[IntArray]) -> Blocks:
    """Blocks of particles ``[starts[t], starts[t+1])`` visiting the pairs ``lists[t]``
    (ascending) of pairs (i, j). The listed arrays are 32-bit where the counts allow it
    (half the bytes to read: a 1000x1000 cloth's step measured 6 % faster)."""
    sizes = np.array([len(a) for a in lists], np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    small = max(int(starts[-1]), int(i.size)) < 2**31 - 1
    index = np.int32 if small else np.int64
    ends: dict[str, list[NDArray[np.integer]]] = {"gi": [], "gj": [], "si": [], "sj": []}
    for t, pairs in enumerate(lists):  # block by block: a big cloth's temporaries stay small
        lo, hi = int(starts[t]), int(starts[t + 1])
        for end, g, s in ((i[pairs], "gi", "si"), (j[pairs], "gj", "sj")):
            ends[g].append(end.astype(index))
            ends[s].append(np.where((end >= lo) & (end < hi), end - lo, -1).astype(index))
    return Blocks(starts.astype(np.int64), offsets, np.concatenate(lists).astype(index),
                  *(np.concatenate(ends[name]) for name in ("gi", "gj", "si", "sj")),
                  ThreadTuner(len(lists)))


def _membership(ends: Sequence[IntArray], n: int, parts: int,
                work: int) -> tuple[IntArray, IntArray, list[IntArray]] | None:
    """For instances with ends ``ends`` (one (K,) array per end) over n particles: the
    boundaries of ``parts`` blocks of equal particle counts (parts+1,), each particle's block
    (n,), and each block's instances (those with an end in it, ascending); None where one
    block pays better: ``work`` (the instances' ends and the particles) under
    PARALLEL_THRESHOLD, or blocks that together visit more than MAX_OVERLAP times the
    instances."""
    if parts <= 1 or n < 2 * parts or work < PARALLEL_THRESHOLD:
        return None
    starts = np.linspace(0, n, parts + 1).round().astype(np.int64)
    owner = np.repeat(np.arange(parts, dtype=np.int64), np.diff(starts))
    blocks_of = [owner[e] for e in ends]  # an instance belongs to the blocks of its ends
    lists = [np.flatnonzero(reduce(operator.or_, (b == t for b in blocks_of)))
             for t in range(parts)]
    if sum(len(a) for a in lists) > MAX_OVERLAP * int(ends[0].size):
        return None
    return starts, owner, lists


def split(i: IntArray, j: IntArray, n: int, parts: int) -> Blocks:
    """Blocks for pairs (i, j) (K,) over n particles: ``parts`` blocks of equal particle
    counts where that pays (see MAX_OVERLAP, PARALLEL_THRESHOLD), else one block."""
    k = int(i.size)
    found = _membership((i, j), n, parts, k + n)
    if found is None:
        return one_block(n, k)
    starts, _, lists = found
    return listed(i, j, starts, lists)


@dataclass(frozen=True)
class TupleBlocks:
    """The same split for instances of d particles each (triangles: d = 3): ``starts`` (B+1,)
    particle boundaries; ``offsets`` (B+1,) and ``listed`` (P,): each block's instances,
    ascending (empty with one block: it takes them all); ``owned`` (P, d): each listed
    instance's particles less the block's first, or -1 where another block owns the particle
    (int32, or int64 past 2^31); ``tuner`` as for :class:`Blocks`."""

    starts: IntArray
    offsets: IntArray
    listed: NDArray[np.integer]
    owned: NDArray[np.integer]
    tuner: ThreadTuner = field(default_factory=lambda: ThreadTuner(1), compare=False,
                               repr=False)

    @property
    def count(self) -> int:
        return int(self.starts.size - 1)


def one_tuple_block(n: int, k: int, d: int) -> TupleBlocks:
    """All n particles and all k instances of d particles in one block."""
    return TupleBlocks(np.array([0, n], np.int64), np.array([0, k], np.int64),
                       np.zeros(0, np.int32), np.zeros((0, d), np.int32))


def split_tuples(ends: IntArray, n: int, parts: int) -> TupleBlocks:
    """Blocks for instances ``ends`` (K, d) over n particles, as :func:`split` makes them for
    pairs (one block below the threshold, or where the blocks would overlap too much)."""
    k, d = ends.shape
    found = _membership(tuple(ends.T), n, parts, d * k + n)
    if found is None:
        return one_tuple_block(n, k, d)
    starts, owner, lists = found
    index = np.int32 if max(n, k) < 2**31 - 1 else np.int64
    owned = [np.where(owner[ends[a]] == t, ends[a] - starts[t], -1) for t, a in enumerate(lists)]
    offsets = np.concatenate([[0], np.cumsum([len(a) for a in lists])]).astype(np.int64)
    return TupleBlocks(starts, offsets, np.concatenate(lists).astype(index),
                       np.concatenate(owned).astype(index), ThreadTuner(parts))
