"""Bad collision input in a scene file gets a clear error naming file, line, element, attribute."""

from __future__ import annotations

import pytest

from fosssim.io.xml import parse_scene
from helpers import error_of, line_of

SCENE = """<scene>
  <duration time="1.0"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  {collision}
  <particle m="1.0" px="0.0" py="0.0" vx="0.0" vy="0.0" fixed="0" radius="{radius}"/>
  <particle m="1.0" px="1.0" py="0.0" vx="0.0" vy="0.0" fixed="0"/>
  <edge i="0" j="1" radius="{edge_radius}"/>
  <halfplane px="0.0" py="-1.0" nx="{nx}" ny="{ny}"/>
</scene>
"""


def scene_text(collision: str = '<collision type="simple"/>', radius: str = "0.1",
               edge_radius: str = "0.015", nx: str = "0.0", ny: str = "1.0") -> str:
    return SCENE.format(collision=collision, radius=radius, edge_radius=edge_radius,
                        nx=nx, ny=ny)


def test_the_base_scene_is_fine() -> None:
    assert parse_scene(scene_text()).collision_type == "simple"


@pytest.mark.parametrize("case, element, attribute, words", [
    ({"collision": '<collision type="bouncy"/>'}, "<collision>", "type",
     ["unknown collision type 'bouncy'", "simple", "continuous-time", "hybrid", "penalty"]),
    ({"collision": '<collision type="simple" COR="1.5"/>'}, "<collision>", "COR",
     ["coefficient of restitution must be in [0, 1]", "1.5"]),
    ({"collision": '<collision type="continuous-time" COR="-0.1"/>'}, "<collision>", "COR",
     ["coefficient of restitution must be in [0, 1]", "-0.1"]),
    ({"radius": "-0.2"}, "<particle> #0", "radius", ["radius must be >= 0", "-0.2"]),
    ({"edge_radius": "-1"}, "<edge> #0", "radius", ["radius must be >= 0", "-1"]),
    ({"nx": "0", "ny": "0.0"}, "<halfplane> #0", "nx", ["normal (nx, ny) must not be zero"]),
], ids=["unknown type", "COR above 1", "COR below 0", "negative particle radius",
        "negative edge radius", "zero halfplane normal"])
def test_bad_collision_input(case: dict[str, str], element: str, attribute: str,
                             words: list[str]) -> None:
    text = scene_text(**case)
    err = error_of(text)
    assert len(err.problems) == 1
    p = err.problems[0]
    needle = {"<collision>": "<collision", "<particle> #0": 'radius="' + case.get("radius", ""),
              "<edge> #0": "<edge", "<halfplane> #0": "<halfplane"}[element]
    message = str(err)
    assert p.file == "bad.xml" and p.line == line_of(text, needle)
    assert f"bad.xml:{p.line}" in message and element in message
    assert f"attribute '{attribute}'" in message
    for w in words:
        assert w in message


def test_collision_defaults_follow_the_spec() -> None:
    simple = parse_scene(scene_text('<collision type="simple"/>'))
    assert simple.collision is not None and simple.collision.COR == 1.0
    assert simple.collisiondetection == "allpairs"
    penalty = parse_scene(scene_text('<collision type="penalty"/>'))
    assert penalty.collision is not None
    assert (penalty.collision.k, penalty.collision.thickness) == (100.0, 0.01)
    hybrid = parse_scene(scene_text('<collision type="hybrid"/>\n'
                                    '  <collisiondetection type="contest"/>'))
    assert hybrid.collision is not None
    assert (hybrid.collision.k, hybrid.collision.thickness, hybrid.collision.maxiters,
            hybrid.collision.COR) == (10.0, 0.1, 10, 1.0)
    assert hybrid.collisiondetection == "contest"
    none = parse_scene(scene_text(""))
    assert none.collision is None and none.collision_type == "none"
    assert parse_scene(scene_text(""))
    p = parse_scene(scene_text('<collision type="simple"/>')).particles
    assert p[1].radius == 0.1
    e = parse_scene(scene_text(edge_radius="0.015")).edges[0]
    assert e.radius == 0.015


def test_unknown_broad_phase_is_named() -> None:
    text = scene_text('<collision type="simple"/>\n  <collisiondetection type="octree"/>')
    err = error_of(text)
    assert "unknown collision detection 'octree'" in str(err)
    assert "allpairs" in str(err) and "contest" in str(err)
    assert err.problems[0].line == line_of(text, "collisiondetection")


def test_the_model_fills_type_defaults_too() -> None:
    """Scenes built in code or read from JSON get the hybrid's own defaults as well."""
    from fosssim.io.json import parse_scene_json, scene_to_json
    from fosssim.scene import Collision

    assert (Collision(type="hybrid").k, Collision(type="hybrid").thickness) == (10.0, 0.1)
    assert Collision(type="hybrid", k=3.0).thickness == 0.1
    assert (Collision(type="penalty").k, Collision(type="penalty").thickness) == (100.0, 0.01)
    scene = parse_scene(scene_text('<collision type="hybrid" maxiters="3"/>'))
    assert parse_scene_json(scene_to_json(scene)) == scene
