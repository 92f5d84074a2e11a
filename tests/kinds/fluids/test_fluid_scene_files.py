"""Fluid scenes in XML and JSON, their errors, and the command line on them."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from fluid_oracle import t5m1_cases
from fosssim.cli import main
from fosssim.io import load_scene, save_scene
from fosssim.io.json import parse_scene_json, scene_to_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.kinds.fluids import (DyeBlob, FluidScene, FluidSimulation, FluidSource,
                                  read_fluid_bin, read_fluid_npz)
from fosssim.scene import SceneError
from oracle import oracle_path

COURSE = """<scene>
  <simtype type="stable-fluids" advect="0"/>
  <description text="No advection test"/>
  <velocityfieldpattern code="3"/>
  <duration time="0.3"/>
  <diffusion diff="0.0001"/>
  <viscosity visc="0.00000001"/>
</scene>
"""


def error_of(text: str) -> SceneError:
    with pytest.raises(SceneError) as err:
        parse_scene(text, "bad.xml")
    return err.value


@pytest.mark.oracle
@pytest.mark.parametrize("scene", t5m1_cases())
def test_course_scenes_read_as_their_manifest_says(scene: str) -> None:
    path = oracle_path(scene)
    with open(path.parent / "MANIFEST.tsv", newline="") as f:
        row = next(r for r in csv.DictReader(f, delimiter="\t") if r["scene"] == path.name)
    s = load_scene(path)
    assert isinstance(s, FluidScene) and s.is_course_scene
    assert (s.pattern, s.advect, s.project) == (int(row["pattern"]), row["advect"] == "1",
                                                row["project"] == "1")
    assert (s.diff, s.visc, s.num_steps) == (float(row["diff"]), float(row["visc"]), 30)
    assert parse_scene(scene_to_xml(s)) == s
    assert parse_scene_json(scene_to_json(s)) == s


def test_a_course_scene_reads_with_its_defaults() -> None:
    s = parse_scene(COURSE)
    assert isinstance(s, FluidScene)
    assert (s.pattern, s.advect, s.project, s.n, s.dt, s.iterations) == (3, False, True, 64,
                                                                         0.01, 20)
    assert scene_to_xml(s) == COURSE.replace('"0.00000001"', '"1e-08"')


def test_extras_round_trip_through_xml_and_json() -> None:
    s = FluidScene(pattern=8, n=100, dt=0.02, iterations=30, vorticity=0.4, duration=2.0,
                   dye=[DyeBlob(x=0.2, y=0.3, radius=0.1, amount=2.0)],
                   sources=[FluidSource(x=0.5, y=0.9, radius=0.05, dye=1.0, u=0.5, v=-2.0)])
    text = scene_to_xml(s)
    assert "<fluidgrid" in text and "<fluidsource" in text and "<vorticityconfinement" in text
    assert parse_scene(text) == s
    assert parse_scene_json(scene_to_json(s)) == s


def test_convert_both_ways(tmp_path: Path) -> None:
    src = tmp_path / "course.xml"
    src.write_text(COURSE)
    assert main(["convert", str(src), str(tmp_path / "f.json")]) == 0
    assert main(["convert", str(tmp_path / "f.json"), str(tmp_path / "f.xml")]) == 0
    assert load_scene(tmp_path / "f.xml") == load_scene(src) == load_scene(tmp_path / "f.json")


def test_errors_name_the_line_element_and_attribute() -> None:
    err = error_of(COURSE.replace('advect="0"', 'advect="yes"')
                   .replace('code="3"', 'code="x"')
                   .replace('  <viscosity visc="0.00000001"/>\n', "")
                   .replace('time="0.3"', 'time="-1"')
                   .replace("</scene>", '  <fluidgrid n="1"/>\n  <fluidsource x="2" y="0"/>\n'
                            "</scene>"))
    found = {(p.kind, p.attribute, p.line) for p in err.problems}
    assert ("simtype", "advect", 2) in found
    assert ("velocityfieldpattern", "code", 4) in found
    assert ("viscosity", None, 1) in found  # missing element: told at <scene>
    assert ("duration", "time", 5) in found
    assert ("fluidgrid", "n", 7) in found
    assert ("fluidsource", "x", 8) in found
    text = str(err)
    assert "expected 0 or 1, got 'yes'" in text and "has no <viscosity> element" in text


def test_a_missing_attribute_is_an_error() -> None:
    err = error_of(COURSE.replace(' diff="0.0001"', ""))
    assert err.problems[0].kind == "diffusion" and err.problems[0].attribute == "diff"
    assert "required attribute is missing" in str(err)


def test_foreign_elements_are_told() -> None:
    warnings: list[str] = []
    parse_scene(COURSE.replace("</scene>", '<particle m="1"/>\n</scene>'), "w.xml",
                warnings.append)
    assert any("<particle> is not part of a stable-fluids scene" in w for w in warnings)
    particles = """<scene><duration time="1"/><integrator type="explicit-euler" dt="0.1"/>
