"""fosssim run --code: a user's module in the sandbox (or in-process with --no-sandbox)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.demos import load_demo
from fosssim.examples import FOLDER as EXAMPLES
from fosssim.io import save_scene
from fosssim.io.trajectory import read_bin, read_npz

MODES = [pytest.param([], id="sandboxed"), pytest.param(["--no-sandbox"], id="in-process")]


@pytest.fixture
def spring(tmp_path: Path) -> Path:
    p = tmp_path / "spring.xml"
    save_scene(load_demo("spring").model_copy(update={"duration": 0.5}), p)
    return p


def write(tmp_path: Path, name: str, source: str) -> Path:
    p = tmp_path / name
    p.write_text(source, encoding="utf-8")
    return p


@pytest.mark.parametrize("mode", MODES)
def test_the_users_spring_gives_the_builtin_trajectory(spring: Path, tmp_path: Path,
                                                         mode: list[str],
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(spring), "-o", str(tmp_path / "ref.bin"), "--quiet"]) == 0
    assert main(["run", str(spring), "--code", str(EXAMPLES / "spring.py"), "-o",
                 str(tmp_path / "mine.bin"), "--quiet", *mode]) == 0
    assert "code spring.py" in capsys.readouterr().out
    ref, mine = (read_bin(tmp_path / f, 2, with_impulses=False) for f in ("ref.bin", "mine.bin"))
    assert mine.num_frames == ref.num_frames == 51
    np.testing.assert_allclose(mine.x, ref.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mine.v, ref.v, rtol=0, atol=1e-12)


@pytest.mark.parametrize("mode", MODES)
def test_a_new_element_is_read_with_the_users_catalogue(tmp_path: Path, mode: list[str]) -> None:
    scene = tmp_path / "wind.xml"
    scene.write_text('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.1"/>'
                     '<particle m="2" px="0" py="0" vx="0" vy="0" fixed="0"/>'
                     '<wind strength="4"/></scene>', encoding="utf-8")
    assert main(["run", str(scene), "--code", str(EXAMPLES / "wind.py"), "-o",
                 str(tmp_path / "w.npz"), "--quiet", *mode]) == 0
    z = read_npz(tmp_path / "w.npz")
    np.testing.assert_allclose(z.v[-1], [2.0, 0.0], atol=1e-12)  # 4 N / 2 kg for 1 s


@pytest.mark.parametrize("mode", MODES)
def test_an_exception_is_told_at_its_line_and_the_frames_before_it_are_kept(
        spring: Path, tmp_path: Path, mode: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code = write(tmp_path, "late.py", "import fosssim\n\n"
                 "@fosssim.register_integrator('symplectic-euler')\n"
                 "def late(system, x, v, dt):\n"
                 "    late.calls = getattr(late, 'calls', 0) + 1\n"
                 "    if late.calls > 10:\n"
                 "        raise ValueError('too many steps')\n"
                 "    return x + dt * v, v\n")
    assert main(["run", str(spring), "--code", str(code), "-o", str(tmp_path / "o.bin"),
                 "--quiet", *mode]) == 1
    err = capsys.readouterr().err
    assert "fosssim: error in code (step 11): late.py:7: ValueError: too many steps" in err
    assert read_bin(tmp_path / "o.bin", 2, with_impulses=False).num_frames == 11


@pytest.mark.parametrize("mode", MODES)
def test_a_syntax_error_names_line_and_what(spring: Path, tmp_path: Path, mode: list[str],
                                            capsys: pytest.CaptureFixture[str]) -> None:
    code = write(tmp_path, "broken.py", "import fosssim\n\ndef f(:\n    pass\n")
    assert main(["run", str(spring), "--code", str(code), "--quiet", *mode]) == 1
    assert "broken.py:3: SyntaxError" in capsys.readouterr().err


def test_an_endless_loop_hits_the_time_limit(spring: Path, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    code = write(tmp_path, "loop.py", "import fosssim\n\n"
                 "@fosssim.register_integrator('symplectic-euler')\n"
                 "def forever(system, x, v, dt):\n"
                 "    while True:\n"
                 "        pass\n")
    assert main(["run", str(spring), "--code", str(code), "--time-limit", "1", "-o",
                 str(tmp_path / "o.bin"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "time: the code ran for more than 1 s" in err
    assert read_bin(tmp_path / "o.bin", 2, with_impulses=False).num_frames == 1  # frame 0 kept


def test_what_the_code_prints_is_shown(spring: Path, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    code = write(tmp_path, "hello.py", "print('hello from the sandbox')\n")
    assert main(["run", str(spring), "--code", str(code), "--quiet"]) == 0
    assert "hello from the sandbox" in capsys.readouterr().out


def test_bad_arguments_are_refused(spring: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(spring), "--no-sandbox"]) == 2
    assert "--no-sandbox goes with --code" in capsys.readouterr().err
    assert main(["run", str(spring), "--code", str(tmp_path / "missing.py")]) == 2
    assert "cannot read the code file" in capsys.readouterr().err
