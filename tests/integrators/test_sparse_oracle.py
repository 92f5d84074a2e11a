"""On the course's implicit scenes, solved by the sparse path (PARDISO where it is installed)
instead of the dense one every course scene uses: the course's per-step rule still holds."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from oracle import oracle_cases
from oracle import oracle_reference as reference

from fosssim.integrators import common, pardiso
from fosssim.simulation import Simulation

MILESTONES = ("t1m3", "t1m3_optional", "t4m1")
CASES = [c for c in oracle_cases(*MILESTONES) if c.values[0] is None or "implicit" in str(c.values[0])]
STEPS = 100  # every scene's springs, drag and gravity act by then; full runs are elsewhere


@pytest.mark.oracle
@pytest.mark.parametrize("rel", CASES)
def test_sparse_solves_keep_the_course_rule(rel: str, monkeypatch: pytest.MonkeyPatch) -> None:
    scene, ref = reference(rel)
    assert "implicit" in scene.integrator.type, scene.integrator.type
    monkeypatch.setattr(common, "DENSE_LIMIT", 0)
    answers: list[Any] = []
    plain = common._pardiso_solve

    def counted(*args: Any) -> Any:
        y = plain(*args)
        answers.append(y is not None)
        return y

    monkeypatch.setattr(common, "_pardiso_solve", counted)
    sim = Simulation(scene)
    steps = min(STEPS, ref.x.shape[0] - 1)
    worst = 0.0
    scale = max(1.0, float(np.abs(ref.x[:steps + 1]).max()))
    for i in range(1, steps + 1):
        sim.step()
        worst = max(worst, float(np.abs(sim.x - ref.x[i]).max()))
    assert worst < 1e-10 * scale, worst
    # the symmetric systems went to PARDISO, and it answered each of them
    if pardiso.available():
        assert answers and all(answers), (len(answers), answers.count(False))
