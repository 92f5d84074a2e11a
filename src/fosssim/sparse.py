"""Sparse Hessian assembly with a cached pattern.

Forces write their Hessian entries as triplets (row, col, value) into a
:class:`Triplets`. Their row and column arrays depend only on the scene's
topology, so a force builds them once and passes the *same array objects* at
every step; :class:`Assembler` notices that and reuses the sorted pattern,
turning assembly into one ``np.bincount`` over the values instead of a fresh
COO -> CSC conversion (sort) per step.

Fixed particles: rows and columns of fixed degrees of freedom are replaced by
the identity (the spec's rule for the implicit integrators).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

__all__ = ["Triplets", "Assembler", "local_pattern", "pair_dofs", "particle_dofs"]

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]


def pair_dofs(i: IntArray, j: IntArray) -> IntArray:
    """Degrees of freedom of particle pairs: shape (K, 4) = [2i, 2i+1, 2j, 2j+1]."""
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    return np.stack([2 * i, 2 * i + 1, 2 * j, 2 * j + 1], axis=1)


def particle_dofs(*indices: IntArray) -> IntArray:
    """Degrees of freedom of particle tuples: shape (K, 2d) = [2i, 2i+1, 2j, 2j+1, ...].

    ``indices`` are d arrays of shape (K,) (e.g. a triangle's three vertices).
    """
    cols = []
    for i in indices:
        i = np.asarray(i, dtype=np.int64)
        cols.extend((2 * i, 2 * i + 1))
    return np.stack(cols, axis=1)


def local_pattern(dofs: IntArray) -> tuple[IntArray, IntArray]:
    """Rows and columns of dense local blocks.

    ``dofs`` has shape (K, d): the global degrees of freedom of each of K
    instances. Returns flat ``rows`` and ``cols`` of length K*d*d matching the
    row-major ravel of blocks of shape (K, d, d).
    """
    dofs = np.asarray(dofs, dtype=np.int64)
    k, d = dofs.shape
    rows = np.broadcast_to(dofs[:, :, None], (k, d, d)).ravel().copy()
    cols = np.broadcast_to(dofs[:, None, :], (k, d, d)).ravel().copy()
    return rows, cols


@dataclass
class Triplets:
    """A list of (rows, cols, values) parts; ``scale`` multiplies values as they are added."""

    scale: float = 1.0
    rows: list[IntArray] = field(default_factory=list)
    cols: list[IntArray] = field(default_factory=list)
    vals: list[FloatArray] = field(default_factory=list)

    def add(self, rows: IntArray, cols: IntArray, vals: FloatArray) -> None:
        """Add entries; pass the same ``rows``/``cols`` objects each step to hit the cache."""
        v = np.asarray(vals, dtype=np.float64).ravel()
        self.rows.append(rows)
        self.cols.append(cols)
        self.vals.append(v * self.scale if self.scale != 1.0 else v)

    def to_coo(self, n: int) -> sp.coo_matrix:
        """The plain (uncached) sum of all parts, n x n; duplicates summed."""
        if not self.rows:
            return sp.coo_matrix((n, n))
        return sp.coo_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(n, n),
        )


class Assembler:
    """Turns :class:`Triplets` into a CSC matrix, caching the pattern between steps.

    ``fixed`` marks fixed degrees of freedom (length n): their rows and columns
    become those of the identity.
    """

    def __init__(self, n: int, fixed: NDArray[np.bool_] | None = None):
        self.n = n
        self.fixed = np.zeros(n, dtype=bool) if fixed is None else np.asarray(fixed, dtype=bool)
        self._key: tuple[tuple[int, int, int], ...] | None = None
        self._slot: IntArray = np.zeros(0, dtype=np.int64)
        self._keep: FloatArray = np.zeros(0)
        self._indices: IntArray = np.zeros(0, dtype=np.int64)
        self._indptr: IntArray = np.zeros(n + 1, dtype=np.int64)
        self._diag_fixed_slots: IntArray = np.zeros(0, dtype=np.int64)
        self._held: tuple[list[IntArray], list[IntArray]] = ([], [])

    def _build_pattern(self, t: Triplets) -> None:
        n = self.n
        rows = np.concatenate(t.rows + [np.arange(n)])  # the diagonal is always in the pattern
        cols = np.concatenate(t.cols + [np.arange(n)])
        key = cols * n + rows  # column-major order, as CSC stores it
        uniq, slot = np.unique(key, return_inverse=True)
        self._slot = slot[: len(slot) - n]
        diag_slot = slot[len(slot) - n:]
        self._diag_fixed_slots = diag_slot[self.fixed]
        keep = ~(self.fixed[rows[: len(rows) - n]] | self.fixed[cols[: len(cols) - n]])
        self._keep = keep.astype(np.float64)
        self._indices = uniq % n
        self._indptr = np.concatenate([[0], np.cumsum(np.bincount(uniq // n, minlength=n))])
        # Holding the arrays keeps them alive, so an equal id really means the same object.
        self._held = (list(t.rows), list(t.cols))
        self._key = tuple((id(r), id(c), len(r)) for r, c in zip(t.rows, t.cols))

    def assemble(self, t: Triplets) -> sp.csc_matrix:
        """The n x n sum of the triplets, fixed rows/columns set to the identity."""
        key = tuple((id(r), id(c), len(r)) for r, c in zip(t.rows, t.cols))
        if key != self._key:
            self._build_pattern(t)
        vals = np.concatenate(t.vals) if t.vals else np.zeros(0)
        data = np.bincount(self._slot, weights=vals * self._keep, minlength=len(self._indices))
        data[self._diag_fixed_slots] = 1.0
        return sp.csc_matrix((data, self._indices, self._indptr), shape=(self.n, self.n))
