"""The scene builder in the browser: the 2014 port's example built through the forms, played,
stepped and scrubbed, checked on screen against the simulation; bad fields get their messages;
direct manipulation on the canvas."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png
from fosssim.demos import cloth
from fosssim.io.json import scene_from_dict, scene_to_dict
from fosssim.simulation import Simulation

READY = "window.__fosssim && window.__fosssim.ready"

# RGB (0-255) of the pixels at the given canvas points of a PNG, decoded by the browser.


PARTICLE_RGB = np.array([0.651, 0.294, 0.0]) * 255


def field(page: Any, path: str) -> Any:
    return page.locator(f'input[data-path="{path}"]')


def message(page: Any, path: str) -> str:
    return field(page, path).locator("xpath=..").locator(".field-msg").inner_text()


def simulated_positions(scene: dict[str, Any], step: int) -> np.ndarray:
    sim = Simulation(scene_from_dict(scene))
    for _ in range(step):
        sim.step()
    return sim.x.copy()


def shown(page: Any) -> tuple[int, np.ndarray]:
    step, xy = page.evaluate("[window.__fosssim.step, window.__fosssim.positions()]")
    return int(step), np.array(xy)


def pixels(page: Any, shot: Path, points: list[tuple[float, float]]) -> np.ndarray:
    """RGB (0-255) of the canvas at the given canvas points, from a screenshot saved to ``shot``."""
    image = decode_png(page, page.locator("#view").screenshot(path=str(shot)))
    return np.array([image[int(round(y)), int(round(x))] for x, y in points], dtype=float)


def new_empty_scene(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.select_option("#scene-picker", "*new")
    page.wait_for_function("window.__fosssim.scene.particles.length === 0")


def build_2014_example(page: Any) -> None:
    """Two particles at (-4,0) and (4,0), velocity (1,1), mass 1, radius 1; a spring k=1, l0=4, b=0."""
    new_empty_scene(page)
    for i, x in enumerate(["-4", "4"]):
        page.click('[data-action="add-particle"]')
        for name, value in (("px", x), ("py", "0"), ("vx", "1"), ("vy", "1"), ("m", "1"), ("radius", "1")):
            field(page, f"particles.{i}.{name}").fill(value)
    page.click('[data-action="add-edge"]')
    field(page, "edges.0.i").fill("0")
    field(page, "edges.0.j").fill("1")
    page.select_option('[data-role="force-type"]', "springforce")
    page.click('[data-action="add-force"]')
    for name, value in (("edge", "0"), ("k", "1"), ("l0", "4"), ("b", "0")):
        field(page, f"forces.0.{name}").fill(value)


def test_2014_example_through_the_forms_plays_steps_scrubs(page: Any, shots: Path) -> None:
    build_2014_example(page)
    scene = page.evaluate("window.__fosssim.scene")
    assert [(p["px"], p["py"], p["vx"], p["vy"], p["m"], p["radius"]) for p in scene["particles"]] == [
        (-4, 0, 1, 1, 1, 1), (4, 0, 1, 1, 1, 1)]
    assert scene["edges"] == [{"i": 0, "j": 1, "radius": 0.015}]
    assert scene["forces"] == [{"type": "springforce", "edge": 0, "k": 1, "l0": 4, "b": 0}]
    assert page.locator(".builder-status").inner_text().startswith("Scene is valid")
    # The edited scene is loaded: frame 0 is its initial state.
    page.wait_for_function(READY + " && window.__fosssim.frames === 1 && window.__fosssim.positions()[0] === -4")
    step, xy = shown(page)
    assert step == 0 and xy.tolist() == [-4, 0, 4, 0]
    page.screenshot(path=str(shots / "example-built.png"))

    page.click("#play")
    page.wait_for_function("window.__fosssim.frames > 60", timeout=30_000)
    page.click("#play")  # pause
    page.wait_for_timeout(300)
    assert page.evaluate("window.__fosssim.playing") is False
    frames = page.evaluate("window.__fosssim.frames")
    step, _ = shown(page)
    assert step == frames - 1  # 1x: one step per frame, every frame kept

    page.click("#step")
    page.wait_for_function(f"window.__fosssim.step === {step + 1}")
    step, xy = shown(page)
    np.testing.assert_allclose(xy, simulated_positions(scene, step), rtol=1e-6, atol=1e-5)

    # Scrub back to frame 10: the page shows it from its own store.
    received = page.evaluate("window.__fosssim.framesReceived")
    page.evaluate("""() => { const t = document.querySelector('#timeline');
        t.value = '10'; t.dispatchEvent(new Event('input', {bubbles: true})); }""")
    assert page.evaluate("window.__fosssim.step") == 10
    page.wait_for_timeout(200)
    assert page.evaluate("window.__fosssim.framesReceived") == received  # nothing asked of the server
    step, xy = shown(page)
    want = simulated_positions(scene, 10)
    np.testing.assert_allclose(xy, want, rtol=1e-6, atol=1e-5)
    assert "step 10" in page.inner_text("#readout")

    # On screen: the particle colour at both simulated centres, background far from them.
    centres = [page.evaluate(f"window.__fosssim.worldToScreen({want[2 * k]}, {want[2 * k + 1]})") for k in range(2)]
    corner = (5.0, 5.0)
    rgb = pixels(page, shots / "example-scrubbed-to-step-10.png", centres + [corner])
    for k in range(2):
        assert np.abs(rgb[k] - PARTICLE_RGB).max() < 12, (k, rgb[k])
    assert rgb[2].tolist() == [255, 255, 255]


def test_bad_fields_show_messages_and_the_last_valid_scene_keeps_running(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.frames > 5")
    cases = [
        ("particles.0.m", "-1", "must be greater than 0, got -1"),
        ("integrator.dt", "0", "must be greater than 0, got 0"),
        ("particles.1.px", "", "required: enter a number"),
        ("particles.1.vy", "abc", '"abc" is not a number'),
        ("edges.0.j", "5", "there is no particle 5: the scene has 2 particles (0..1)"),
        ("forces.0.edge", "3", "there is no edge 3: the scene has 1 edges (0..0)"),
    ]
    for path, text, expected in cases:
        field(page, path).fill(text)
        assert message(page, path) == expected
        assert field(page, path).get_attribute("aria-invalid") == "true"
    assert "6 fields need fixing" in page.locator(".builder-status").inner_text()
    page.screenshot(path=str(shots / "bad-fields.png"))
    # The simulation goes on with the last valid scene.
    before = page.evaluate("window.__fosssim.framesReceived")
    page.wait_for_function(f"window.__fosssim.framesReceived > {before + 20}", timeout=20_000)
    assert page.evaluate("window.__fosssim.valid") is False
    # Fixing every field sends the scene again; it restarts with the new mass.
    for path, text in (("particles.0.m", "2"), ("integrator.dt", "0.01"), ("particles.1.px", "4"),
                       ("particles.1.vy", "1"), ("edges.0.j", "1"), ("forces.0.edge", "0")):
        field(page, path).fill(text)
        assert message(page, path) == ""
    assert page.evaluate("window.__fosssim.valid") is True
    page.wait_for_function(READY + " && window.__fosssim.step !== null && window.__fosssim.step < 5", timeout=20_000)
    assert page.evaluate("window.__fosssim.scene.particles[0].m") == 2


def canvas_point(page: Any, x: float, y: float) -> tuple[float, float]:
    box = page.locator("#overlay").bounding_box()
    sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")
    return box["x"] + sx, box["y"] + sy


def test_canvas_click_drag_velocity_and_spring(page: Any, shots: Path) -> None:
    new_empty_scene(page)
    page.wait_for_timeout(300)
    box = page.locator("#overlay").bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.35, box["y"] + box["height"] * 0.5)
    page.mouse.click(box["x"] + box["width"] * 0.65, box["y"] + box["height"] * 0.5)
    ps = page.evaluate("window.__fosssim.scene.particles")
    assert len(ps) == 2 and ps[0]["px"] < 0 < ps[1]["px"], ps
    r_px = ps[0]["radius"] * page.evaluate("Math.min(window.__fosssim.view.width, window.__fosssim.view.height) / (2 * window.__fosssim.view.half)")
    assert r_px > 10, r_px

    # Drag particle 0 by its rim: it moves by the drag.
    x0, y0 = canvas_point(page, ps[0]["px"], ps[0]["py"])
    page.mouse.move(x0 + 0.8 * r_px, y0)
    page.mouse.down()
    page.mouse.move(x0 + 0.8 * r_px, y0 - 40, steps=5)
    page.mouse.up()
    moved = page.evaluate("window.__fosssim.scene.particles[0]")
    assert abs(moved["px"] - ps[0]["px"]) < 0.01 and moved["py"] > ps[0]["py"] + 0.5, moved

    # Drag from its centre to empty space: that sets its velocity (an arrow of 1 s).
    page.wait_for_function(READY)
    x0, y0 = canvas_point(page, moved["px"], moved["py"])
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x0, y0 + 60, steps=5)
    page.screenshot(path=str(shots / "aiming-velocity.png"))
    page.mouse.up()
    v = page.evaluate("window.__fosssim.scene.particles[0]")
    scale = page.evaluate("Math.min(window.__fosssim.view.width, window.__fosssim.view.height) / (2 * window.__fosssim.view.half)")
    assert abs(v["vx"]) < 0.01 and abs(v["vy"] + 60 / scale) < 0.02, v

    # Drag from its centre onto particle 1: a spring joins them, at rest at their distance.
    page.wait_for_function(READY)
    x1, y1 = canvas_point(page, ps[1]["px"], ps[1]["py"])
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x1, y1, steps=8)
    page.mouse.up()
    scene = page.evaluate("window.__fosssim.scene")
    assert scene["edges"] == [{"i": 0, "j": 1, "radius": 0.015}]
    (spring,) = scene["forces"]
    assert spring["type"] == "springforce" and spring["edge"] == 0 and spring["k"] == 1
    dist = np.hypot(scene["particles"][1]["px"] - v["px"], scene["particles"][1]["py"] - v["py"])
    assert abs(spring["l0"] - dist) < 1e-3
    assert page.evaluate("window.__fosssim.valid") is True
    page.wait_for_function(READY + " && window.__fosssim.frames === 1")
    page.screenshot(path=str(shots / "canvas-built.png"))


def test_long_lists_are_paged_and_every_item_is_reachable(page: Any) -> None:
    """A 12x12 cloth: 50 edges and 50 forces a page; the pager reaches the rest; a new edge shows."""
    page.wait_for_function(READY, timeout=30_000)
    scene = scene_to_dict(cloth(g=12, shear=False))
    edges, forces = len(scene["edges"]), len(scene["forces"])
    assert edges > 100 and forces > 100
    page.evaluate("t => window.__fosssim.loadScene(JSON.parse(t), false)", json.dumps(scene))
    page.wait_for_function(f"window.__fosssim.scene.edges.length === {edges}")
    for kind in ("edges", "forces"):
        paths = page.eval_on_selector_all(
            f'[data-section="{kind}"] input[data-path]', "els => els.map(e => e.dataset.path)")
        shown_items = {int(p.split(".")[1]) for p in paths}
        assert shown_items == set(range(50)), (kind, sorted(shown_items)[:3], len(shown_items))
        page.click(f'[data-section="{kind}"] .pager button:has-text("next")')
        paths = page.eval_on_selector_all(
            f'[data-section="{kind}"] input[data-path]', "els => els.map(e => e.dataset.path)")
        assert {int(p.split(".")[1]) for p in paths} == set(range(50, 100)), kind
    page.click('[data-action="add-edge"]')
    page.wait_for_function(f"window.__fosssim.scene.edges.length === {edges + 1}")
    assert field(page, f"edges.{edges}.i").count() == 1
    assert field(page, "edges.50.i").count() == 0


def test_undo_takes_back_a_click_on_the_canvas_and_redo_repeats_it(page: Any, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 30", timeout=30_000)
    before = page.evaluate("window.__fosssim.scene")
    assert page.locator("#undo").is_disabled()
    box = page.locator("#overlay").bounding_box()
    page.mouse.click(box["x"] + box["width"] * 0.2, box["y"] + box["height"] * 0.2)
    page.wait_for_function("window.__fosssim.scene.particles.length === 3")
    assert page.locator("#undo").is_enabled()
    page.keyboard.press("Control+z")
    page.wait_for_function("window.__fosssim.scene.particles.length === 2")
    assert page.evaluate("window.__fosssim.scene") == before
    assert page.inner_text("#canvas-hint") == "Undone."
    # The scene as it was is the one simulated again.
    page.wait_for_function(READY + " && window.__fosssim.valid && window.__fosssim.positions().length === 4",
                           timeout=20_000)
    page.click("#redo")
    page.wait_for_function("window.__fosssim.scene.particles.length === 3")
    # In a text field Ctrl+Z belongs to the field, not to the scene.
    field(page, "particles.0.m").fill("7")
    field(page, "particles.0.m").press("Control+z")
    assert page.evaluate("window.__fosssim.scene.particles.length") == 3
    page.screenshot(path=str(shots / "undo-redo.png"))
