"""Every Theme 1 course scene: the reference trajectory passes grading, and a run reproduces it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from oracle import assert_reference_passes_grading, oracle_cases, run_oracle_scene
from oracle import oracle_reference as reference

THEME1 = oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional")


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME1)
def test_reference_trajectory_passes_grading(rel: str) -> None:
    assert_reference_passes_grading(rel)


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME1)
def test_run_reproduces_reference_trajectory(rel: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    scene, ref = reference(rel)
    mine = run_oracle_scene(rel, tmp_path / "out.bin")
    assert mine.x.shape == ref.x.shape
    # Round-off only: the per-step differences are ~1e-16; over the longest runs (50,000
    # steps of an orbit) they accumulate to ~1e-10 relative, far below any physical change.
    scale = max(1.0, float(np.abs(ref.x).max()), float(np.abs(ref.v).max()))
    assert np.abs(mine.x - ref.x).max() < 1e-9 * scale
    assert np.abs(mine.v - ref.v).max() < 1e-9 * scale
