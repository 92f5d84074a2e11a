"""Rigid-body scene files: the repeated ``p``, located errors, JSON and XML round trips."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fosssim.cli import main
from fosssim.io import load_scene
from fosssim.io.json import parse_scene_json, scene_from_dict, scene_to_dict, scene_to_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.kinds.rigid import RigidScene
from fosssim.scene import SceneError
from rigid_scenes import box_on_slab, sprung_pair

GOOD = """<scene>
  <simtype type="rigid-body"/>
  <description text="two bodies"/>
  <duration time="0.2"/>
  <rigidbodyintegrator type="explicit-euler" dt="0.01"/>
  <rigidbodycollisionhandling detection="all-pairs" response="lcp"/>
  <rigidbodyvertex x="-1" y="1" m="1"/>
  <rigidbodyvertex x="1" y="1" m="2"/>
  <rigidbodyvertex x="1" y="-1" m="3"/>
  <rigidbodyvertex x="3" y="0" m="1"/>
  <rigidbody p="2" p="0" p="1" vx="1"vy="0.5" omega=" 2.0" r="0.1"/>
  <rigidbody p="3" p="1" vx="0" vy="0" omega="0" r="0.2" fixed="1"/>
  <rigidbodygravityforce fx="0" fy="-9.81"/>
  <rigidbodyspringforce i="0" pix="0.1" piy="0.2" j="-1" pjx="2" pjy="3" k="5" l0="1"/>
  <rigidbodywindforce beta="0.5" fx="1" fy="0" pointsperedge="3"/>
