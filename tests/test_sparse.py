"""Cached sparse assembly equals the plain COO sum; fixed rows and columns become the identity."""

from __future__ import annotations

import numpy as np

from fosssim.sparse import Assembler, Triplets, local_pattern, pair_dofs


def triplets(rng: np.random.Generator, rows, cols) -> Triplets:  # type: ignore[no-untyped-def]
    t = Triplets()
    t.add(rows, cols, rng.normal(size=rows.size))
    return t


def test_assembly_equals_coo_sum_and_reuses_pattern() -> None:
    rng = np.random.default_rng(1)
    n = 12
    rows, cols = local_pattern(pair_dofs(np.array([0, 1, 2, 0]), np.array([1, 2, 5, 5])))
    asm = Assembler(n)
    for _ in range(3):  # the same row/col arrays each time: the cached pattern is reused
        t = triplets(rng, rows, cols)
        A = asm.assemble(t)
        np.testing.assert_allclose(A.toarray(), t.to_coo(n).toarray(), atol=1e-15)
    assert asm.pattern_version == 1


def test_fixed_rows_and_columns_become_identity() -> None:
    rng = np.random.default_rng(2)
    n = 8
    fixed = np.zeros(n, bool)
    fixed[[2, 3]] = True
    rows, cols = local_pattern(pair_dofs(np.array([0, 1]), np.array([1, 2])))
    t = triplets(rng, rows, cols)
    expected = t.to_coo(n).toarray()
    expected[fixed, :] = 0
    expected[:, fixed] = 0
    expected[fixed, fixed] = 1
    np.testing.assert_allclose(Assembler(n, fixed).assemble(t).toarray(), expected)


def test_symmetry_detection_and_upper_triangle() -> None:
    rng = np.random.default_rng(3)
    n = 6
    rows, cols = local_pattern(pair_dofs(np.array([0]), np.array([2])))
    B = rng.normal(size=(4, 4))
    asm = Assembler(n)
    sym = Triplets()
    sym.add(rows, cols, (B + B.T).ravel())
    A = asm.assemble(sym)
    assert asm.is_symmetric(A)
    np.testing.assert_allclose(asm.upper(A).toarray(), np.triu(A.toarray()))
    unsym = Triplets()
    unsym.add(rows, cols, B.ravel())
    assert not asm.is_symmetric(asm.assemble(unsym))
