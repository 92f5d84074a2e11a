"""Theme 5 (stable fluids): every course scene grades PASS against the original's
trajectory, and ``fosssim run -o`` writes the original's file byte for byte."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fluid_oracle import ORACLE_DURATION, ORACLE_FRAMES, t5m1_cases
from fosssim.cli import main
from fosssim.io import load_scene
from fosssim.kinds.fluids import FluidScene, FluidSimulation, read_fluid_bin
from fosssim.kinds.fluids.trajectory import FIELDS
from oracle import oracle_path

CASES = t5m1_cases()


@pytest.mark.oracle
@pytest.mark.parametrize("scene", CASES)
def test_grade_passes(scene: str, capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path(scene)
    status = main(["grade", str(xml), str(xml.with_suffix(".bin")), "--duration",
                   ORACLE_DURATION, "--quiet"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "graded 10 steps" in out and out.rstrip().endswith("PASS")


@pytest.mark.oracle
@pytest.mark.parametrize("scene", CASES)
def test_run_reproduces_the_reference_exactly(scene: str, tmp_path: Path) -> None:
    xml = oracle_path(scene)
    out = tmp_path / "run.bin"
    assert main(["run", str(xml), "-o", str(out), "--duration", ORACLE_DURATION, "--quiet"]) == 0
    assert out.read_bytes() == xml.with_suffix(".bin").read_bytes()


@pytest.mark.oracle
@pytest.mark.parametrize("scene", CASES)
def test_numpy_path_reproduces_every_recorded_field(scene: str) -> None:
    xml = oracle_path(scene)
    sc = load_scene(xml)
    assert isinstance(sc, FluidScene)
    ref = read_fluid_bin(xml.with_suffix(".bin"), sc.n)
    assert ref.num_frames == ORACLE_FRAMES
    sim = FluidSimulation(sc, sweeps="numpy")
    for k, state in enumerate(sim.states(ORACLE_FRAMES - 1)):
        for f in FIELDS:
            mine, theirs = getattr(state, f), getattr(ref, f)[k]
            assert mine.tobytes() == theirs.tobytes(), (
                f"frame {k}, {f}: off by {np.max(np.abs(mine - theirs)):.3e}")


@pytest.mark.oracle
def test_a_file_cut_short_did_not_run_to_completion(capsys: pytest.CaptureFixture[str]) -> None:
    xml = oracle_path("t5m1/SystemTests_test05.xml")
    assert main(["grade", str(xml), str(xml.with_suffix(".bin")), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "did not run to completion: 11 frames" in out and out.rstrip().endswith("FAIL")


@pytest.mark.oracle
def test_a_changed_value_fails_at_its_step(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    from fosssim.kinds.fluids.trajectory import frame_bytes
    xml = oracle_path("t5m1/SystemTests_test05.xml")
    data = bytearray(xml.with_suffix(".bin").read_bytes())
    # frame 4's u[30, 30] (u is the fifth field: after u_diff, v_diff, u_adv, v_adv)
    offset = 4 * frame_bytes(64) + 8 * (2 * 66 * 65 + 2 * 65 * 66) + 8 * (30 * 65 + 30)
    value = np.frombuffer(bytes(data[offset:offset + 8]), "<f8")[0] + 1e-9
    data[offset:offset + 8] = np.float64(value).tobytes()
    bad = tmp_path / "bad.bin"
    bad.write_bytes(bytes(data))
    assert main(["grade", str(xml), str(bad), "--duration", ORACLE_DURATION, "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "first failing step: 3 (from frame 3 to 4): a value of u is off by" in out