</scene>
"""


def error_of(text: str) -> SceneError:
    with pytest.raises(SceneError) as info:
        parse_scene(text, "bad.xml")
    return info.value


def test_a_scene_reads_with_repeated_p_in_order() -> None:
    s = parse_scene(GOOD, "good.xml")
    assert isinstance(s, RigidScene)
    assert [b.vertices for b in s.bodies] == [[2, 0, 1], [3, 1]]
    assert s.bodies[0].vx == 1.0 and s.bodies[0].omega == 2.0 and not s.bodies[0].fixed
    assert s.bodies[1].fixed and s.bodies[1].r == 0.2
    assert s.integrator == "explicit-euler" and s.dt == 0.01 and s.num_steps == 20
    assert s.collision is not None and s.collision.response == "lcp"
    assert s.springs[0].j == -1 and s.winds[0].pointsperedge == 3


def test_other_repeated_attributes_keep_the_first_with_a_warning() -> None:
    warnings: list[str] = []
    s = parse_scene(GOOD.replace('r="0.2"', 'r="0.2" r="9"'), "w.xml", warnings.append)
    assert isinstance(s, RigidScene) and s.bodies[1].r == 0.2
    assert any("attribute 'r' is given 2 times; the first one counts" in w for w in warnings)
    # a particle scene still refuses a repeated attribute
    with pytest.raises(SceneError, match="given twice"):
        parse_scene('<scene><particle m="1" m="2"/></scene>')


@pytest.mark.parametrize("old,new,where,words", [
    ('<rigidbodyintegrator type="explicit-euler" dt="0.01"/>', "",
     ("rigidbodyintegrator", None, None), "no <rigidbodyintegrator> element"),
    ('<duration time="0.2"/>', "", ("duration", None, None), "no <duration> element"),
    ('dt="0.01"', 'dt="0.0x1"', ("rigidbodyintegrator", None, "dt"), "expected a number"),
    ('dt="0.01"', 'dt="0"', ("rigidbodyintegrator", None, "dt"), "dt must be a positive number"),
    ('type="explicit-euler"', 'type="implicit-euler"', ("rigidbodyintegrator", None, "type"),
     "unknown integrator 'implicit-euler'"),
    ('x="1" y="-1" m="3"', 'x="1" m="3"', ("rigidbodyvertex", 2, "y"), "required attribute is missing"),
    ('x="1" y="-1" m="3"', 'x="1" y="-1" m="0"', ("rigidbodyvertex", 2, "m"), "mass must be > 0"),
    ('p="2" p="0" p="1"', 'p="2" p="7" p="1"', ("rigidbody", 0, "p"),
     "vertex index 7 is out of range; the scene has 4"),
    ('p="2" p="0" p="1"', 'p="2" p="0.5" p="1"', ("rigidbody", 0, "p"),
     "vertex 1 of the body: expected a whole number"),
    ('p="3" p="1"', 'p="3"', ("rigidbody", 1, "p"), "at least 2 vertices"),
    ('p="3" p="1" vx', 'vx', ("rigidbody", 1, "p"), "required attribute is missing"),
    ('r="0.1"', 'r="0"', ("rigidbody", 0, "r"), "the radius must be > 0"),
    ('r="0.1"', 'r="-2"', ("rigidbody", 0, "r"), "the radius must be > 0"),
    ('omega=" 2.0" ', '', ("rigidbody", 0, "omega"), "required attribute is missing"),
    ('fixed="1"', 'fixed="yes"', ("rigidbody", 1, "fixed"), "expected 0 or 1"),
    ('i="0" pix', 'i="2" pix', ("rigidbodyspringforce", 0, "i"),
     "body index 2 is out of range; expected -1"),
    ('j="-1"', 'j="-3"', ("rigidbodyspringforce", 0, "j"), "body index -3 is out of range"),
    ('i="0" pix', 'i="-1" pix', ("rigidbodyspringforce", 0, "j"), "both ends are points"),
    ('l0="1"', 'l0="-1"', ("rigidbodyspringforce", 0, "l0"), "rest length must be >= 0"),
    ('k="5"', '', ("rigidbodyspringforce", 0, "k"), "required attribute is missing"),
    ('beta="0.5"', 'beta="-0.5"', ("rigidbodywindforce", 0, "beta"), "beta must be >= 0"),
    ('pointsperedge="3"', 'pointsperedge="1"', ("rigidbodywindforce", 0, "pointsperedge"),
     "expected 2..10,000 points per edge, got 1"),
    ('pointsperedge="3"', 'pointsperedge="2.5"', ("rigidbodywindforce", 0, "pointsperedge"),
     "expected a whole number"),
    ('fy="-9.81"', 'fy="inf"', ("rigidbodygravityforce", 0, "fy"), "expected a finite number"),
    ('response="lcp"', 'response="bounce"', ("rigidbodycollisionhandling", None, "response"),
     "unknown response 'bounce'; expected one of lcp, velocity-projection, gr-lcp"),
    ('response="lcp"', '', ("rigidbodycollisionhandling", None, "response"),
     "required attribute is missing"),
    ('detection="all-pairs"', 'detection="grid"', ("rigidbodycollisionhandling", None,
                                                    "detection"), "unknown detection 'grid'"),
])
def test_errors_are_located(old: str, new: str, where: tuple[str, int | None, str | None],
                            words: str) -> None:
    assert old in GOOD
    err = error_of(GOOD.replace(old, new, 1))
    hits = [p for p in err.problems if (p.kind, p.index, p.attribute) == where]
    assert hits, f"no problem at {where}: {err}"
    p = hits[0]
    assert words in p.message, str(p)
    assert p.file == "bad.xml" and p.line is not None
    assert GOOD.replace(old, new, 1).splitlines()[p.line - 1].strip().startswith(f"<{where[0]}") \
        or where[0] in ("rigidbodyintegrator", "duration")


def test_every_problem_is_reported_at_once() -> None:
    text = GOOD.replace('r="0.1"', 'r="0"').replace('beta="0.5"', 'beta="-1"').replace(
        'p="3" p="1"', 'p="3" p="9"')
    err = error_of(text)
    kinds = {(p.kind, p.attribute) for p in err.problems}
    assert {("rigidbody", "r"), ("rigidbodywindforce", "beta"), ("rigidbody", "p")} <= kinds
    assert "bad.xml:" in str(err) and "<rigidbody> #1, attribute 'p'" in str(err)


def test_an_index_out_of_range_names_the_line_of_its_p() -> None:
    text = GOOD.replace('p="2" p="0" p="1"', 'p="2"\n     p="0"\n     p="8"')
    err = error_of(text)
    (p,) = [p for p in err.problems if p.attribute == "p"]
    assert text.splitlines()[p.line - 1].strip().startswith('p="8"')


def test_unknown_elements_warn() -> None:
    warnings: list[str] = []
    parse_scene(GOOD.replace("</scene>", '<particle m="1"/>\n</scene>'), "w.xml",
                warnings.append)
    assert any("<particle> is not part of a rigid-body scene; ignored" in w for w in warnings)


@pytest.mark.parametrize("scene", [box_on_slab("gr-velocity-projection"), sprung_pair()],
                         ids=["box", "sprung"])
def test_xml_and_json_round_trips(scene: RigidScene) -> None:
    assert parse_scene(scene_to_xml(scene)) == scene
    assert parse_scene_json(scene_to_json(scene)) == scene
    assert scene_from_dict(json.loads(json.dumps(scene_to_dict(scene)))) == scene


def test_json_errors() -> None:
    data = scene_to_dict(box_on_slab("lcp"))
    bad = json.loads(json.dumps(data))
    bad["bodies"][0]["vertices"] = [0, 1, 99]
    bad["bodies"][1]["r"] = -1
    bad["collision"]["response"] = "bounce"
    with pytest.raises(SceneError) as info:
        scene_from_dict(bad, "s.json")
    text = str(info.value)
    assert "s.json, <rigidbody> #0, attribute 'p': vertex index 99 is out of range" in text
    assert "<rigidbody> #1, attribute 'r'" in text and "unknown response 'bounce'" in text
    bad = json.loads(json.dumps(data))
    bad["bodies"][0]["vx"] = "fast"
    bad["vertices"][0].pop("m")
    with pytest.raises(SceneError) as info:
        scene_from_dict(bad, "s.json")
    where = {(p.kind, p.index, p.attribute) for p in info.value.problems}
    # named by the XML elements, as the scene's rules name them
    assert ("rigidbody", 0, "vx") in where and ("rigidbodyvertex", 0, "m") in where
    with pytest.raises(SceneError, match="Extra inputs"):
        scene_from_dict({**data, "sparkles": 3}, "s.json")


def test_convert_both_ways(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "s.xml"
    src.write_text(GOOD)
    assert main(["convert", str(src), str(tmp_path / "s.json")]) == 0
    assert json.loads((tmp_path / "s.json").read_text())["simtype"] == "rigid-body"
    assert main(["convert", str(tmp_path / "s.json"), str(tmp_path / "back.xml")]) == 0
    assert load_scene(tmp_path / "back.xml") == load_scene(src)
    assert 'p="2" p="0" p="1"' in (tmp_path / "back.xml").read_text()


def test_cli_reports_a_bad_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "bad.xml"
    src.write_text(GOOD.replace('r="0.1"', 'r="0"'))
    assert main(["run", str(src)]) == 2
    err = capsys.readouterr().err
    assert "error in scene" in err and "bad.xml:11, <rigidbody> #0, attribute 'r'" in err


def test_saving_over_a_file_writes_the_rigid_scene_afresh() -> None:
    from fosssim.io.xml import update_xml
    particles = '<scene>\n  <duration time="1"/>\n  <integrator type="explicit-euler" dt="0.1"/>\n</scene>\n'
    for old in (GOOD, particles):
        new = box_on_slab("gr-lcp")
        assert parse_scene(update_xml(old, new)) == new
    # and a particle scene saved over a rigid-body file
    scene = parse_scene(particles)
    assert parse_scene(update_xml(GOOD, scene)) == scene
