"""Gauss-Seidel sweeps in numpy that give the bits of the sequential loops.

A sweep visits i ascending, then j ascending, and updates in place: cell (i, j)
reads its left and upper neighbours as already updated in this sweep, its right
and lower ones as left by the sweep before. Every cell on an anti-diagonal
i + j = k therefore depends only on diagonals k - 1 (new) and k + 1 (old), so a
whole diagonal can be updated at once with the same operands, in the same
order, as the loops use: the same bits. Sweeps are pipelined too: sweep s + 1
may work on diagonal k - 2 while sweep s works on k (each reads only odd
neighbours of what the other writes), so the 20 sweeps of a 64-grid take
127 + 38 vectorized rounds instead of 20 x 4096 scalar updates.

The neighbour sums add the neighbours present in the loops' order, starting
from the first present one (never from 0.0, which would turn a -0.0 into +0.0).

Each function here has a twin of the same name in ``sweeps_numba`` (the loops,
compiled); ``tests/kinds/fluids`` checks that the two agree bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

# The advection is elementwise numpy already; the kernel modules both offer it (the
# compiled twin as loops) so that a step takes every kernel from one module.
from fosssim.kinds.fluids.advection import advect_cells, advect_u, advect_v

__all__ = ["diffuse_u", "diffuse_v", "pressure", "diffuse_cells", "advect_u", "advect_v",
           "advect_cells"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class _Term:
    """One neighbour of the cells of a round: flat offset, where present, where it comes first."""

    offset: int
    add: BoolArray | None     # present and not first: s = s + t (None: everywhere)
    first: BoolArray | None   # present and first: s = t (None: nowhere)


@dataclass(frozen=True)
class _Round:
    idx: IntArray             # flat indices of the cells updated together
    terms: tuple[_Term, ...]  # in the order of the sum
    count: FloatArray         # neighbours present, per cell (as float64)


@lru_cache(maxsize=64)
def _schedule(shape: tuple[int, int], rows: tuple[int, int], cols: tuple[int, int],
              order: str, iterations: int) -> tuple[_Round, ...]:
    """The rounds of ``iterations`` pipelined sweeps over rows x cols (inclusive ranges).

    ``order`` names the neighbours in the order they are summed (L, R, D, U = left,
    right, down (i + 1), up (i - 1)); a neighbour is present when it lies inside
    the array (diffusion) or inside the domain (pressure: ``order`` in lower case).
    """
    nrows, ncols = shape
    (r0, r1), (c0, c1) = rows, cols
    diagonals: list[tuple[IntArray, IntArray]] = []
    for k in range((r1 - r0) + (c1 - c0) + 1):
        i = np.arange(max(r0, r0 + k - (c1 - c0)), min(r1, r0 + k) + 1)
        j = c0 + k - (i - r0)
        diagonals.append((i, j))
    lo_i, hi_i, lo_j, hi_j = (r0, r1, c0, c1) if order.islower() else (0, nrows - 1, 0, ncols - 1)
    out = []
    for r in range(len(diagonals) + 2 * (iterations - 1) if iterations else 0):
        ks = [r - 2 * s for s in range(iterations) if 0 <= r - 2 * s < len(diagonals)]
        i = np.concatenate([diagonals[k][0] for k in ks])
        j = np.concatenate([diagonals[k][1] for k in ks])
        # The pressure's sum starts from div (always there); diffusion's from a neighbour.
        started = np.full(i.shape, order.islower())
        count = np.zeros(i.shape)
        terms = []
        for name in order.upper():
            di, dj = {"L": (0, -1), "R": (0, 1), "D": (1, 0), "U": (-1, 0)}[name]
            present = ((i + di >= lo_i) & (i + di <= hi_i) & (j + dj >= lo_j) & (j + dj <= hi_j))
            add, first = present & started, present & ~started
            terms.append(_Term(di * ncols + dj, None if add.all() else add,
                               first if first.any() else None))
            started |= present
            count += present
        out.append(_Round(i * ncols + j, tuple(terms), count))
    return tuple(out)


def _neighbour_sum(xf: FloatArray, rnd: _Round, s: FloatArray | None) -> FloatArray:
    """The sum of the present neighbours in order; ``s`` (if given) is the sum's first term."""
    for t in rnd.terms:
        # A neighbour outside the array reads the buffer's margin (see _padded) and is masked.
        val = xf[rnd.idx + t.offset]
        if s is None:
            s = val if t.first is None or t.first.all() else np.where(t.first, val, 0.0)
            continue
        if t.add is None:
            s = s + val
        else:
            summed = np.where(t.add, s + val, s)
            s = summed if t.first is None else np.where(t.first, val, summed)
    assert s is not None
    return s


def _padded(x: FloatArray) -> tuple[FloatArray, int]:
    """A flat copy of ``x`` with one row of margin on both ends, so that every neighbour
    offset of an edge cell indexes the buffer (those reads are masked out)."""
    ncols = x.shape[1]
    buf = np.zeros(x.size + 2 * (ncols + 1))
    buf[ncols + 1:ncols + 1 + x.size] = x.reshape(-1)
    return buf, ncols + 1


def _diffuse(x0: FloatArray, a: float, iterations: int, rows: tuple[int, int],
             cols: tuple[int, int]) -> FloatArray:
    buf, off = _padded(x0)
    b0 = buf.copy()
    for rnd in _schedule(x0.shape, rows, cols, "LRDU", iterations):
        idx = rnd.idx + off
        shifted = _Round(idx, rnd.terms, rnd.count)
        s = _neighbour_sum(buf, shifted, None)
        buf[idx] = (b0[idx] + a * s) / (1.0 + rnd.count * a)
    return buf[off:off + x0.size].reshape(x0.shape).copy()


def diffuse_u(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of u ((N+2, N+1)) over i in 1..N, j in 0..N; ghosts read, not written.

    x[i,j] = (x0[i,j] + a·(left + right + down + up)) / (1 + n·a), n = neighbours in the array.
    """
    n = x0.shape[0] - 2
    return _diffuse(x0, a, iterations, (1, n), (0, n))


def diffuse_v(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of v ((N+1, N+2)) over i in 0..N, j in 1..N (as ``diffuse_u``)."""
    n = x0.shape[0] - 1
    return _diffuse(x0, a, iterations, (0, n), (1, n))


def diffuse_cells(x0: FloatArray, a: float, iterations: int) -> FloatArray:
    """Implicit diffusion of a cell field ((N+2, N+2), the dye) over the fluid cells 1..N;
    the ghosts are read as they are (the caller sets them)."""
    n = x0.shape[0] - 2
    return _diffuse(x0, a, iterations, (1, n), (1, n))


def pressure(div: FloatArray, iterations: int) -> FloatArray:
    """The pressure Poisson solve ((N+2, N+2)) from p = 0: p[i,j] = (div[i,j] + neighbours
    inside 1..N, summed up, down, left, right) / their count."""
    n = div.shape[0] - 2
    buf, off = _padded(np.zeros_like(div))
    dflat, _ = _padded(div)
    for rnd in _schedule(div.shape, (1, n), (1, n), "udlr", iterations):
        idx = rnd.idx + off
        s = _neighbour_sum(buf, _Round(idx, rnd.terms, rnd.count), dflat[idx])
        buf[idx] = s / rnd.count
    return buf[off:off + div.size].reshape(div.shape).copy()
