"""fosssim run / grade / convert with rigid-body scenes of our own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.io import save_scene
from fosssim.kinds.rigid import read_rigid_bin
from fosssim.kinds.rigid.trajectory import file_bytes
from rigid_scenes import box_on_slab, resting_box, sprung_pair


@pytest.fixture
def scene_xml(tmp_path: Path) -> Path:
    path = tmp_path / "box.xml"
    save_scene(box_on_slab("lcp"), path)
    return path


def test_run_prints_a_summary_and_writes_the_original_format(
        scene_xml: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "box.bin"
    assert main(["run", str(scene_xml), "-o", str(out), "--quiet"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("box.xml: 60 steps of symplectic-euler (dt 0.01), 2 rigid bodies, "
                           "t = 0.6 s") and "contacts (lcp)" in line and f"wrote {out}" in line
    assert out.stat().st_size == file_bytes(2, 60)
    traj = read_rigid_bin(out, 2)
    assert traj.num_frames == 61 and traj.M.tolist() == [4.0, 4.0]
    assert main(["grade", str(scene_xml), str(out), "--quiet"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("PASS")


def test_duration_and_step_limits(scene_xml: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "short.npz"
    assert main(["run", str(scene_xml), "-o", str(out), "--duration", "0.25", "--quiet"]) == 0
    assert "25 steps" in capsys.readouterr().out
    assert np.load(out)["states"].shape == (26, 2, 6)
    assert main(["run", str(scene_xml), "--max-steps", "10", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "the run would take 60 steps" in err and "--no-step-limit" in err
    assert main(["run", str(scene_xml), "--max-steps", "10", "--no-step-limit", "--quiet"]) == 0


def test_grade_fails_a_trajectory_of_another_scene(scene_xml: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    other = tmp_path / "other.xml"
    # the rule is per step, from the file's own states: another start would pass; another
    # gravity does not
    save_scene(box_on_slab("lcp", gravity=-9.0), other)
    out = tmp_path / "other.bin"
    assert main(["run", str(other), "-o", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["grade", str(scene_xml), str(out), "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "FAIL" in text and "first failing step" in text
    # a trajectory of a different number of bodies cannot be read as this scene's
    springs = tmp_path / "springs.json"
    save_scene(sprung_pair().model_copy(update={"bodies": sprung_pair().bodies[:1],
                                                "springs": []}), springs)
    assert main(["run", str(springs), "-o", str(tmp_path / "one.bin"), "--quiet"]) == 0
    assert main(["grade", str(scene_xml), str(tmp_path / "one.bin"), "--quiet"]) == 2
    assert "not a rigid-body trajectory of 2 bodies" in capsys.readouterr().err


def test_a_response_that_cannot_end_fails_the_run_and_keeps_what_was_computed(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "stuck.xml"
    save_scene(resting_box("gr-velocity-projection", vy=-3e-14), path)
    out = tmp_path / "stuck.bin"
    out.write_bytes(b"previous")
    assert main(["run", str(path), "-o", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "the contact response failed at step 1" in err and "still approach after" in err
    assert out.read_bytes() == b"previous"
    partial = tmp_path / "stuck.bin.partial"
    assert partial.exists() and partial.stat().st_size == 8 * (4 * 2 + 12 * 2 + 1)
    # gr-lcp runs the same scene
    save_scene(resting_box("gr-lcp", vy=-3e-14), path)
    assert main(["run", str(path), "--quiet"]) == 0


def test_code_is_for_particle_systems(scene_xml: Path, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    code = tmp_path / "f.py"
    code.write_text("x = 1\n")
    assert main(["run", str(scene_xml), "--code", str(code), "--no-sandbox"]) == 2
    assert "is a rigid-body scene" in capsys.readouterr().err


def test_a_scene_without_bodies_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fosssim.kinds.rigid import RigidScene
    path = tmp_path / "empty.json"
    save_scene(RigidScene(duration=0.05), path)
    out = tmp_path / "empty.bin"
    assert main(["run", str(path), "-o", str(out), "--quiet"]) == 0
    assert "0 rigid bodies" in capsys.readouterr().out
    assert out.stat().st_size == file_bytes(0, 5) == 48
    assert main(["grade", str(path), str(out), "--quiet"]) == 0
