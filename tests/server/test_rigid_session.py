"""Rigid bodies in the web app: the session's dispatch (rigid_loaded, frames of kind
FRAME_KIND_RIGID, stepping as the library, play, reset, problems) and the rigid page's
HTTP routes (demos, workspace files, parse, export, save)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from starlette.testclient import TestClient

from fosssim.io.json import scene_to_dict
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.kinds.rigid import RigidScene, RigidSimulation
from fosssim.kinds.rigid.demos import RIGID_DEMOS, box_stack, windmill
from fosssim.kinds.rigid.frames import RigidFrame, decode_rigid_frame
from server.conftest import KindSocket, Socket


class RigidSocket(KindSocket[RigidFrame]):
    loaded_type = "rigid_loaded"

    def __init__(self, sock: Socket):
        super().__init__(sock, decode_rigid_frame, RigidFrame)

    def load(self, scene: RigidScene | dict[str, Any]) -> tuple[dict[str, Any], RigidFrame]:
        return self.load_scene(scene_to_dict(scene) if isinstance(scene, RigidScene) else scene)


def assert_is_state(f: RigidFrame, sim: RigidSimulation) -> None:
    s = sim.state
    assert (f.step, f.t) == (sim.step_index, sim.t)
    np.testing.assert_array_equal(f.X, s.X.astype(np.float32))
    np.testing.assert_array_equal(f.theta, s.theta.astype(np.float32))
    np.testing.assert_array_equal(f.V, s.V.astype(np.float32))
    np.testing.assert_array_equal(f.omega, s.omega.astype(np.float32))
    e = sim.energies()
    assert (f.translational, f.rotational, f.potential) == (e["translational"], e["rotational"],
                                                            e["potential"])
    assert len(f.contact_pairs) == len(sim.contacts)


def test_a_rigid_scene_loads_with_its_geometry_and_steps_as_the_library(sock: Socket) -> None:
    rs = RigidSocket(sock)
    scene = box_stack()
    loaded, f0 = rs.load(scene)
    assert loaded["n"] == 4 and loaded["dt"] == 0.001 and loaded["num_steps"] == 10_000
    assert RigidScene.model_validate(loaded["scene"]) == scene
    sim = RigidSimulation(scene)
    geometry = loaded["bodies"]
    for b, g in enumerate(geometry):
        np.testing.assert_allclose(g["vertices"], sim.model.body(b))
        assert (g["mass"], g["inertia"], g["r"], g["fixed"]) == (
            sim.model.M[b], sim.model.I[b], sim.model.r[b], bool(sim.model.fixed[b]))
    assert [g["fixed"] for g in geometry] == [True, False, False, False]
    assert_is_state(f0, sim)
    rs.send(type="step", count=300)  # 0.3 s: the first box lands
    for _ in range(300):
        sim.step()
        last = rs.frame()
    assert_is_state(last, sim)
    assert len(last.contact_pairs) > 0
    rs.send(type="reset")
    back = rs.frame()
    assert back.step == 0 and np.array_equal(back.X, f0.X)
    assert rs.json()["type"] == "state"


def test_play_sends_frames_every_steps_per_frame_and_stops_at_the_end(sock: Socket) -> None:
    rs = RigidSocket(sock)
    rs.load(windmill().model_copy(update={"duration": 0.02}))  # 10 steps of 2 ms
    rs.send(type="speed", steps_per_frame=4)
    rs.send(type="rate", fps=240)
    rs.send(type="play")
    assert rs.json() == {"type": "state", "playing": True, "step": 0}
    steps = []
    while True:
        m = rs.receive()
        if isinstance(m, dict):
            assert m == {"type": "state", "playing": False, "step": 10}
            break
        steps.append(m.step)
    assert steps == [4, 8, 10]


def test_a_bad_rigid_scene_gets_located_problems_and_the_old_one_goes_on(sock: Socket) -> None:
    rs = RigidSocket(sock)
    rs.load(box_stack())
    bad = scene_to_dict(box_stack())
    bad["bodies"][2]["r"] = -1.0
    bad["springs"] = [{"i": 7, "pix": 0, "piy": 0, "j": 0, "pjx": 0, "pjy": 0, "k": 1, "l0": 0}]
    rs.send(type="load", scene=bad)
    m = rs.json()
    assert m["type"] == "problems"
    where = {(p["kind"], p["index"], p["attribute"]) for p in m["problems"]}
    assert ("rigidbody", 2, "r") in where and ("rigidbodyspringforce", 0, "i") in where
    rs.send(type="step", count=1)  # the stack is still loaded
    assert rs.frame().step == 1


def test_particle_only_requests_are_refused_on_a_rigid_scene(sock: Socket) -> None:
    rs = RigidSocket(sock)
    rs.load(box_stack())
    rs.send(type="check_derivatives")
    assert "rigid-body scene" in rs.json()["message"]
    rs.send(type="paint", x=0.5, y=0.5)
    assert "paint is for stable-fluids scenes" in rs.json()["message"]


# --- HTTP ------------------------------------------------------------------------------


def test_the_rigid_demos_and_workspace_files_are_listed_and_open(client: TestClient,
                                                                 workspace: Path) -> None:
    (workspace / "stack.xml").write_text(scene_to_xml(box_stack()))
    (workspace / "particles.json").write_text('{"particles": []}')
    listed = client.get("/api/rigid/scenes").json()["scenes"]
    assert [s["name"] for s in listed] == [*RIGID_DEMOS, "particles.json", "stack.xml"]
    assert all(s["title"] for s in listed)
    demo = client.get("/api/rigid/scenes/rigid-windmill").json()
    assert RigidScene.model_validate(demo["scene"]) == windmill() and demo["version"] is None
    got = client.get("/api/rigid/scenes/stack.xml").json()
    assert RigidScene.model_validate(got["scene"]) == box_stack() and got["version"]
    r = client.get("/api/rigid/scenes/particles.json")
    assert r.status_code == 422
    assert "rigid-body page edits rigid-body scenes" in r.json()["problems"][0]["message"]
    r = client.get("/api/rigid/scenes/missing.xml")
    assert r.status_code == 404 and "no scene 'missing.xml'" in r.json()["problems"][0]["message"]


def test_parse_and_export_read_and_write_both_formats(client: TestClient) -> None:
    scene = box_stack()
    xml = client.post("/api/rigid/export", json={"scene": scene_to_dict(scene), "format": "xml"})
    assert xml.status_code == 200 and 'type="rigid-body"' in xml.text
    assert parse_scene(xml.text, "x.xml") == scene
    back = client.post("/api/rigid/parse", json={"text": xml.text, "format": "xml",
                                                  "filename": "x.xml"})
    assert RigidScene.model_validate(back.json()["scene"]) == scene
    js = client.post("/api/rigid/export", json={"scene": scene_to_dict(scene), "format": "json"})
    back = client.post("/api/rigid/parse", json={"text": js.text, "format": "json"})
    assert RigidScene.model_validate(back.json()["scene"]) == scene
    bad = client.post("/api/rigid/parse", json={
        "text": '<scene><simtype type="rigid-body"/><duration time="1"/>'
                '<rigidbodyintegrator type="verlet" dt="0.01"/></scene>', "format": "xml",
        "filename": "bad.xml"})
    assert bad.status_code == 422
    p = bad.json()["problems"][0]
    assert (p["kind"], p["attribute"]) == ("rigidbodyintegrator", "type") and "verlet" in p["message"]
    other = client.post("/api/rigid/parse", json={"text": '{"particles": []}', "format": "json"})
    assert other.status_code == 422 and "particle-system scene" in other.json()["problems"][0]["message"]


def test_save_checks_then_writes_atomically_and_keeps_changed_files(client: TestClient,
                                                                    workspace: Path) -> None:
    data = scene_to_dict(box_stack())
    r = client.put("/api/rigid/scenes/mine.xml", json={"scene": data, "format": "xml"})
    assert r.status_code == 200, r.text
    assert parse_scene((workspace / "mine.xml").read_text(), "mine.xml") == box_stack()
    version = r.json()["version"]
    again = client.put("/api/rigid/scenes/mine.xml", json={"scene": data, "format": "xml"})
    assert again.status_code == 412  # exists: kept without overwrite
    (workspace / "mine.xml").write_text((workspace / "mine.xml").read_text() + "\n")
    stale = client.put("/api/rigid/scenes/mine.xml", json={"scene": data, "format": "xml",
                                                           "overwrite": True,
                                                           "base_version": version})
    assert stale.status_code == 409  # changed on disk since it was opened
    bad = dict(data, dt=0)
    r = client.put("/api/rigid/scenes/bad.json", json={"scene": bad, "format": "json"})
    assert r.status_code == 422 and not (workspace / "bad.json").exists()
    r = client.put("/api/rigid/scenes/../out.xml", json={"scene": data, "format": "xml"})
    assert r.status_code in (400, 404) and not (workspace.parent / "out.xml").exists()


def test_bad_requests_to_the_rigid_routes_get_problems_not_tracebacks(client: TestClient) -> None:
    cases = [
        client.post("/api/rigid/parse", content=b"not json",
                    headers={"Content-Type": "application/json"}),
        client.post("/api/rigid/parse", json={"text": "<scene>", "format": "xml"}),
        client.post("/api/rigid/parse", json={"text": "[1, 2]", "format": "json"}),
        client.post("/api/rigid/export", json={"scene": {"simtype": "rigid-body", "dt": "x"},
                                               "format": "xml"}),
        client.post("/api/rigid/export", json={"scene": scene_to_dict(box_stack()),
                                               "format": "yaml"}),
        client.get("/api/rigid/scenes/no-such-demo.xml"),
        client.put("/api/rigid/scenes/x.json", json={"scene": scene_to_dict(box_stack()),
                                                     "format": "xml"}),
    ]
    for r in cases:
        assert 400 <= r.status_code < 500, (r.status_code, r.text)
        problems = r.json()["problems"]
        assert problems and all(p["message"] for p in problems), r.text
    assert "does not end in .xml" in cases[-1].json()["problems"][0]["message"]
    assert "dt" in json.dumps(cases[3].json())


def test_rigid_scenes_run_here_with_the_builtins_while_user_code_is_loaded(
        tmp_path: Path) -> None:
    from fosssim.sandbox import Limits
    from fosssim.server import protocol as P
    from fosssim.server.app import create_app
    app = create_app(tmp_path, static_dir=tmp_path / "no-static", limits=Limits(),
                     spare_workers=1)
    with TestClient(app) as client, client.websocket_connect(P.WS_PATH) as ws:
        rs = RigidSocket(Socket(ws))
        rs.send(type="code", source="import fosssim\nprint('ready')\n", id=5)
        while (m := rs.json())["type"] != "code_loaded":
            assert m["type"] == "output", m
        scene = windmill()
        rs.load(scene)  # not sent to the worker: rigid bodies take no user code
        sim = RigidSimulation(scene)
        rs.send(type="step", count=5)
        for _ in range(5):
            sim.step()
            last = rs.frame()
        assert_is_state(last, sim)
        # new code while a rigid scene runs: it is announced again, from t = 0, here
        rs.send(type="code", source="x = 1\n", id=6)
        while (m := rs.json())["type"] != "code_loaded":
            assert m["type"] == "output", m
        again = rs.json()
        assert again["type"] == "rigid_loaded", again
        assert rs.frame().step == 0