<fluidsource x="0" y="0"/></scene>"""
    err = error_of(particles)
    assert "belongs to stable-fluids scenes" in str(err) and err.problems[0].line == 2


def test_json_errors_are_located() -> None:
    with pytest.raises(SceneError) as err:
        parse_scene_json('{"simtype": "stable-fluids", "visc": -1, "n": 4}', "bad.json")
    assert "viscosity" in str(err.value) and "bad.json" in str(err.value)
    with pytest.raises(SceneError) as err:
        parse_scene_json('{"simtype": "stable-fluids", "sources": [{"x": 0.5}]}', "bad.json")
    assert any(p.attribute == "y" for p in err.value.problems)


def test_run_writes_npz_and_bin_that_read_back_and_grade(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "s.json"
    save_scene(FluidScene(pattern=5, n=24, duration=0.05, visc=1e-5,
                          dye=[DyeBlob(x=0.5, y=0.5)]), scene)
    for name in ("out.bin", "out.npz"):
        assert main(["run", str(scene), "-o", str(tmp_path / name), "--quiet"]) == 0
        assert main(["grade", str(scene), str(tmp_path / name), "--quiet"]) == 0
        assert capsys.readouterr().out.rstrip().endswith("PASS")
    a = read_fluid_bin(tmp_path / "out.bin", 24)
    b = read_fluid_npz(tmp_path / "out.npz", 24)
    assert a.num_frames == b.num_frames == 6
    sim = FluidSimulation(load_scene(scene))  # type: ignore[arg-type]
    for k, state in enumerate(sim.states()):
        for traj in (a, b):
            assert np.array_equal(traj.u[k], state.u) and np.array_equal(traj.d[k], state.d)
    assert (a.has_fluid == 1).all() and (a.visc == 1e-5).all()


def test_a_trajectory_of_another_grid_is_refused(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "s.json"
    save_scene(FluidScene(n=24, duration=0.02), scene)
    (tmp_path / "x.bin").write_bytes(b"\0" * 1000)
    assert main(["grade", str(scene), str(tmp_path / "x.bin"), "--quiet"]) == 2
    assert "not a whole number of fluid frames for a 24x24 grid" in capsys.readouterr().err


def test_code_is_refused_for_fluid_scenes(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "s.xml"
    scene.write_text(COURSE)
    code = tmp_path / "c.py"
    code.write_text("x = 1\n")
    assert main(["run", str(scene), "--code", str(code), "--no-sandbox"]) == 2
    assert "stable-fluids scene" in capsys.readouterr().err


def test_a_run_longer_than_the_step_limit_is_refused(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "long.json"
    save_scene(FluidScene(n=8, duration=1e6), scene)
    assert main(["run", str(scene), "--max-steps", "1000", "--quiet"]) == 2
    assert "would take 100,000,000 steps" in capsys.readouterr().err


def test_a_fluid_that_blows_up_is_an_error(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    scene = tmp_path / "wild.json"
    # a source's push over a step of 1e300 s overflows to infinity at once
    save_scene(FluidScene(n=8, dt=1e300, duration=3e300, project=False,
                          sources=[FluidSource(x=0.5, y=0.5, radius=0.3, u=1e10)]), scene)
    status = main(["run", str(scene), "--quiet"])
    err = capsys.readouterr().err
    assert status == 1 and "blew up" in err
