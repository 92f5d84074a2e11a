"""fosssim mesh: writes scenes that load and run; clear errors; never overwrites silently."""

from pathlib import Path

import pytest

from fosssim.cli import main
from fosssim.io import load_scene


def test_rectangle_to_xml_then_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sheet.xml"
    assert main(["mesh", "rectangle", "--size", "2x1", "--cells", "4x2", "--fix", "left",
                 "--youngs", "500", "--poisson", "0.4", "--duration", "0.05", "-o",
                 str(out)]) == 0
    assert "15 particles, 16 triangles, 3 fixed" in capsys.readouterr().out
    sc = load_scene(out)
    cst = [f.params for f in sc.forces if f.type == "elasticbodycstforce"]
    assert len(cst) == 16 and cst[0]["youngsmodulus"] == 500 and cst[0]["poissonratio"] == 0.4
    assert sc.integrator.type == "implicit-euler"
    assert main(["run", str(out), "--quiet", "-o", str(tmp_path / "sheet.bin")]) == 0


@pytest.mark.parametrize("argv", [
    ["disc", "--radius", "0.5", "--rings", "2", "--fix", "top"],
    ["polygon", "--points", "0,0 3,0 3,2 2,2 2,1 1,1 1,2 0,2", "--spacing", "0.5"],
    ["rod", "--points", "0,0 2,0", "--segments", "5", "--fix", "0", "--integrator",
     "symplectic-euler", "--dt", "0.001"],
])
def test_other_shapes_to_json(argv: list[str], tmp_path: Path) -> None:
    out = tmp_path / "body.json"
    assert main(["mesh", *argv, "-o", str(out)]) == 0
    sc = load_scene(out)
    assert sc.particles and sc.forces


def test_refuses_to_overwrite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "mine.xml"
    out.write_text("precious")
    assert main(["mesh", "rectangle", "-o", str(out)]) == 2
    assert "use --force" in capsys.readouterr().err
    assert out.read_text() == "precious"
    assert main(["mesh", "rectangle", "--cells", "2x2", "-o", str(out), "--force"]) == 0
    assert load_scene(out).particles


@pytest.mark.parametrize("argv, message", [
    (["rectangle", "--poisson", "1.0"], "--poisson: the Poisson ratio must be in (-1, 1)"),
    (["rectangle", "--fix", "middle"], "--fix: unknown side 'middle'"),
    (["polygon", "--points", "0,0 1,1 1,0 0,1", "--spacing", "0.1"], "--points: the polygon's"),
    (["rectangle", "--integrator", "rk4"], "unknown integrator 'rk4'"),
])
def test_bad_options_are_named(argv: list[str], message: str, tmp_path: Path,
                               capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x.xml"
    assert main(["mesh", *argv, "-o", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_malformed_size_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["mesh", "rectangle", "--size", "2by1", "-o", "x.xml"])
    assert exc.value.code == 2
    assert "expected two numbers like 2x1, got '2by1'" in capsys.readouterr().err


def test_unknown_extension(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["mesh", "rectangle", "-o", str(tmp_path / "x.txt")]) == 2
    assert "use a .xml or .json name" in capsys.readouterr().err


def test_help_has_examples(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["mesh", "--help"])
    assert "fosssim mesh rectangle --size 2x1 --cells 20x10" in capsys.readouterr().out
