"""POST /api/mesh: elastic bodies for the scene builder, and their problems at fields."""

from __future__ import annotations

import pytest
from starlette.testclient import TestClient

from fosssim import mesh
from fosssim.io.json import scene_from_dict, scene_to_dict


def test_rectangle_is_the_meshers_sheet_moved_and_clamped(client: TestClient) -> None:
    r = client.post("/api/mesh", json={"shape": "rectangle", "width": 2, "height": 1, "nx": 4,
                                       "ny": 2, "cx": 3, "cy": -1, "fixed": ["left"],
                                       "youngsmodulus": 500, "poissonratio": 0.25})
    assert r.status_code == 200, r.text
    got = scene_from_dict(r.json()["scene"])
    want = mesh.rectangle((2, 1), (4, 2), center=(3, -1), fixed="left",
                          material=mesh.Material(500, 0.25, 1.0), setup=mesh.Setup(gravity=0))
    assert scene_to_dict(got) == scene_to_dict(want)
    assert [p.fixed for p in got.particles] == [p.px == 2.0 for p in got.particles]
    assert all(f.type == "elasticbodycstforce" for f in got.forces)  # no gravity: the page adds it


@pytest.mark.parametrize("body, n_forces", [
    ({"shape": "disc", "radius": 1, "rings": 2}, None),
    ({"shape": "polygon", "points": [[0, 0], [2, 0], [2, 1], [1, 2], [0, 1]], "spacing": 0.5}, None),
    ({"shape": "rod", "points": [[0, 0], [2, 0]], "segments": 4, "fixed": ["left"]}, 4 + 3),
])
def test_other_shapes(client: TestClient, body: dict, n_forces: int | None) -> None:
    r = client.post("/api/mesh", json=body)
    assert r.status_code == 200, r.text
    scene = scene_from_dict(r.json()["scene"])
    assert scene.particles
    if n_forces is not None:
        assert len(scene.forces) == n_forces and scene.particles[0].fixed


@pytest.mark.parametrize("body, field, words", [
    ({"shape": "rectangle", "width": -1}, "width", "positive"),
    ({"shape": "rectangle", "nx": 0}, "nx", ">= 1"),
    ({"shape": "rectangle", "nx": "many"}, "nx", "integer"),
    ({"shape": "rectangle", "poissonratio": 1.0}, "poissonratio", "(-1, 1)"),
    ({"shape": "disc", "rings": 0}, "rings", ">= 1"),
    ({"shape": "polygon", "points": [[0, 0], [1, 1]]}, "points", "at least 3"),
    ({"shape": "polygon", "points": [[0, 0], [1, 1], [1, 0], [0, 1]]}, "points", "cross"),
    ({"shape": "rod", "points": [[0, 0]]}, "points", "at least 2"),
    ({"shape": "rod", "points": [[0, 0], [1, 0]], "bend": -1}, "bend", ">= 0"),
    ({"shape": "rectangle", "fixed": ["middle"]}, "fixed", "left"),
    ({"shape": "triangle"}, "shape", "rectangle"),
])
def test_bad_fields_are_problems_at_the_field(client: TestClient, body: dict, field: str,
                                              words: str) -> None:
    r = client.post("/api/mesh", json=body)
    assert r.status_code == 422
    problems = r.json()["problems"]
    assert problems and problems[0]["attribute"] == field, problems
    assert words in problems[0]["message"], problems


def test_a_body_that_is_not_json_is_a_problem(client: TestClient) -> None:
    r = client.post("/api/mesh", content=b"{nope", headers={"content-type": "application/json"})
    assert r.status_code == 400 and "not JSON" in r.json()["problems"][0]["message"]
