"""fosssim check: the table, the verdict and the exit status (0 pass, 1 fail, 2 usage)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from fosssim.cli import main
from fosssim.exercises import SHIPPED

EXERCISES = Path(__file__).parents[1] / "exercises"
SOLUTIONS = EXERCISES / "solutions"
DATA = EXERCISES / "data"


def test_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:3] == ["t1-explicit-euler", "Theme", "1"]
    assert "Explicit Euler with gravity" in out[0] and "(3 scenes)" in out[0]
    assert len(out) == 6
    assert main(["check", "--list", "--exercises", str(DATA)]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert names[0] == "tiny-euler" and names[-1] == "quadratic-drag" and len(names) == 8


def test_a_correct_solution_passes(capsys: pytest.CaptureFixture[str]) -> None:
    code = SOLUTIONS / "t1-explicit-euler.py"
    assert main(["check", "t1-explicit-euler", "--code", str(code)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:3] == ["scene", "result", "steps"]
    assert "01-free-flight.xml  PASS    100" in out
    assert out.rstrip().endswith("t1-explicit-euler: 3/3 scenes pass: PASS")


def test_the_stub_fails_with_the_line_to_fill_in(capsys: pytest.CaptureFixture[str],
                                                  tmp_path: Path) -> None:
    stub = tmp_path / "mine.py"
    shutil.copy(SHIPPED / "t1-explicit-euler" / "stub.py", stub)
    assert main(["check", "t1-explicit-euler", "--code", str(stub)]) == 1
    out = capsys.readouterr().out
    assert "01-free-flight.xml: line 29: NotImplementedError: fill in explicit_euler" in out
    assert out.rstrip().endswith("0/3 scenes pass: FAIL")


def test_a_wrong_solution_says_what_differs(capsys: pytest.CaptureFixture[str],
                                            tmp_path: Path) -> None:
    code = (SOLUTIONS / "t1-explicit-euler.py").read_text()
    mine = tmp_path / "mine.py"
    mine.write_text(code.replace("return -m[:, None]", "return m[:, None]"))
    assert main(["check", str(SHIPPED / "t1-explicit-euler"),
                 "--code", str(mine), "--no-sandbox"]) == 1
    out = capsys.readouterr().out
    assert "02-projectiles.xml: step 0 (frame 0 to 1): velocity of particle 2 differs by 0.2 " \
        "(tolerance 1e-10): (-1.005, 0.0981), expected (-0.995, -0.0981)" in out
    assert main(["check", "t1-explicit-euler", "--code", str(mine), "--json",
                 "--no-sandbox"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["exercise"] == "t1-explicit-euler" and report["passed"] is False
    assert [s["passed"] for s in report["scenes"]] == [True, False, False]
    assert report["scenes"][1]["first_failing_step"] == 0


def test_an_instructors_folder(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    ref = DATA / "quadratic-drag" / "reference.py"
    assert main(["check", "quadratic-drag", "--exercises", str(DATA), "--code", str(ref)]) == 0
    assert "quadratic-drag: 1/1 scenes pass: PASS" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["check", "nope", "--code", "x.py"], "unknown exercise 'nope'; expected one of"),
    (["check", "t1-explicit-euler", "--code", "missing.py"], "no such file: missing.py"),
    (["check", "t1-explicit-euler"], "--code MODULE.py is needed"),
    (["check"], "name an exercise"),
    (["check", "./nowhere", "--code", "x.py"], "no such exercise folder: ./nowhere"),
    (["check", "t1-explicit-euler", "--code", "x.py", "--time-limit", "0"],
     "--time-limit must be a number of seconds > 0"),
    (["check", "--list", "--exercises", "nowhere"], "no such exercises folder: nowhere"),
])
def test_usage_errors_exit_2(argv: list[str], message: str,
                             capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("fosssim: error: ") and message in err
