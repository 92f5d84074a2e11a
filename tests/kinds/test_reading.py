"""The XML reading every kind shares: which kind a file is, 0/1 switches, required
elements, rule problems located at their lines (and not repeated for unread values)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fosssim.io.xml import parse_scene
from fosssim.kinds import FLUIDS, RIGID
from fosssim.kinds.reading import is_kind_document, is_kind_file
from fosssim.scene import SceneError

FLUID = """<scene>
  <simtype type="stable-fluids" advect="{advect}"/>
  <velocityfieldpattern code="1"/>
  <duration time="{duration}"/>
  <diffusion diff="0"/>
  <viscosity visc="0"/>
</scene>
"""

RIGID_XML = """<scene>
  <simtype type="rigid-body"/>
  <duration time="1"/>
  <rigidbodyintegrator type="symplectic-euler" dt="0.01"/>
  <rigidbodyvertex x="0" y="0" m="1"/>
  <rigidbodyvertex x="1" y="0" m="1"/>
  <rigidbody p="0"
             p="{second}" vx="0" vy="0" omega="0" r="0.1" fixed="{fixed}"/>
</scene>
"""


def _problems(text: str) -> list[tuple[str, str | None, int | None, str]]:
    with pytest.raises(SceneError) as info:
        parse_scene(text, "s.xml")
    return [(p.kind, p.attribute, p.line, p.message) for p in info.value.problems]


def test_the_kind_of_files(tmp_path: Path) -> None:
    (tmp_path / "f.xml").write_text(FLUID.format(advect=1, duration=1))
    (tmp_path / "r.json").write_text(json.dumps({"simtype": RIGID}))
    (tmp_path / "bad.json").write_text("{ not json")
    assert is_kind_file(str(tmp_path / "f.xml"), FLUIDS)
    assert not is_kind_file(str(tmp_path / "f.xml"), RIGID)
    assert is_kind_file(str(tmp_path / "r.json"), RIGID)
    assert not is_kind_file(str(tmp_path / "bad.json"), RIGID)
    assert not is_kind_file(str(tmp_path / "missing.xml"), FLUIDS)


def test_only_the_first_simtype_counts() -> None:
    from fosssim.io.xml import _Tokens
    text = '<scene><simtype type="rigid-body"/><simtype type="stable-fluids"/></scene>'
    children = _Tokens(text, "s.xml").elements()[1]
    assert is_kind_document(children, RIGID) and not is_kind_document(children, FLUIDS)


@pytest.mark.parametrize("raw, expected", [("0", False), ("1", True), (" 1 ", True)])
def test_a_switch_reads_0_and_1(raw: str, expected: bool) -> None:
    assert parse_scene(FLUID.format(advect=raw, duration=1)).advect is expected
    assert parse_scene(RIGID_XML.format(second=1, fixed=raw)).bodies[0].fixed is expected


def test_a_wrong_switch_is_a_problem_at_its_line() -> None:
    assert _problems(FLUID.format(advect="yes", duration=1)) == [
        ("simtype", "advect", 2, "expected 0 or 1, got 'yes'")]
    assert _problems(RIGID_XML.format(second=1, fixed="2")) == [
        ("rigidbody", "fixed", 8, "expected 0 or 1, got '2'")]


def test_a_missing_required_element_is_said_at_the_root() -> None:
    text = FLUID.format(advect=1, duration=1).replace('  <viscosity visc="0"/>\n', "")
    assert _problems(text) == [("viscosity", None, 1, "the scene has no <viscosity> element")]


def test_rules_are_located_and_unread_values_said_once() -> None:
    # a rule (duration >= 0) at the attribute's line
    [(kind, attr, line, message)] = _problems(FLUID.format(advect=1, duration=-1))
    assert (kind, attr, line) == ("duration", "time", 4) and ">= 0" in message
    # a value that cannot be read is one problem, not also the rule it then breaks
    [(kind, attr, line, message)] = _problems(FLUID.format(advect=1, duration="abc"))
    assert (kind, attr, line) == ("duration", "time", 4) and "abc" in message
    # a body's vertex index out of range: the line of that p, not of the element
    [(kind, attr, line, message)] = _problems(RIGID_XML.format(second=5, fixed=0))
    assert (kind, attr, line) == ("rigidbody", "p", 8) and "vertex index 5" in message
