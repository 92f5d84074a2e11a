"""Files in the browser: course scenes opened by the file picker and by drag-and-drop and checked
against the simulation, every course scene opens, saving into the workspace, downloads of XML,
JSON, PNG, GIF and WebM."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fosssim.io import load_scene
from fosssim.io.json import scene_to_dict
from fosssim.simulation import Simulation
from oracle import oracle_dir, oracle_path

READY = "window.__fosssim && window.__fosssim.ready"


def need_oracle() -> Path:
    """The course scenes' folder; skip where it is absent (fail where FOSSSIM_ORACLE_DIR is wrong)."""
    d = oracle_dir()
    if d is None:
        pytest.skip("the course's scenes (../shared/oracle) are not here; set FOSSSIM_ORACLE_DIR")
    return d


def oracle_file(rel: str) -> Path:
    need_oracle()
    return oracle_path(rel)


def wait_for_scene(page: Any, n: int) -> None:
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * n}", timeout=20_000)


def check_against_simulation(page: Any, path: Path) -> None:
    page.click("#play")  # pause where it is
    page.wait_for_timeout(300)
    step, xy = page.evaluate("[__fosssim.step, __fosssim.positions()]")
    sim = Simulation(load_scene(path))
    for _ in range(step):
        sim.step()
    np.testing.assert_allclose(xy, sim.x, rtol=1e-5, atol=1e-5)


def test_open_course_scene_with_the_file_picker(page: Any, shots: Path) -> None:
    path = oracle_file("t1m3/VortexExample.xml")
    page.wait_for_function(READY, timeout=30_000)
    page.set_input_files("#file-input", str(path))
    n = len(load_scene(path).particles)
    wait_for_scene(page, n)
    assert page.inner_text("#scene-name") == "VortexExample.xml"
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.frames > 30", timeout=20_000)
    check_against_simulation(page, path)
    page.screenshot(path=str(shots / "vortex-example.png"))


def test_drop_a_course_scene_on_the_page(page: Any, shots: Path) -> None:
    path = oracle_file("t1m2/InertiaTests/test02symplectic.xml")  # has a particle path
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("""([name, text]) => {
        const dt = new DataTransfer();
        dt.items.add(new File([text], name, {type: "application/xml"}));
        document.body.dispatchEvent(new DragEvent("drop", {dataTransfer: dt, bubbles: true, cancelable: true}));
    }""", [path.name, path.read_text()])
    scene = load_scene(path)
    wait_for_scene(page, len(scene.particles))
    assert page.inner_text("#scene-name") == path.name
    page.wait_for_function(f"window.__fosssim.step >= {min(50, scene.num_steps)}", timeout=20_000)
    check_against_simulation(page, path)
    page.screenshot(path=str(shots / "dropped-scene-with-path.png"))


