"""The HTTP API: info, the scene list, reading, saving, parsing, exporting, the page."""

from __future__ import annotations

import csv
import os
import stat
from pathlib import Path
from typing import Any

import pytest
from starlette.testclient import TestClient

from fosssim.catalogue import Catalogue
from fosssim.demos import DEMOS, load_demo
from fosssim.io import load_scene, save_scene
from fosssim.io.json import scene_from_dict, scene_to_dict
from fosssim.io.xml import parse_scene
from fosssim.scene import Problem, SceneError
from fosssim.server.app import create_app
from oracle import oracle_cases, oracle_dir, oracle_path


def spring() -> dict[str, Any]:
    return scene_to_dict(load_demo("spring"))


def test_info_describes_every_force_and_integrator(client: TestClient, workspace: Path) -> None:
    info = client.get("/api/info").json()
    assert info["workspace"] == str(workspace.resolve())
    assert [f["type"] for f in info["forces"]] == Catalogue.builtin().force_names()
    spring_force = next(f for f in info["forces"] if f["type"] == "springforce")
    assert {p["name"] for p in spring_force["params"]} >= {"edge", "k", "l0", "b"}
    assert next(p for p in spring_force["params"] if p["name"] == "edge")["kind"] == "edge"
    assert info["integrators"] == Catalogue.builtin().integrator_names()
    assert "symplectic-euler" in info["integrators"] and "none" in info["collision_types"]


def test_scene_list_is_the_demos_then_the_workspace(client: TestClient, workspace: Path) -> None:
    save_scene(load_demo("orbit"), workspace / "b.json")
    (workspace / "sub").mkdir()
    save_scene(load_demo("spring"), workspace / "sub" / "a.xml")
    (workspace / ".hidden.xml").write_text("<scene/>")
    (workspace / "notes.txt").write_text("not a scene")
    scenes = client.get("/api/scenes").json()["scenes"]
    assert [s["name"] for s in scenes] == list(DEMOS) + ["b.json", "sub/a.xml"]
    assert [s["source"] for s in scenes] == ["demo"] * len(DEMOS) + ["workspace"] * 2
    assert scenes[0]["title"] == load_demo("spring").description


def test_without_a_workspace_only_demos_are_listed_and_saving_is_refused() -> None:
    with TestClient(create_app(None)) as c:
        assert c.get("/api/info").json()["workspace"] is None
        assert [s["name"] for s in c.get("/api/scenes").json()["scenes"]] == list(DEMOS)
        r = c.put("/api/scenes/x.json", json={"scene": spring(), "format": "json"})
        assert r.status_code == 409 and "workspace" in r.json()["problems"][0]["message"]


def test_get_a_demo_and_a_workspace_scene(client: TestClient, workspace: Path) -> None:
    r = client.get("/api/scenes/cloth")
    assert r.status_code == 200
    assert scene_from_dict(r.json()["scene"]) == load_demo("cloth")
    save_scene(load_demo("vortex"), workspace / "v.xml")
    r = client.get("/api/scenes/v.xml")
    assert r.status_code == 200
    assert scene_from_dict(r.json()["scene"]) == load_scene(workspace / "v.xml")
    (workspace / "sub").mkdir()
    save_scene(load_demo("spring"), workspace / "sub" / "s.json")
    for name in ("sub/s.json", "sub%2Fs.json"):  # as listed, and as encodeURIComponent sends it
        r = client.get(f"/api/scenes/{name}")
        assert r.status_code == 200 and r.json()["name"] == "sub/s.json"


def test_get_a_broken_or_missing_scene_says_what_and_where(client: TestClient,
                                                           workspace: Path) -> None:
    (workspace / "bad.xml").write_text(
        '<scene>\n<particle m="-1" px="0" py="0" vx="0" vy="0" fixed="0" radius="1"/>\n'
        '<duration time="1"/>\n<integrator type="explicit-euler" dt="0.01"/>\n</scene>\n')
    r = client.get("/api/scenes/bad.xml")
    assert r.status_code == 422
    (p,) = [p for p in r.json()["problems"] if p["attribute"] == "m"]
    assert p["kind"] == "particle" and p["line"] == 2 and "mass" in p["message"]
    r = client.get("/api/scenes/nothing.xml")
    assert r.status_code == 404 and "nothing.xml" in r.json()["problems"][0]["message"]
    r = client.get("/api/scenes/nodemo")
    assert r.status_code == 400 and "must end in .xml or .json" in r.json()["problems"][0]["message"]


