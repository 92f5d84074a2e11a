"""The numpy pair gradients (``kernels.pairs``), written with one division a pair, against the
textbook forms with the unit vector n = d / l: equal to round-off, on random pairs."""

from __future__ import annotations

import numpy as np

from fosssim.kernels import pairs


def random_pairs(n: int, k: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                     np.ndarray]:
    """x, v (2n,) and k pairs (i, j) of distinct particles."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-3.0, 3.0, 2 * n)
    v = rng.normal(size=2 * n)
    i = rng.integers(0, n, k)
    j = (i + rng.integers(1, n, k)) % n
    return x, v, i.astype(np.int64), j.astype(np.int64)


def textbook(x: np.ndarray, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                     np.ndarray]:
    X = x.reshape(-1, 2)
    d = X[j] - X[i]
    l = np.hypot(d[:, 0], d[:, 1])
    return d, l, d / l[:, None]


def test_spring_gradient_is_k_stretch_n_plus_damping() -> None:
    x, v, i, j = random_pairs(50, 400, 1)
    rng = np.random.default_rng(2)
    k = rng.uniform(0.1, 1e4, i.size)
    l0 = rng.uniform(0.0, 4.0, i.size)
    b = rng.uniform(0.0, 10.0, i.size)
    d, l, n = textbook(x, i, j)
    V = v.reshape(-1, 2)
    ndv = np.einsum("ki,ki->k", n, V[j] - V[i])
    want = (k * (l - l0))[:, None] * n + (b * ndv)[:, None] * n
    got = pairs.spring_gradients(x, v, i, j, k, l0, b, True)
    scale = np.abs(k * (l - l0)) + np.abs(b * ndv) + 1e-300
    assert np.max(np.abs(got - want) / scale[:, None]) < 1e-14
    undamped = pairs.spring_gradients(x, v, i, j, k, l0, b, False)
    assert np.max(np.abs(undamped - (k * (l - l0))[:, None] * n) / scale[:, None]) < 1e-14


def test_gravity_gradient_is_gmm_over_l_squared_along_n() -> None:
    x, _, i, j = random_pairs(60, 500, 3)
    Gmm = np.random.default_rng(4).uniform(1e-3, 10.0, i.size)
    _, l, n = textbook(x, i, j)
    want = (Gmm / l**2)[:, None] * n
    got = pairs.gravity_gradients(x, i, j, Gmm)
    assert np.max(np.abs(got - want) / (Gmm / l**2)[:, None]) < 1e-14
