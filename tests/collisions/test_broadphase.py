"""The grid broad phase finds exactly the pairs all-pairs finds."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fosssim.collisions import broadphase
from fosssim.collisions.geometry import edge_boxes, particle_boxes


@st.composite
def clouds(draw):  # type: ignore[no-untyped-def]
    """Random particles (clustered or spread, tiny to large radii) and edges between them."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n = draw(st.integers(1, 120))
    spread = draw(st.sampled_from([0.01, 1.0, 50.0]))
    X = rng.normal(size=(n, 2)) * spread
    if draw(st.booleans()):
        X = np.round(X, 1)  # coincident and grid-aligned positions
    radii = rng.choice([0.0, 0.01, 0.1, 2.0], size=n) * rng.uniform(0.5, 1.5, size=n)
    ne = draw(st.integers(0, 40)) if n > 1 else 0
    edges = np.array([rng.choice(n, 2, replace=False) for _ in range(ne)],
                     dtype=np.int64).reshape(-1, 2)
    edge_radii = rng.choice([0.0, 0.015, 0.5], size=ne)
    grow = draw(st.sampled_from([0.0, 0.05]))
    return X, radii, edges, edge_radii, grow


@settings(max_examples=150, deadline=None)
@given(clouds())
def test_grid_finds_the_same_pairs_as_allpairs(cloud) -> None:  # type: ignore[no-untyped-def]
    X, radii, edges, edge_radii, grow = cloud
    boxes = (*particle_boxes(X, radii, grow), *edge_boxes(X, edges, edge_radii, grow), edges)
    a = broadphase.allpairs(*boxes)
    g = broadphase.grid(*boxes)
    assert np.array_equal(a.pp, g.pp)
    assert np.array_equal(a.pe, g.pe)
    # the candidates themselves: every pair i < j, no particle against its own edge
    assert np.all(a.pp[:, 0] < a.pp[:, 1])
    assert not np.any((edges[a.pe[:, 1]] == a.pe[:, [0]]).any(axis=1))


def test_allpairs_is_the_plain_definition() -> None:
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 3, size=(60, 2))
    r = np.full(60, 0.2)
    lo, hi = particle_boxes(X, r)
    none = np.zeros((0, 2), np.int64)
    c = broadphase.allpairs(lo, hi, none.astype(float), none.astype(float), none)
    expect = [(i, j) for i in range(60) for j in range(i + 1, 60)
              if np.all(lo[i] <= hi[j]) and np.all(lo[j] <= hi[i])]
    assert [tuple(p) for p in c.pp.tolist()] == expect


def test_one_huge_object_among_many_small_ones() -> None:
    rng = np.random.default_rng(5)
    X = rng.uniform(0, 100, size=(500, 2))
    r = np.full(500, 0.05)
    r[7] = 40.0  # covers far more cells than the grid enters an object in
    edges = np.array([[0, 1], [2, 3]], dtype=np.int64)
    boxes = (*particle_boxes(X, r), *edge_boxes(X, edges, np.array([0.01, 30.0])), edges)
    a, g = broadphase.allpairs(*boxes), broadphase.grid(*boxes)
    assert np.array_equal(a.pp, g.pp) and np.array_equal(a.pe, g.pe)
    assert len(a.pp) > 100  # the big particle does overlap many