@pytest.mark.parametrize("fmt", ["xml", "json"])
def test_save_writes_the_scene_to_the_workspace(client: TestClient, workspace: Path,
                                                fmt: str) -> None:
    r = client.put("/api/scenes/two", json={"scene": spring(), "format": fmt})
    assert r.status_code == 200 and r.json()["name"] == f"two.{fmt}" and r.json()["version"]
    assert load_scene(workspace / f"two.{fmt}") == load_demo("spring")
    assert sorted(os.listdir(workspace)) == [f"two.{fmt}"]  # no temporary file left
    # An existing file is replaced only when asked to.
    orbit = scene_to_dict(load_demo("orbit"))
    r = client.put(f"/api/scenes/two.{fmt}", json={"scene": orbit, "format": fmt})
    assert r.status_code == 412 and "exists already" in r.json()["problems"][0]["message"]
    assert load_scene(workspace / f"two.{fmt}") == load_demo("spring")
    r = client.put(f"/api/scenes/two.{fmt}", json={"scene": orbit, "format": fmt, "overwrite": True})
    assert r.status_code == 200
    assert load_scene(workspace / f"two.{fmt}") == load_demo("orbit")
    assert sorted(os.listdir(workspace)) == [f"two.{fmt}"]


def test_save_keeps_permissions_and_read_only_files(client: TestClient, workspace: Path) -> None:
    r = client.put("/api/scenes/new.json", json={"scene": spring(), "format": "json"})
    assert r.status_code == 200
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE((workspace / "new.json").stat().st_mode) == 0o666 & ~umask
    (workspace / "new.json").chmod(0o640)
    r = client.put("/api/scenes/new.json", json={"scene": spring(), "format": "json", "overwrite": True})
    assert r.status_code == 200 and stat.S_IMODE((workspace / "new.json").stat().st_mode) == 0o640
    (workspace / "new.json").chmod(0o444)
    before = (workspace / "new.json").read_bytes()
    r = client.put("/api/scenes/new.json", json={"scene": scene_to_dict(load_demo("orbit")),
                                                 "format": "json", "overwrite": True})
    assert r.status_code == 403 and "read-only" in r.json()["problems"][0]["message"]
    assert (workspace / "new.json").read_bytes() == before


def test_save_refuses_a_broken_scene_and_keeps_the_file(client: TestClient,
                                                        workspace: Path) -> None:
    save_scene(load_demo("spring"), workspace / "keep.json")
    before = (workspace / "keep.json").read_bytes()
    bad = spring()
    bad["edges"][0]["j"] = 7
    r = client.put("/api/scenes/keep.json", json={"scene": bad, "format": "json"})
    assert r.status_code == 422
    assert r.json()["problems"][0]["kind"] == "edge"
    assert (workspace / "keep.json").read_bytes() == before


