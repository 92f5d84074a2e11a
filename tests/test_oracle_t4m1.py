"""Theme 4 (elastic bodies): every course scene grades PASS against the original's
trajectory, and ``fosssim run -o`` reproduces that trajectory to round-off."""

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.io import load_scene
from fosssim.io.trajectory import read_bin
from oracle import oracle_cases, oracle_path

CASES = oracle_cases("t4m1")

# Whole runs: the original (C++/Eigen) and numpy evaluate the same formulas in a
# different operation order, so states differ by round-off that the dynamics carry
# along over 2000-10000 steps (measured: <= 2e-14 in positions, <= 3e-12 in
# velocities). 1e-9 is far above that and far below any modelling difference
# (e.g. bending rest lengths from the state instead of the scene: > 1e-2).
RUN_TOLERANCE = 1e-9


@pytest.mark.oracle
@pytest.mark.parametrize("scene", CASES)
def test_grade_passes(scene: str, capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path(scene)
    status = main(["grade", str(xml), str(xml.with_suffix(".bin")), "--quiet"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert out.rstrip().endswith("PASS")


@pytest.mark.oracle
@pytest.mark.parametrize("scene", CASES)
def test_run_reproduces_the_reference(scene: str, tmp_path: Path) -> None:
    xml = oracle_path(scene)
    out = tmp_path / "run.bin"
    assert main(["run", str(xml), "-o", str(out), "--quiet"]) == 0
    sc = load_scene(xml)
    mine = read_bin(out, len(sc.particles), sc.records_impulses)
    ref = read_bin(xml.with_suffix(".bin"), len(sc.particles), sc.records_impulses)
    assert mine.num_frames == ref.num_frames == sc.num_steps + 1
    np.testing.assert_allclose(mine.x, ref.x, atol=RUN_TOLERANCE, rtol=0)
    np.testing.assert_allclose(mine.v, ref.v, atol=RUN_TOLERANCE, rtol=0)
