"""Theme 3 (rigid bodies): every oracle scene grades PASS against the original's
trajectory, and ``fosssim run -o`` reproduces that trajectory to 1e-9 over the whole run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.io import load_scene
from fosssim.kinds.rigid import RigidScene, read_rigid_bin, read_rigid_npz
from oracle import oracle_path
from rigid_oracle import needs_oracle, t3_cases

CASES = t3_cases()
pytestmark = pytest.mark.oracle


@pytest.mark.oracle
@pytest.mark.parametrize("scene,bodies,steps,size", CASES)
def test_grade_passes(scene: str, bodies: int, steps: int, size: int,
                      capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path(scene)
    status = main(["grade", str(xml), str(xml.with_suffix(".bin")), "--quiet"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert f"graded {steps} steps" in out and out.rstrip().endswith("PASS")


@pytest.mark.oracle
@pytest.mark.parametrize("scene,bodies,steps,size", CASES)
def test_run_reproduces_the_reference(scene: str, bodies: int, steps: int, size: int,
                                      tmp_path: Path) -> None:
    xml = oracle_path(scene)
    sc = load_scene(xml)
    assert isinstance(sc, RigidScene) and len(sc.bodies) == bodies and sc.num_steps == steps
    out = tmp_path / "run.bin"
    assert main(["run", str(xml), "-o", str(out), "--quiet"]) == 0
    assert out.stat().st_size == size == 8 * (4 * bodies + (steps + 1) * (12 * bodies + 1))
    mine = np.fromfile(out, "<f8")
    theirs = np.fromfile(xml.with_suffix(".bin"), "<f8")
    worst = np.abs(mine - theirs)
    k = int(np.argmax(worst))
    assert worst.max() <= 1e-9, f"value {k} of the file is off by {worst.max():.3e}"


@needs_oracle
def test_npz_holds_the_same_run(tmp_path: Path) -> None:
    xml = oracle_path("t3/t3m2_twobodies_lcp.xml")
    assert main(["run", str(xml), "-o", str(tmp_path / "run.npz"), "--quiet"]) == 0
    mine = read_rigid_npz(tmp_path / "run.npz", 3)
    ref = read_rigid_bin(xml.with_suffix(".bin"), 3)
    assert mine.num_frames == ref.num_frames == 101
    for f in ("states", "P", "Lcom", "Lspin", "Tcom", "Tspin", "U", "M", "X0", "I"):
        assert np.allclose(getattr(mine, f), getattr(ref, f), rtol=0, atol=1e-9), f
    # and the grader takes the .npz as well
    assert main(["grade", str(xml), str(tmp_path / "run.npz"), "--quiet"]) == 0


@needs_oracle
def test_a_changed_state_fails_at_its_step(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path("t3/t3m2_box_lcp.xml")
    values = np.fromfile(xml.with_suffix(".bin"), "<f8")
    n = 2
    # frame 7's omega of body 0: state(0) + start info + per-step(0), then 7 frames later
    offset = 6 * n + 4 * n + (6 * n + 1) + 6 * (12 * n + 1) + 5
    values[offset] += 1e-7
    bad = tmp_path / "bad.bin"
    values.astype("<f8").tofile(bad)
    assert main(["grade", str(xml), str(bad), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "first failing step: 6 (from frame 6 to 7): a body's omega is off by" in out
    # Lspin and Tspin of that frame no longer match its state: said too
    assert "FAIL Lspin in the file" in out and out.rstrip().endswith("FAIL")


@needs_oracle
def test_a_wrong_derived_value_fails(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path("t3/t3_s2_gravity_spring_symplectic.xml")
    values = np.fromfile(xml.with_suffix(".bin"), "<f8")
    n = 2
    values[6 * n + 4 * n + 6 * n] += 1e-6   # U of frame 0
    bad = tmp_path / "bad.bin"
    values.astype("<f8").tofile(bad)
    assert main(["grade", str(xml), str(bad), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "FAIL U in the file" in out and "ok   maximum X" in out


@needs_oracle
def test_a_file_cut_short_did_not_run_to_completion(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path("t3/t3_s6_spinning_hexagon_symplectic.xml")
    data = xml.with_suffix(".bin").read_bytes()
    short = tmp_path / "short.bin"
    short.write_bytes(data[:8 * (4 + 51 * 13)])   # 51 frames of 201
    assert main(["grade", str(xml), str(short), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "did not run to completion: 51 frames" in out and "graded 50 steps" in out
    # and a file that is not a whole number of frames says so
    (tmp_path / "odd.bin").write_bytes(data[:-8])
    assert main(["grade", str(xml), str(tmp_path / "odd.bin"), "--quiet"]) == 2
    assert "not a rigid-body trajectory of 1 bodies" in capsys.readouterr().err