def test_save_failing_midway_loses_nothing(client: TestClient, workspace: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    save_scene(load_demo("spring"), workspace / "keep.xml")
    before = (workspace / "keep.xml").read_bytes()

    def no_rename(src: Any, dst: Any) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", no_rename)
    r = client.put("/api/scenes/keep.xml", json={"scene": scene_to_dict(load_demo("orbit")),
                                                 "format": "xml", "overwrite": True})
    assert r.status_code == 500 and "No space left" in r.json()["problems"][0]["message"]
    assert (workspace / "keep.xml").read_bytes() == before
    assert os.listdir(workspace) == ["keep.xml"]


# HTTP clients fold "a/../b" before sending, so the dots and slashes are sent escaped
# (as a hostile client would); the server decodes them into the name.
@pytest.mark.parametrize("name", ["..%2Fout.json", "a%2F..%2F..%2Fout.json", "%2E%2E/out.json",
                                  "%2Ftmp%2Fout.json", ".hidden.json", "sub/.x.json",
                                  "nofolder/x.json", "x.json%2F..%2Fy.json", "a%5C..%5Cy.json"])
def test_save_refuses_names_that_leave_the_folder(client: TestClient, workspace: Path,
                                                  name: str) -> None:
    r = client.put(f"/api/scenes/{name}", json={"scene": spring(), "format": "json"})
    assert 400 <= r.status_code < 500, r.text
    assert r.json()["problems"][0]["message"]
    assert not (workspace.parent / "out.json").exists()
    assert os.listdir(workspace) == []


def test_save_refuses_a_link_out_of_the_folder(client: TestClient, workspace: Path,
                                               tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    (workspace / "link").symlink_to(outside)
    r = client.put("/api/scenes/link/x.json", json={"scene": spring(), "format": "json"})
    assert r.status_code == 400 and "outside" in r.json()["problems"][0]["message"]
    assert os.listdir(outside) == []


def test_save_refuses_a_suffix_that_contradicts_the_format(client: TestClient) -> None:
    r = client.put("/api/scenes/a.xml", json={"scene": spring(), "format": "json"})
    assert r.status_code == 400


def test_parse_reports_malformed_files_with_lines(client: TestClient) -> None:
    r = client.post("/api/parse", json={"text": "<scene>\n<particle m='1' px=/>\n",
                                        "format": "xml", "filename": "x.xml"})
    assert r.status_code == 422
    assert r.json()["problems"][0]["line"] == 2
    r = client.post("/api/parse", json={"text": "{\n  \"particles\": [,]\n}", "format": "json",
                                        "filename": "x.json"})
    assert r.status_code == 422 and r.json()["problems"][0]["line"] == 2
    r = client.post("/api/parse", json={"text": "", "format": "yaml"})
    assert r.status_code == 422 and "format" in r.json()["problems"][0]["message"]


def _manifest() -> dict[str, int]:
    d = oracle_dir()
    assert d is not None
    with open(d / "MANIFEST.tsv", newline="") as f:
        return {row["scene"]: int(row["particles"]) for row in csv.DictReader(f, delimiter="\t")}


@pytest.mark.oracle
@pytest.mark.parametrize("rel", oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional", "t2m1",
                                             "t2m2", "t2m3", "t4m1"))
def test_parse_opens_every_course_scene(client: TestClient, rel: str) -> None:
    path = oracle_path(rel)
    r = client.post("/api/parse", json={"text": path.read_text(), "format": "xml",
                                        "filename": path.name})
    assert r.status_code == 200, r.text
    scene = scene_from_dict(r.json()["scene"])
    assert scene == parse_scene(path.read_text(), path.name)
    assert len(scene.particles) == _manifest()[rel]


@pytest.mark.parametrize("fmt", ["xml", "json"])
def test_export_gives_a_file_that_reads_back_the_same(client: TestClient, fmt: str) -> None:
    r = client.post("/api/export", json={"scene": scene_to_dict(load_demo("pendulum-chain")),
                                         "format": fmt})
    assert r.status_code == 200
    assert "attachment" in r.headers["content-disposition"]
    if fmt == "xml":
        assert parse_scene(r.text) == load_demo("pendulum-chain")
    else:
        from fosssim.io.json import parse_scene_json
        assert parse_scene_json(r.text) == load_demo("pendulum-chain")


def test_page_is_served_from_the_static_folder(tmp_path: Path) -> None:
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<!doctype html><title>fosssim page</title>")
    (static / "app.js").write_text("console.log(1)")
    with TestClient(create_app(None, static_dir=static)) as c:
        assert "fosssim page" in c.get("/").text
        assert c.get("/app.js").status_code == 200
        assert c.get("/api/info").status_code == 200  # the API is not hidden by the files


def test_without_a_built_front_end_the_page_says_how_to_build_it(tmp_path: Path) -> None:
    with TestClient(create_app(None, static_dir=tmp_path / "none")) as c:
        r = c.get("/")
        assert r.status_code == 503 and "npm run build" in r.text


@pytest.mark.parametrize("slow", ["mesh", "parse"])
def test_slow_requests_do_not_hold_up_the_others(client: TestClient, monkeypatch: pytest.MonkeyPatch,
                                                 slow: str) -> None:
    """Work on a request (meshing a big body, reading a big file) runs off the event loop, so
    every other tab's requests and frames go on meanwhile."""
    import threading
    import time

    from fosssim.server import app as app_module

    started = threading.Event()
    release = threading.Event()

    def held(*args: Any, **kwargs: Any) -> Any:
        started.set()
        assert release.wait(10), "never released"
        raise SceneError(Problem("scene", None, None, "held on purpose"))

    monkeypatch.setattr(app_module, "body_scene" if slow == "mesh" else "parse_scene", held)
    request = ({"url": "/api/mesh", "json": {"shape": "disc", "radius": 1, "rings": 2}} if slow == "mesh"
               else {"url": "/api/parse", "json": {"text": "<scene/>", "format": "xml"}})
    answers: list[int] = []
    worker = threading.Thread(target=lambda: answers.append(client.post(**request).status_code))
    worker.start()
    try:
        assert started.wait(10)
        t0 = time.perf_counter()
        r = client.get("/api/info")  # answered while the slow request is still held
        assert r.status_code == 200 and worker.is_alive()
        assert time.perf_counter() - t0 < 5
    finally:
        release.set()
        worker.join(10)
    assert answers == [422]


WIND_TYPE = {"type": "wind", "description": "a push", "has_energy": False, "has_hess_x": False,
             "has_hess_v": False, "params": [{"name": "strength", "kind": "float",
                                             "required": True, "default": None,
                                             "rule": "nonnegative", "doc": ""}]}


def test_files_with_the_users_force_types_are_parsed_saved_and_opened(client, workspace) -> None:  # type: ignore[no-untyped-def]
    xml = ('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.1"/>'
           '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/><wind strength="2"/></scene>')
    # Without the description the element is unknown: ignored, as the original does.
    plain = client.post("/api/parse", json={"text": xml, "format": "xml"}).json()
    assert plain["scene"]["forces"] == []
    r = client.post("/api/parse", json={"text": xml, "format": "xml", "forces": [WIND_TYPE]})
    scene = r.json()["scene"]
    assert scene["forces"] == [{"type": "wind", "strength": 2.0}]
    bad = dict(scene, forces=[{"type": "wind", "strength": -1}])
    r = client.put("/api/scenes/w.json", json={"scene": bad, "forces": [WIND_TYPE]})
    assert r.status_code == 422 and "must be >= 0" in r.json()["problems"][0]["message"]
    r = client.put("/api/scenes/w.json", json={"scene": scene, "forces": [WIND_TYPE]})
    assert r.status_code == 200
    assert client.get("/api/scenes/w.json").status_code == 422  # unknown to the built-ins
    r = client.post("/api/open", json={"name": "w.json", "forces": [WIND_TYPE]})
    assert r.status_code == 200 and r.json()["scene"]["forces"] == scene["forces"]
    r = client.post("/api/export", json={"scene": scene, "format": "xml", "forces": [WIND_TYPE]})
    assert '<wind strength="2.0"/>' in r.text


def test_code_files_are_listed_read_and_saved(client, workspace) -> None:  # type: ignore[no-untyped-def]
    (workspace / "sub").mkdir()
    (workspace / "sub" / "a.py").write_text("print('a')\n")
    assert client.get("/api/code").json() == {"files": ["sub/a.py"]}
    assert client.get("/api/code/sub/a.py").json()["source"] == "print('a')\n"
    r = client.put("/api/code/forces", json={"source": "x = 1\n", "overwrite": False})
    assert r.json() == {"name": "forces.py"} and (workspace / "forces.py").read_text() == "x = 1\n"
    r = client.put("/api/code/forces.py", json={"source": "x = 2\n", "overwrite": False})
    assert r.status_code == 412 and (workspace / "forces.py").read_text() == "x = 1\n"
    for bad in ("../x.py", ".hidden.py", "/etc/x.py", "a.xml"):
        r = client.get(f"/api/code/{bad}")
        assert r.status_code in (400, 404), bad
    assert client.get("/api/code/nothere.py").status_code == 404


def test_info_carries_the_stub_and_the_sandbox(client) -> None:  # type: ignore[no-untyped-def]
    info = client.get("/api/info").json()
    assert "@fosssim.register_force" in info["code_stub"]
    assert info["sandbox"]["enabled"] is True and info["sandbox"]["layers"]


def test_a_fluid_scene_is_not_opened_in_the_particle_builder(client, workspace) -> None:  # type: ignore[no-untyped-def]
    xml = ('<scene><simtype type="stable-fluids" advect="0"/><velocityfieldpattern code="1"/>'
           '<duration time="0.3"/><diffusion diff="0.0"/><viscosity visc="0.0"/></scene>')
    (workspace / "fluid.xml").write_text(xml)
    for r in (client.get("/api/scenes/fluid.xml"),
              client.post("/api/parse", json={"text": xml, "format": "xml"})):
        assert r.status_code == 422, r.text
        assert "stable-fluids scene" in r.json()["problems"][0]["message"]
