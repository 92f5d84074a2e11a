"""The workspace folder: names, listing, saving."""

from __future__ import annotations

from pathlib import Path

import pytest

from fosssim.demos import load_demo
from fosssim.io import load_scene
from fosssim.server.workspace import Workspace, WorkspaceError


def test_names_lists_scene_files_in_subfolders_and_skips_hidden_ones(tmp_path: Path) -> None:
    for rel in ("a.xml", "b.JSON", "sub/c.xml", ".git/d.xml", "sub/.e.xml", "node_modules/f.xml",
                "g.txt"):
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("")
    assert Workspace(tmp_path).names() == ["a.xml", "b.JSON", "sub/c.xml"]


@pytest.mark.parametrize("name", ["", "/etc/x.xml", "../x.xml", "a/../../x.xml", "a/./x.xml",
                                  "a//x.xml", ".x.xml", "a\\x.xml", "x\0.xml", "x.txt", "x"])
def test_unsafe_or_wrong_names_are_refused(tmp_path: Path, name: str) -> None:
    with pytest.raises(WorkspaceError):
        Workspace(tmp_path).path(name)


def test_a_missing_folder_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(WorkspaceError, match="no such folder"):
        Workspace(tmp_path / "nope")


def test_save_then_load(tmp_path: Path) -> None:
    ws = Workspace(tmp_path)
    ws.save("one.xml", load_demo("orbit"))
    assert ws.load("one.xml") == load_demo("orbit") == load_scene(tmp_path / "one.xml")
    with pytest.raises(WorkspaceError, match="does not exist"):
        ws.save("missing/one.xml", load_demo("orbit"))


def test_description_is_read_from_the_start_of_each_file(tmp_path: Path) -> None:
    from fosssim.io import save_scene
    scene = load_demo("spring").model_copy(update={"description": 'A "spring" & <two> balls: ünïcode'})
    save_scene(scene, tmp_path / "a.xml")
    save_scene(scene, tmp_path / "b.json")
    (tmp_path / "c.xml").write_text("<scene><duration time='1'/></scene>")
    (tmp_path / "d.xml").write_text("<scene><description  text='single quoted'/></scene>")
    ws = Workspace(tmp_path)
    assert ws.description("a.xml") == scene.description
    assert ws.description("b.json") == scene.description
    assert ws.description("c.xml") == ""
    assert ws.description("d.xml") == "single quoted"
    assert ws.description("missing.xml") == ""
    assert ws.description("../x.xml") == ""
    # The gallery lists it beside the file's name.
    from starlette.testclient import TestClient

    from fosssim.server.app import create_app
    with TestClient(create_app(tmp_path)) as c:
        by_name = {s["name"]: s for s in c.get("/api/scenes").json()["scenes"]}
    assert by_name["a.xml"]["description"] == scene.description
    assert by_name["spring"]["description"] == load_demo("spring").description
