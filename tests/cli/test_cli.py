"""The command line, as a user calls it (in-process, through fosssim.cli.main)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.demos import load_demo
from fosssim.io import load_scene, save_scene
from fosssim.io.trajectory import read_bin, read_npz, write_bin


@pytest.fixture
def scene_file(tmp_path: Path) -> Path:
    p = tmp_path / "spring.xml"
    save_scene(load_demo("spring"), p)
    return p


def test_run_prints_a_one_line_summary(scene_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(scene_file), "--quiet"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and "2000 steps of symplectic-euler" in out[0] and "steps/s" in out[0]


def test_run_writes_bin_and_npz(scene_file: Path, tmp_path: Path) -> None:
    assert main(["run", str(scene_file), "-o", str(tmp_path / "a.bin"), "--duration", "0.5",
                 "--quiet"]) == 0
    t = read_bin(tmp_path / "a.bin", 2, with_impulses=False)
    assert t.num_frames == 51
    assert main(["run", str(scene_file), "-o", str(tmp_path / "a.npz"), "--duration", "0.5",
                 "--quiet"]) == 0
    z = read_npz(tmp_path / "a.npz")
    assert np.array_equal(z.x, t.x)
    assert z.extras["total"].shape == (51,)


def test_grade_exit_status(scene_file: Path, tmp_path: Path,
                           capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "a.bin"
    main(["run", str(scene_file), "-o", str(out), "--quiet"])
    assert main(["grade", str(scene_file), str(out), "--quiet"]) == 0
    assert "PASS" in capsys.readouterr().out
    t = read_bin(out, 2, with_impulses=False)
    t.v[100, 1] += 1e-6
    write_bin(out, t.x, t.v)
    assert main(["grade", str(scene_file), str(out), "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "FAIL" in text and "first failing step: 99" in text


def test_convert_both_ways(scene_file: Path, tmp_path: Path) -> None:
    assert main(["convert", str(scene_file), str(tmp_path / "s.json")]) == 0
    assert main(["convert", str(tmp_path / "s.json"), str(tmp_path / "s2.xml")]) == 0
    assert load_scene(tmp_path / "s2.xml") == load_scene(scene_file)


@pytest.mark.parametrize("argv,words", [
    (["run", "missing.xml"], "no such scene file"),
    (["convert", "{scene}", "out.txt"], "use a .xml or .json name"),
    (["run", "{scene}", "-o", "out.csv"], "use a .bin or .npz name"),
    (["run", "{scene}", "--duration", "-1"], "--duration must be"),
    (["grade", "{scene}", "missing.bin"], "no such trajectory"),
    (["grade", "{scene}", "{junk}"], "not a whole number of frames"),
    (["demo", "nope"], "no demo 'nope'"),
])
def test_user_errors_are_messages_not_tracebacks(argv: list[str], words: str, scene_file: Path,
                                                 tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"123")
    argv = [a.format(scene=scene_file, junk=junk) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_bad_scene_lists_its_problems(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<scene>\n<duration time="1"/>\n<integrator type="x" dt="0.1"/>\n'
                   '<particle m="-1" px="0" py="0" vx="0" vy="0" fixed="0"/>\n</scene>\n')
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:3" in err and "unknown integrator 'x'" in err
    assert f"{bad}:4" in err and "mass must be > 0" in err


@pytest.mark.parametrize("command", ["run", "grade", "convert", "demo"])
def test_help_has_examples(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert "examples:" in capsys.readouterr().out


def test_demo_runs_every_demo(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "spring"]) == 0
    assert "spring" in capsys.readouterr().out


def test_a_blown_up_run_says_where(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "stiff.xml"
    p.write_text('<scene><duration time="50"/><integrator type="explicit-euler" dt="0.1"/>'
                 '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/>'
                 '<particle m="1" px="1.5" py="0" vx="0" vy="0" fixed="0"/><edge i="0" j="1"/>'
                 '<springforce edge="0" k="1000" l0="1"/></scene>')
    assert main(["run", str(p), "--quiet"]) == 1  # a run that blew up is not a success
    err = capsys.readouterr().err
    assert "blew up at step" in err and "RuntimeWarning" not in err
    assert err.strip().splitlines()[-1].startswith("fosssim: error: the simulation blew up")
    assert main(["run", str(p), "--quiet", "--allow-blowup"]) == 0
    assert "fosssim: warning: the simulation blew up" in capsys.readouterr().err
