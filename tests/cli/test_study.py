"""fosssim study: the table with its `order` column, the CSV and the PNG, bad options."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from fosssim.cli import main
from fosssim.io import save_scene
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from oracle import oracle_dir

SPRING = "t1m2/SpringTests/test00symplectic.xml"


def _oracle(rel: str) -> Path:
    d = oracle_dir()
    if d is None:
        pytest.skip("the course's oracle is not here; set FOSSSIM_ORACLE_DIR")
    p = d / rel
    assert p.is_file(), f"oracle file {p} does not exist"
    return p


def _table(out: str) -> dict[str, list[str]]:
    """The printed table's rows by integrator, split on runs of 2+ spaces."""
    import re
    lines = out.splitlines()
    head = re.split(r"\s{2,}", lines[0].strip())
    assert head[:2] == ["integrator", "order"], lines[0]
    rows = {}
    for line in lines[1:]:
        cells = re.split(r"\s{2,}", line.strip())
        if len(cells) == len(head):
            rows[cells[0]] = cells
    return rows


@pytest.mark.oracle
def test_study_prints_orders_near_one_for_the_euler_methods(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "spring.csv"
    assert main(["study", str(_oracle(SPRING)), "-o", str(out), "--levels", "4",
                 "--end-time", "2", "--integrators", "explicit-euler,symplectic-euler",
                 "--quiet"]) == 0
    printed = capsys.readouterr().out
    rows = _table(printed)
    for name in ("explicit-euler", "symplectic-euler"):
        assert float(rows[name][1]) == pytest.approx(1.0, abs=0.1), printed
    with open(out, newline="") as f:
        data = list(csv.DictReader(f))
    assert list(data[0]) == ["integrator", "dt", "steps", "error", "order", "largest_stable_dt"]
    assert len(data) == 8
    for row in data:
        assert float(row["error"]) > 0 and float(row["order"]) == pytest.approx(1.0, abs=0.1)
    assert [float(r["dt"]) for r in data[:4]] == [0.01, 0.005, 0.0025, 0.00125]
    png = out.with_suffix(".png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_study_with_stability_finds_two_over_omega(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An undamped oscillator of omega = 2 (k = 4, m = 1 on a zero-length spring):
    symplectic Euler is stable for dt < 2/omega = 1."""
    scene = Scene(duration=200.0, integrator=Integrator(type="symplectic-euler", dt=0.05),
                  particles=[Particle(px=0, py=0, fixed=True), Particle(px=1, py=0, vy=1.0)],
                  edges=[Edge(i=0, j=1)],
                  forces=[ForceSpec(type="springforce", edge=0, k=4.0, l0=0.0, b=0.0)])
    path = tmp_path / "osc.json"
    save_scene(scene, path)
    out = tmp_path / "osc.csv"
    assert main(["study", str(path), "-o", str(out), "--levels", "3", "--end-time", "1",
                 "--stability", "--dt-lo", "0.05", "--dt-hi", "10", "--quiet"]) == 0
    printed = capsys.readouterr().out
    rows = _table(printed)
    stable = float(rows["symplectic-euler"][-1])
    assert 0.98 <= stable <= 1.002, printed
    assert "largest stable dt" in printed.splitlines()[0]
    assert "|E(t) - E(0)| > 100" in printed
    with open(out, newline="") as f:
        data = list(csv.DictReader(f))
    assert all(float(r["largest_stable_dt"]) == stable or
               math.isclose(float(r["largest_stable_dt"]), stable, rel_tol=1e-5) for r in data)
    assert out.with_suffix(".png").stat().st_size > 5000


@pytest.mark.parametrize("args, message", [
    (["--integrators", "verlet"], "unknown integrator 'verlet'; expected one of"),
    (["--levels", "1"], "levels must be a whole number from 2 to 12"),
    (["--end-time", "0.0123"], "does not divide the end time"),
    (["--integrators", ","], "names no integrator"),
    (["--integrators", "explicit-euler,explicit-euler"], "names an integrator twice"),
])
def test_bad_options_are_clear_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      args: list[str], message: str) -> None:
    path = tmp_path / "s.json"
    save_scene(Scene(duration=0.1, particles=[Particle()]), path)
    assert main(["study", str(path), "-o", str(tmp_path / "o.csv"), "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "o.csv").exists()


def test_bad_files_are_clear_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["study", str(tmp_path / "none.xml"), "-o", str(tmp_path / "o.csv")]) == 2
    assert "no such scene file" in capsys.readouterr().err
    bad = tmp_path / "bad.xml"
    bad.write_text('<scene><integrator type="verlet" dt="0.1"/></scene>')
    assert main(["study", str(bad), "-o", str(tmp_path / "o.csv")]) == 2
    assert "unknown integrator 'verlet'" in capsys.readouterr().err
    assert main(["study", str(bad), "-o", str(tmp_path / "o.txt")]) == 2
    assert "must be a .csv file" in capsys.readouterr().err
    assert main(["study", str(bad), "-o", str(tmp_path / "no" / "o.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
