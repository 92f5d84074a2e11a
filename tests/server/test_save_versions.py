"""Saving over a workspace file: refused when it changed on disk since it was opened, and an
XML file keeps its comments and the text of every element the scene did not change."""

from __future__ import annotations

from pathlib import Path

from starlette.testclient import TestClient

from fosssim.io.json import scene_to_dict
from fosssim.io.xml import parse_scene, update_xml

MINE = """<?xml version="1.0"?>
<!-- two balls on a spring, written by hand -->
<scene>
  <duration time = "2"/>
  <integrator type="symplectic-euler" dt="0.01"/>

  <!-- the left one is heavy -->
  <particle m="10" px="-1" py="0" vx="0" vy="0" fixed="0"/>
  <particle px="1" m="1" py="0" vx="0" vy="0" fixed="0" radius="0.2"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="5" l0="1.5"/>   <!-- soft -->
</scene>
"""


def test_opening_gives_a_version_and_a_changed_file_is_not_overwritten(
        client: TestClient, workspace: Path) -> None:
    (workspace / "mine.xml").write_text(MINE)
    opened = client.get("/api/scenes/mine.xml").json()
    assert opened["version"]
    scene = opened["scene"]
    scene["particles"][1]["m"] = 2.0
    (workspace / "mine.xml").write_text(MINE.replace('k="5"', 'k="6"'))  # edited meanwhile
    body = {"scene": scene, "format": "xml", "overwrite": True, "base_version": opened["version"]}
    r = client.put("/api/scenes/mine.xml", json=body)
    assert r.status_code == 409 and "changed on disk" in r.json()["problems"][0]["message"]
    assert 'k="6"' in (workspace / "mine.xml").read_text()
    r = client.put("/api/scenes/mine.xml", json={**body, "base_version": None})  # asked, replace
    assert r.status_code == 200
    again = client.get("/api/scenes/mine.xml").json()
    assert again["version"] == r.json()["version"] != opened["version"]
    body = {**body, "base_version": again["version"]}
    assert client.put("/api/scenes/mine.xml", json=body).status_code == 200  # unchanged: saved


def test_saving_xml_keeps_comments_and_unchanged_elements(client: TestClient,
                                                         workspace: Path) -> None:
    (workspace / "mine.xml").write_text(MINE)
    opened = client.get("/api/scenes/mine.xml").json()
    body = {"scene": opened["scene"], "format": "xml", "overwrite": True,
            "base_version": opened["version"]}
    assert client.put("/api/scenes/mine.xml", json=body).status_code == 200
    assert (workspace / "mine.xml").read_text() == MINE  # nothing changed: not a byte
    scene = opened["scene"]
    scene["particles"][1]["m"] = 2.0
    scene["forces"][0]["k"] = 7.0
    body = {**body, "scene": scene, "base_version": opened["version"]}
    assert client.put("/api/scenes/mine.xml", json=body).status_code == 200
    text = (workspace / "mine.xml").read_text()
    for kept in ("<!-- two balls on a spring, written by hand -->", '<duration time = "2"/>',
                 "<!-- the left one is heavy -->", '<particle m="10" px="-1" py="0"',
                 '<edge i="0" j="1"/>', "<!-- soft -->", '<?xml version="1.0"?>'):
        assert kept in text, (kept, text)
    assert 'm="2.0"' in text and 'k="7.0"' in text
    assert scene_to_dict(parse_scene(text)) == scene_to_dict(parse_scene(update_xml(MINE, parse_scene(text))))


def test_update_xml_adds_and_removes_elements_and_always_reads_back() -> None:
    old = parse_scene(MINE)
    p = old.particles
    grown = old.model_copy(update={"particles": [*p, p[0].model_copy(update={"px": 3.0})],
                                   "duration": 4.0})
    text = update_xml(MINE, grown)
    assert parse_scene(text) == grown and "<!-- the left one is heavy -->" in text
    assert text.count("<particle") == 3 and 'time="4.0"' in text
    shrunk = old.model_copy(update={"edges": [], "forces": []})
    text = update_xml(MINE, shrunk)
    assert parse_scene(text) == shrunk and "<edge" not in text and "<springforce" not in text
    assert update_xml("<scene><particle m='1'></particle></scene>", old) == update_xml("", old)
