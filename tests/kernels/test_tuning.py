"""The thread count of a split kernel is chosen by measuring, and never changes a bit."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.demos import cloth_arrays
from fosssim.kernels import pairs_numba as P
from fosssim.kernels.blocks import PARALLEL_THRESHOLD, split
from fosssim.kernels.tuning import ThreadTuner, numba_threads


def drive(tuner: ThreadTuner, cost: dict[int, float], calls: int) -> list[int]:
    """The counts ``tuner`` picks over ``calls`` calls whose time is ``cost[count]``."""
    picked = []
    for _ in range(calls):
        n = tuner.threads()
        picked.append(n)
        tuner.record(n, cost[n])
    return picked


def test_the_tuner_keeps_the_faster_count_after_each_round() -> None:
    t = ThreadTuner(2)
    rounds = 1 + 2 * ThreadTuner.SAMPLES
    picked = drive(t, {1: 1.0, 2: 3.0}, ThreadTuner.EARLY)  # a loaded machine: one is faster
    assert picked[0] == 2 and sorted(picked[1:rounds]) == [1] * ThreadTuner.SAMPLES + [2] * ThreadTuner.SAMPLES
    assert set(picked[rounds:]) == {1} and t.best == 1
    picked = drive(t, {1: 1.0, 2: 3.0}, ThreadTuner.PERIOD)  # the second round: the same
    assert picked[0] == 1 and set(picked[rounds:]) == {1} and t.best == 1
    picked = drive(t, {1: 1.0, 2: 0.6}, ThreadTuner.PERIOD)  # the load went: two pay again
    assert picked[0] == 1 and set(picked[rounds:]) == {2} and t.best == 2


def test_a_slow_start_is_measured_again_soon() -> None:
    # the first round's calls on two threads pay for starting them: one looks faster
    t = ThreadTuner(2)
    drive(t, {1: 1.0, 2: 3.0}, ThreadTuner.EARLY)
    assert t.best == 1
    picked = drive(t, {1: 1.0, 2: 0.6}, ThreadTuner.PERIOD)  # long before PERIOD calls in all
    assert t.best == 2 and set(picked[1 + 2 * ThreadTuner.SAMPLES:]) == {2}


def test_more_threads_must_win_by_the_margin() -> None:
    t = ThreadTuner(2)
    drive(t, {1: 1.0, 2: 1.0 - ThreadTuner.MARGIN / 2}, ThreadTuner.PERIOD)
    assert t.best == 1


def test_the_median_decides_not_the_luckiest_call() -> None:
    t = ThreadTuner(2)
    times = iter([0.1, 1.0, 3.0, 1.0, 3.0, 1.0])  # two threads: lucky once, slow twice
    for _ in range(1 + 2 * ThreadTuner.SAMPLES):
        n = t.threads()
        t.record(n, next(times) if t.calls else 0.0)
    assert t.best == 1


def test_one_thread_is_never_timed() -> None:
    t = ThreadTuner(1)
    assert set(drive(t, {1: 1.0}, 50)) == {1}


@pytest.fixture
def cloth():  # type: ignore[no-untyped-def]
    g = 320  # above PARALLEL_THRESHOLD: the split has two blocks
    x, m, fixed, edges, l0 = cloth_arrays(g)
    assert len(edges) + g * g >= PARALLEL_THRESHOLD
    rng = np.random.default_rng(3)
    x = x + 1e-3 * rng.normal(size=x.size)
    v = rng.normal(size=x.size)
    i, j = edges[:, 0].copy(), edges[:, 1].copy()
    return x, v, np.repeat(m, 2), fixed, i, j, np.full(len(i), 300.0), l0, np.zeros(len(i))


@pytest.mark.parametrize("threads", [1, 2])
def test_the_fused_step_has_the_same_bits_on_one_thread_and_two(cloth, threads: int) -> None:  # type: ignore[no-untyped-def]
    x, v, m, fixed, i, j, k, l0, b = cloth
    ops = (np.array([P.MASS_FIELD]), np.array([0.0]), np.array([-9.81]))
    blocks = split(i, j, len(m) // 2, 2)
    assert blocks.count == 2
    ref = P.symplectic_fused(x, v, m, fixed, i, j, k, l0, b, False, *ops, 1e-3,
                             split(i, j, len(m) // 2, 1))
    with numba_threads(threads):
        out = P.symplectic_fused(x, v, m, fixed, i, j, k, l0, b, False, *ops, 1e-3, blocks)
    np.testing.assert_array_equal(out[0], ref[0])
    np.testing.assert_array_equal(out[1], ref[1])


def test_all_pairs_gravity_has_the_same_bits_on_one_thread_and_two() -> None:
    n = 1200
    rng = np.random.default_rng(5)
    x = rng.uniform(-5, 5, 2 * n)
    m = np.repeat(rng.uniform(0.5, 2, n), 2)
    cols = P.allpairs_columns(n, 2)
    outs = []
    for best in (1, 2):
        t = ThreadTuner(2)
        t.calls, t.best = 2 * ThreadTuner.SAMPLES + 1, best  # past the round: runs on `best`
        out = np.zeros(2 * n)
        P.allpairs_gravity_add(x, m, 6.7e-3, cols, out, t)
        outs.append(out)
    ref = np.zeros(2 * n)
    P.allpairs_gravity_add(x, m, 6.7e-3, P.allpairs_columns(n, 1), ref)
    np.testing.assert_array_equal(outs[0], ref)
    np.testing.assert_array_equal(outs[1], ref)


@pytest.mark.parametrize("best", [1, 2])
def test_a_split_run_on_one_thread_or_two_keeps_the_bits(cloth, best: int) -> None:  # type: ignore[no-untyped-def]
    """On one thread a split runs as one block (a tighter loop): the same sums."""
    x, v, m, fixed, i, j, k, l0, b = cloth
    n = len(m) // 2
    ops = (np.array([P.MASS_FIELD]), np.array([0.0]), np.array([-9.81]))
    blocks = split(i, j, n, 2)
    blocks.tuner.calls, blocks.tuner.best = 2 * ThreadTuner.SAMPLES + 1, best  # past the round
    whole = split(i, j, n, 1)
    out = P.symplectic_fused(x, v, m, fixed, i, j, k, l0, b, False, *ops, 1e-3, blocks)
    ref = P.symplectic_fused(x, v, m, fixed, i, j, k, l0, b, False, *ops, 1e-3, whole)
    np.testing.assert_array_equal(out[0], ref[0])
    np.testing.assert_array_equal(out[1], ref[1])
    grad, ref_grad = np.ones(2 * n), np.ones(2 * n)
    P.pairs_add(P.SPRING, x, v, i, j, k, l0, b + 0.5, True, blocks, grad)
    P.pairs_add(P.SPRING, x, v, i, j, k, l0, b + 0.5, True, whole, ref_grad)
    np.testing.assert_array_equal(grad, ref_grad)
    assert blocks.tuner.used == {best: 2}
