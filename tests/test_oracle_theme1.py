"""Every Theme 1 course scene: the reference trajectory passes grading, and a run reproduces it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.grading import grade
from fosssim.io import load_scene
from fosssim.io.trajectory import read_bin
from fosssim.simulation import Simulation
from oracle import oracle_cases, oracle_path

THEME1 = oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional")


def reference(rel: str):  # type: ignore[no-untyped-def]
    path = oracle_path(rel)
    scene = load_scene(path)
    return scene, read_bin(path.with_suffix(".bin"), len(scene.particles), scene.records_impulses)


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME1)
def test_reference_trajectory_passes_grading(rel: str) -> None:
    scene, ref = reference(rel)
    report = grade(Simulation(scene), ref)
    assert report.passed, report.summary()
    assert report.steps == scene.num_steps


@pytest.mark.oracle
@pytest.mark.parametrize("rel", THEME1)
def test_run_reproduces_reference_trajectory(rel: str, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    scene, ref = reference(rel)
    out = tmp_path / "out.bin"
    assert main(["run", str(oracle_path(rel)), "-o", str(out), "--quiet"]) == 0
    mine = read_bin(out, len(scene.particles), scene.records_impulses)
    assert mine.x.shape == ref.x.shape
    # Round-off only: the per-step differences are ~1e-16; over the longest runs (50,000
    # steps of an orbit) they accumulate to ~1e-10 relative, far below any physical change.
    scale = max(1.0, float(np.abs(ref.x).max()), float(np.abs(ref.v).max()))
    assert np.abs(mine.x - ref.x).max() < 1e-9 * scale
    assert np.abs(mine.v - ref.v).max() < 1e-9 * scale
