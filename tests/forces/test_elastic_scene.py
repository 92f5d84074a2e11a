"""The elastic forces in scene files: attributes, defaults, JSON, and clear errors."""

import json
from pathlib import Path

import pytest

from fosssim.io import load_scene
from fosssim.io.json import parse_scene_json, scene_to_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.scene import SceneError
from fosssim.simulation import Simulation

HEAD = """<scene>
  <duration time="0.05"/>
  <integrator type="implicit-euler" dt="0.01"/>
  <particle m="1.0" px="0.0" py="0.0" vx="0.0" vy="0.0" fixed="0"/>
  <particle m="1.0" px="1.0" py="0.0" vx="0.0" vy="0.0" fixed="0"/>
  <particle m="1.0" px="2.0" py="0.0" vx="0.0" vy="0.0" fixed="0"/>
  <particle m="1.0" px="0.5" py="1.0" vx="0.0" vy="0.0" fixed="0"/>
"""  # the forces start on line 8


def scene(*forces: str) -> str:
    return HEAD + "\n".join(forces) + "\n</scene>\n"


def problems(text: str, tmp_path: Path) -> list:
    path = tmp_path / "scene.xml"
    path.write_text(text)
    with pytest.raises(SceneError) as err:
        load_scene(path)
    return err.value.problems


def test_cst_rest_coordinates_default_to_scene_positions() -> None:
    sc = parse_scene(scene('  <elasticbodycstforce i1="0" i2="1" i3="3" youngsmodulus="2" '
                           'poissonratio="0.3" xb1x="-0.5" xb3y="2.0"/>'))
    p = sc.forces[0].params
    assert (p["xb1x"], p["xb1y"]) == (-0.5, 0.0)  # given, then particle 0's py
    assert (p["xb2x"], p["xb2y"]) == (1.0, 0.0)
    assert (p["xb3x"], p["xb3y"]) == (0.5, 2.0)


def test_xml_and_json_round_trips_keep_every_parameter() -> None:
    sc = parse_scene(scene(
        '  <elasticbodycstforce i1="0" i2="1" i3="3" youngsmodulus="2" poissonratio="0.3"/>',
        '  <elasticbodybendingforce i1="0" i2="1" i3="2" alpha="1.5" theta0="0.25"/>',
        '  <elasticbodyspringforce i1="1" i2="3" alpha="4" l0="1.1"/>'))
    assert parse_scene(scene_to_xml(sc)) == sc
    assert parse_scene_json(scene_to_json(sc)) == sc
    Simulation(sc).step()


def test_json_fills_cst_rest_coordinates_too() -> None:
    sc = parse_scene(scene(
        '  <elasticbodycstforce i1="0" i2="1" i3="3" youngsmodulus="2" poissonratio="0.3"/>'))
    data = json.loads(scene_to_json(sc))
    for key in [k for k in data["forces"][0] if k.startswith("xb")]:
        del data["forces"][0][key]
    assert parse_scene_json(json.dumps(data)) == sc


def test_zero_rest_area_is_named(tmp_path: Path) -> None:
    (p,) = problems(scene('  <elasticbodycstforce i1="0" i2="1" i3="2" youngsmodulus="1" '
                          'poissonratio="0.3"/>'), tmp_path)
    text = str(p)
    assert text.startswith(f"{tmp_path / 'scene.xml'}:8, <elasticbodycstforce> #0")
    assert "zero area" in text and "(0, 0), (1, 0), (2, 0)" in text and "expected" in text


def test_zero_rest_area_from_given_rest_coordinates(tmp_path: Path) -> None:
    (p,) = problems(scene('  <elasticbodycstforce i1="0" i2="1" i3="3" youngsmodulus="1" '
                          'poissonratio="0.3" xb3x="3" xb3y="0"/>'), tmp_path)
    assert "zero area" in p.message


@pytest.mark.parametrize("nu", ["1.0", "1.5", "-1.0"])
def test_poisson_ratio_out_of_range(nu: str, tmp_path: Path) -> None:
    (p,) = problems(scene('  <elasticbodycstforce i1="0" i2="1" i3="3" youngsmodulus="1"\n'
                          f'     poissonratio="{nu}"/>'), tmp_path)
    assert (p.kind, p.index, p.attribute, p.line) == ("elasticbodycstforce", 0, "poissonratio", 9)
    assert "(-1, 1)" in p.message and nu in p.message


@pytest.mark.parametrize("element", [
    '<elasticbodycstforce i1="0" i2="3" i3="3" youngsmodulus="1" poissonratio="0.2"/>',
    '<elasticbodybendingforce i1="0" i2="1" i3="1" alpha="1" theta0="0"/>',
    '<elasticbodyspringforce i1="2" i2="2" alpha="1" l0="1"/>',
])
def test_repeated_vertices(element: str, tmp_path: Path) -> None:
    (p,) = problems(scene("  " + element), tmp_path)
    assert p.line == 8 and p.attribute in ("i2", "i3")
    assert "repeated" in p.message and "expected different particles" in p.message


def test_bad_index_is_reported_once(tmp_path: Path) -> None:
    # The rest coordinates default from the particle, so a bad index must not
    # also produce complaints about them.
    (p,) = problems(scene('  <elasticbodycstforce i1="0" i2="9" i3="3" youngsmodulus="1" '
                          'poissonratio="0.2"/>'), tmp_path)
    assert p.attribute == "i2" and "names particle 9" in p.message


def test_hinge_with_coincident_scene_positions(tmp_path: Path) -> None:
    text = scene('  <particle m="1" px="0.0" py="0.0" vx="0" vy="0" fixed="0"/>',
                 '  <elasticbodybendingforce i1="4" i2="0" i3="1" alpha="1" theta0="0"/>')
    (p,) = problems(text, tmp_path)
    assert p.line == 9 and "zero rest length" in p.message


def test_spring_needs_a_positive_rest_length(tmp_path: Path) -> None:
    (p,) = problems(scene('  <elasticbodyspringforce i1="0" i2="1" alpha="1" l0="0"/>'),
                    tmp_path)
    assert p.attribute == "l0" and "> 0" in p.message


def test_missing_required_attribute(tmp_path: Path) -> None:
    (p,) = problems(scene('  <elasticbodycstforce i1="0" i2="1" i3="3" poissonratio="0.2"/>'),
                    tmp_path)
    assert p.attribute == "youngsmodulus" and "missing" in p.message