def test_a_broken_file_says_where(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.set_input_files("#file-input", files=[{"name": "broken.xml", "mimeType": "application/xml",
                                                "buffer": b'<scene>\n<duration time="1"/>\n<integrator type="explicit-euler" dt="0.01"/>\n'
                                                          b'<particle m="-1" px="0" py="0" vx="0" vy="0" fixed="0"/>\n</scene>'}])
    page.wait_for_selector("#problems:not([hidden])")
    text = page.inner_text("#problems")
    assert "broken.xml could not be opened" in text
    assert "line 4" in text and "<particle> #0" in text and "'m'" in text
    # The scene in the builder and on screen is the one before.
    assert page.inner_text("#scene-name") == "spring"


def test_every_course_scene_opens(page: Any) -> None:
    """Each course scene goes through the page's import (/api/parse) and load path and plays."""
    need_oracle()
    root = oracle_path("MANIFEST.tsv").parent
    rels = [line.split("\t")[0] for line in (root / "MANIFEST.tsv").read_text().splitlines()[1:] if line]
    page.wait_for_function(READY, timeout=30_000)
    page.click("#play")
    results = page.evaluate("""async (scenes) => {
        const out = {};
        const wait = (cond, ms) => new Promise((resolve) => {
            const t0 = performance.now();
            const poll = () => cond() ? resolve(true) : performance.now() - t0 > ms ? resolve(false) : setTimeout(poll, 10);
            poll();
        });
        for (const [name, text] of scenes) {
            const r = await fetch("api/parse", {method: "POST", headers: {"content-type": "application/json"},
                                                body: JSON.stringify({text, format: "xml", filename: name})});
            if (!r.ok) { out[name] = "parse failed: " + await r.text(); continue; }
            const {scene} = await r.json();
            document.querySelector("#problems").hidden = true;
            window.__fosssim.loadScene(scene, true);
            const n = scene.particles.length;
            const want = Math.min(3, Math.ceil(scene.duration / scene.integrator.dt) + 1);
            const ok = await wait(() => (window.__fosssim.ready && window.__fosssim.positions().length === 2 * n
                                         && window.__fosssim.frames >= want)
                                        || !document.querySelector("#problems").hidden, 60000);  // the 15,004-particle scene needs seconds on a busy machine
            const problems = document.querySelector("#problems");
            out[name] = !ok ? "timed out" : problems.hidden ? "played" : "refused: " + problems.innerText;
        }
        return out;
    }""", [[rel, (root / rel).read_text()] for rel in rels])
    assert len(results) == len(rels)
    played = [k for k, v in results.items() if v == "played"]
    others = {k: v for k, v in results.items() if v != "played"}
    assert not others, others
    assert len(played) == len(rels)


def test_save_into_the_workspace_and_download_every_format(page: Any, server_workspace: Path, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 30", timeout=30_000)
    page.locator('input[data-path="particles.0.m"]').fill("2")
    page.once("dialog", lambda d: d.accept("my-spring.xml"))
    page.click("#save")
    page.wait_for_function("document.querySelector('#scene-name').textContent === 'my-spring.xml'")
    # The new file is in the scene picker at once, selected.
    page.wait_for_function("document.querySelector('#scene-picker').value === 'my-spring.xml'", timeout=5_000)
    saved = load_scene(server_workspace / "my-spring.xml")
    assert saved.particles[0].m == 2 and len(saved.forces) == 1
    # Saving again writes the same file without asking.
    page.locator('input[data-path="particles.1.m"]').fill("3")
    page.evaluate("document.querySelector('#canvas-hint').textContent = ''")  # wait for this save
    page.click("#save")
    page.wait_for_function("document.querySelector('#canvas-hint').textContent === 'Saved my-spring.xml.'")
    assert load_scene(server_workspace / "my-spring.xml").particles[1].m == 3

    def download(button: str) -> bytes:
        with page.expect_download() as info:
            page.click(button)
        return Path(info.value.path()).read_bytes()

    xml = download("#save-xml").decode()
    assert xml.lstrip().startswith("<") and "springforce" in xml
    scene = json.loads(download("#save-json"))
    assert scene == scene_to_dict(saved.model_copy(update={"particles": [saved.particles[0], saved.particles[1].model_copy(update={"m": 3.0})]}))
    png = download("#export-png")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    (shots / "export.png").write_bytes(png)
    gif = download("#export-gif")
    assert gif[:6] == b"GIF89a" and len(gif) > 1000
    (shots / "export.gif").write_bytes(gif)
    page.click("#export-webm")
    page.wait_for_timeout(1500)
    webm = download("#export-webm")
    assert webm[:4] == b"\x1a\x45\xdf\xa3" and len(webm) > 1000  # EBML header
    assert b"\x44\x89" in webm[:4096]  # a Duration element: players can seek in it


def test_a_halfplane_scene_plays_once_its_collisions_are_set_in_the_builder(page: Any, shots: Path) -> None:
    path = oracle_file("t2m1/HalfplaneTests/test02.xml")
    scene = load_scene(path)
    assert scene.halfplanes and scene.collision is not None
    page.wait_for_function(READY, timeout=30_000)
    page.set_input_files("#file-input", str(path))
    page.wait_for_function("window.__fosssim.scene.halfplanes.length > 0")
    assert page.input_value('input[data-path="collision.COR"]') == str(scene.collision.COR).removesuffix(".0")
    page.locator('input[data-path="collision.COR"]').fill("2")
    assert "between 0 and 1" in page.locator('input[data-path="collision.COR"]').locator("xpath=..").inner_text()
    # Penalty collisions have no COR: its field goes, with its problem; their own settings show.
    page.select_option('select[data-path="collision.type"]', "penalty")
    counts = {f: page.locator(f'input[data-path="collision.{f}"]').count() for f in ("COR", "k", "thickness", "maxiters")}
    assert counts == {"COR": 0, "k": 1, "thickness": 1, "maxiters": 0}
    page.wait_for_function("window.__fosssim.valid && window.__fosssim.scene.collision.type === 'penalty'")
    page.select_option('select[data-path="collision.type"]', "none")
    assert page.locator('input[data-path="collision.COR"]').count() == 0
    wait_for_scene(page, len(scene.particles))
    page.wait_for_function("window.__fosssim.valid && window.__fosssim.scene.collision === null")
    assert page.evaluate("window.__fosssim.playing")  # an opened scene plays, and goes on after edits
    page.wait_for_function("window.__fosssim.frames > 20", timeout=20_000)
    page.screenshot(path=str(shots / "halfplane-scene-without-collisions.png"))


def test_saving_over_another_file_asks_and_a_bad_field_saves_nothing(page: Any, server_workspace: Path,
                                                                     shots: Path) -> None:
    from fosssim.demos import load_demo
    from fosssim.io import save_scene

    save_scene(load_demo("orbit"), server_workspace / "mine.json")
    before = (server_workspace / "mine.json").read_bytes()
    page.wait_for_function(READY + " && window.__fosssim.frames > 10", timeout=30_000)
    # The spring demo saved as mine.json: asked whether to replace it; "no" keeps the file.
    answers = iter([("prompt", "mine.json"), ("confirm", False), ("prompt", "mine.json"), ("confirm", True)])

    def reply(dialog: Any) -> None:
        kind, answer = next(answers)
        assert dialog.type == kind, (dialog.type, dialog.message)
        if kind == "confirm":
            assert "mine.json exists already" in dialog.message
            dialog.accept() if answer else dialog.dismiss()
        else:
            dialog.accept(answer)

    page.on("dialog", reply)
    page.click("#save")
    page.wait_for_timeout(500)
    assert (server_workspace / "mine.json").read_bytes() == before
    page.click("#save")
    page.wait_for_function("document.querySelector('#canvas-hint').textContent === 'Saved mine.json.'")
    assert load_scene(server_workspace / "mine.json") == load_demo("spring")
    # The picker lists the saved file, selected.
    page.wait_for_function("document.querySelector('#scene-picker').value === 'mine.json'", timeout=5_000)
    page.remove_listener("dialog", reply)

    # A bad field: Save and Download refuse, say which field, and write nothing.
    page.locator('input[data-path="particles.0.m"]').fill("-3")
    page.locator('input[data-path="particles.1.m"]').fill("5")
    page.click("#save")
    problems = page.locator("#problems")
    problems.wait_for(state="visible", timeout=5_000)
    page.screenshot(path=str(shots / "save-refused.png"))
    text = problems.inner_text()
    assert "Not saved" in text and "particles.0.m" in text and "greater than 0" in text, text
    assert load_scene(server_workspace / "mine.json") == load_demo("spring")
    downloads: list[Any] = []
    page.on("download", downloads.append)
    page.click("#save-json")
    page.wait_for_timeout(500)
    assert downloads == [] and "Not exported" in problems.inner_text()


def test_a_webm_film_of_a_finished_run_is_the_whole_run_and_ends_with_it(page: Any, shots: Path) -> None:
    from fosssim.demos import load_demo

    scene = scene_to_dict(load_demo("spring"))
    scene["duration"] = 1.0  # 100 steps: under two seconds at 60 frames a second
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
    page.wait_for_function("window.__fosssim.step === 100 && !window.__fosssim.playing", timeout=30_000)
    # Recording replays the run from its start and stops, downloading, when it ends.
    with page.expect_download(timeout=20_000) as info:
        page.click("#export-webm")
        page.wait_for_function("window.__fosssim.playing && window.__fosssim.playhead < 20", timeout=5_000)
    webm = Path(info.value.path()).read_bytes()
    (shots / "run.webm").write_bytes(webm)
    assert webm[:4] == b"\x1a\x45\xdf\xa3" and len(webm) > 1000
    assert page.locator("#export-webm").inner_text() == "● WebM"


MINE_XML = """<!-- two balls on a spring, written by hand -->
<scene>
  <duration time = "2"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <!-- the left one is heavy -->
  <particle m="10" px="-1" py="0" vx="0" vy="0" fixed="0"/>
  <particle px="1" m="1" py="0" vx="0" vy="0" fixed="0" radius="0.2"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="5" l0="1.5"/>
</scene>
"""


def test_save_keeps_the_files_comments_asks_if_it_changed_and_save_as_asks_a_name(
        page: Any, server_workspace: Path, shots: Path) -> None:
    mine = server_workspace / "mine.xml"
    mine.write_text(MINE_XML)
    page.reload()
    page.wait_for_function("[...document.querySelector('#scene-picker').options].some(o => o.value === 'mine.xml')",
                           timeout=20_000)
    page.select_option("#scene-picker", "mine.xml")
    page.wait_for_function("document.querySelector('#scene-name').textContent === 'mine.xml'", timeout=20_000)
    wait_for_scene(page, 2)
    dialogs: list[str] = []
    answers = iter([False, "copy.xml"])

    def reply(dialog: Any) -> None:
        dialogs.append(f"{dialog.type}: {dialog.message}")
        answer = next(answers)
        if answer is False:
            dialog.dismiss()
        else:
            dialog.accept(answer)

    page.on("dialog", reply)
    # Ctrl+S over its own, unchanged file: no question; comments and untouched elements kept.
    page.locator('input[data-path="particles.1.m"]').fill("3")
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("Control+s")
    page.wait_for_function("document.querySelector('#canvas-hint').textContent === 'Saved mine.xml.'")
    text = mine.read_text()
    assert "<!-- the left one is heavy -->" in text and '<duration time = "2"/>' in text, text
    assert load_scene(mine).particles[1].m == 3 and dialogs == []
    # Changed on disk since: Ctrl+S asks, and "no" keeps the other program's change.
    mine.write_text(text.replace('k="5"', 'k="6"'))
    page.locator('input[data-path="particles.1.m"]').fill("4")
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("Control+s")
    page.wait_for_timeout(800)
    assert dialogs and "mine.xml has changed on disk since it was opened" in dialogs[0], dialogs
    assert 'k="6"' in mine.read_text() and load_scene(mine).particles[1].m == 3
    # Ctrl+Shift+S asks for a name and writes a new file; the original stays.
    page.keyboard.press("Control+Shift+s")
    page.wait_for_function("document.querySelector('#canvas-hint').textContent === 'Saved copy.xml.'")
    assert dialogs[1].startswith("prompt:"), dialogs
    assert load_scene(server_workspace / "copy.xml").particles[1].m == 4
    assert 'k="6"' in mine.read_text()
    page.screenshot(path=str(shots / "save-as.png"))
