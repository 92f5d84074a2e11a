"""On every particle scene of the course: the compiled kernels' run is the numpy path's run,
bit for bit, and still reproduces the course's reference trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from oracle import oracle_cases
from oracle import oracle_reference as reference

from fosssim.simulation import Simulation

CASES = oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional", "t2m1", "t2m2", "t2m3", "t4m1")
STEPS = 150  # enough for every force and collision kind to act; the full runs are elsewhere


def run(scene, steps: int) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    sim = Simulation(scene)
    xs, vs = [sim.x.copy()], [sim.v.copy()]
    for _ in range(steps):
        sim.step()
        xs.append(sim.x.copy())
        vs.append(sim.v.copy())
    return np.array(xs), np.array(vs)


@pytest.mark.oracle
@pytest.mark.parametrize("rel", CASES)
def test_compiled_run_is_the_numpy_run(rel: str, monkeypatch: pytest.MonkeyPatch) -> None:
    scene, ref = reference(rel)
    steps = min(STEPS, ref.x.shape[0] - 1)
    x1, v1 = run(scene, steps)
    monkeypatch.setenv("FOSSSIM_KERNELS", "numpy")
    x2, v2 = run(scene, steps)
    assert np.array_equal(x1, x2, equal_nan=True) and np.array_equal(v1, v2, equal_nan=True)
    # and the course's rule still holds: round-off from the reference at every step
    scale = max(1.0, float(np.abs(ref.x[:steps + 1]).max()))
    assert np.abs(x1 - ref.x[:steps + 1]).max() < 1e-10 * scale
