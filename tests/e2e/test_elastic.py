"""Elastic bodies in the page: the strain colours of constant strain triangles, the Mesh form."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png
from fosssim.demos import load_demo
from fosssim.forces.elastic_cst import triangle_strain
from fosssim.io.json import scene_from_dict, scene_to_dict
from fosssim.simulation import Simulation

READY = "window.__fosssim && window.__fosssim.ready"
# The ends of the page's diverging map (web/src/player/strain.ts); white in the middle.
STRETCHED = (0.698, 0.094, 0.169)
COMPRESSED = (0.129, 0.4, 0.675)


def _open_demo(page: Any, name: str) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.select_option("#scene-picker", name)
    page.wait_for_function(f"{READY} && window.__fosssim.triangles.length > 0", timeout=30_000)


def _pause_at(page: Any, step: int) -> int:
    """Play until at least ``step``, pause, and return the step shown (its frame)."""
    page.wait_for_function(f"window.__fosssim.step >= {step}", timeout=60_000)
    page.click("#play")  # pause
    page.wait_for_function("!window.__fosssim.playing", timeout=10_000)
    page.wait_for_timeout(300)  # the last frames arrive and the playhead settles
    return int(page.evaluate("window.__fosssim.step"))


def _canvas_pixels(page: Any, shot: Path) -> tuple[np.ndarray, dict[str, float]]:
    box = page.locator("#view").bounding_box()
    pixels = decode_png(page, page.screenshot(path=str(shot)))
    return pixels, box


def _pixel_at(page: Any, pixels: np.ndarray, box: dict[str, float], x: float, y: float) -> np.ndarray:
    sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")
    return pixels[int(round(box["y"] + sy)), int(round(box["x"] + sx))].astype(int)


def _check_triangle_colours(page: Any, scene_json: dict[str, Any], shot: Path) -> None:
    """At the paused frame, the most stretched and most compressed triangles are red and blue,
    as the simulation (run here, in Python) says."""
    step = int(page.evaluate("window.__fosssim.step"))
    sim = Simulation(scene_from_dict(scene_json))
    for _ in range(step):
        sim.step()
    tris, strain = triangle_strain(sim.system, sim.x)
    assert page.evaluate("window.__fosssim.triangles") == tris.tolist()
    shown = np.array(page.evaluate("window.__fosssim.strain()"))
    np.testing.assert_allclose(shown, strain, atol=1e-6)
    assert page.evaluate("window.__fosssim.strainShown") is True
    bar = page.locator("#strain-bar")
    assert bar.is_visible()
    R = page.evaluate("window.__fosssim.strainRange")
    assert R >= np.abs(strain).max() and "%" in bar.inner_text()
    pixels, box = _canvas_pixels(page, shot)
    X = np.array(page.evaluate("window.__fosssim.positions()")).reshape(-1, 2)
    for t, sign in ((int(np.argmax(strain)), 1), (int(np.argmin(strain)), -1)):
        assert sign * strain[t] > 0.1 * R, (strain[t], R)  # coloured, not white
        cx, cy = X[tris[t]].mean(axis=0)
        rgb = _pixel_at(page, pixels, box, cx, cy)
        r, g, b = rgb
        if sign > 0:
            assert r > b + 10 and r > g + 10, (t, strain[t], R, rgb)  # reddish: stretched
        else:
            assert b > r + 10, (t, strain[t], R, rgb)  # bluish: compressed
        # and as deep as the map says: white blended toward the end colour by |strain| / R
        end = STRETCHED if sign > 0 else COMPRESSED
        u = min(1.0, abs(strain[t]) / R)
        want = 255 * (1 + u * (np.array(end) - 1))
        np.testing.assert_allclose(rgb, want, atol=10, err_msg=f"triangle {t} strain {strain[t]}")


def test_elastic_sheet_demo_shows_strain_colours(page: Any, shots: Path) -> None:
    _open_demo(page, "elastic-sheet")
    assert page.locator("#strain-toggle").is_checked()
    _pause_at(page, 40)
    _check_triangle_colours(page, scene_to_dict(load_demo("elastic-sheet")), shots / "elastic-sheet.png")
    # The toggle turns the fill and the bar off (and on again).
    page.click("#strain-toggle")
    page.wait_for_function("!window.__fosssim.strainShown", timeout=5_000)
    # The bar follows at the next animation frame.
    page.locator("#strain-bar").wait_for(state="hidden", timeout=5_000)
    page.screenshot(path=str(shots / "elastic-sheet-no-strain.png"))
    page.click("#strain-toggle")
    page.wait_for_function("window.__fosssim.strainShown", timeout=5_000)


def _mesh_field(page: Any, name: str) -> Any:
    return page.locator(f"input[data-mesh='{name}']")


def _open_mesh_form(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.select_option("#scene-picker", "*new")
    page.wait_for_function("window.__fosssim.scene.particles.length === 0", timeout=10_000)
    page.click("details[data-section=mesh] > summary")


def test_a_sheet_made_with_the_mesh_form_plays_with_strain_colours(page: Any, shots: Path) -> None:
    _open_mesh_form(page)
    for name, value in (("width", "2"), ("height", "0.5"), ("nx", "10"), ("ny", "3"),
                        ("youngsmodulus", "1500"), ("cx", "1"), ("cy", "0")):
        _mesh_field(page, name).fill(value)
    assert page.locator("input[data-mesh-fixed=left]").is_checked()  # "fix left edge" by default
    page.screenshot(path=str(shots / "mesh-form.png"))
    page.click("[data-action=add-mesh]")
    page.wait_for_function(f"{READY} && window.__fosssim.triangles.length === 60", timeout=30_000)
    scene = page.evaluate("window.__fosssim.scene")
    assert len(scene["particles"]) == 11 * 4
    assert [p["fixed"] for p in scene["particles"]] == [p["px"] == 0.0 for p in scene["particles"]]
    types = [f["type"] for f in scene["forces"]]
    assert types.count("elasticbodycstforce") == 60 and types.count("simplegravity") == 1
    assert scene["integrator"]["type"] == "implicit-euler"
    page.click("#play")
    _pause_at(page, 40)
    _check_triangle_colours(page, scene, shots / "mesh-sheet-playing.png")


def test_mesh_form_shows_problems_at_fields_and_adds_nothing(page: Any, shots: Path) -> None:
    _open_mesh_form(page)
    _mesh_field(page, "width").fill("-1")
    msg = page.locator("input[data-mesh='width'] + .field-msg")
    assert "greater than 0" in msg.inner_text()
    page.click("[data-action=add-mesh]")
    page.wait_for_timeout(300)
    assert page.evaluate("window.__fosssim.scene.particles.length") == 0
    _mesh_field(page, "width").fill("2")
    assert msg.inner_text() == ""
    # A polygon whose edges cross passes the page's checks; the server's problem shows at the field.
    page.select_option("select[data-mesh-shape]", "polygon")
    _mesh_field(page, "points").fill("0 0; 1 1; 1 0; 0 1")
    page.click("[data-action=add-mesh]")
    points_msg = page.locator("input[data-mesh='points'] + .field-msg")
    points_msg.wait_for(state="visible", timeout=10_000)
    assert "cross" in points_msg.inner_text()
    page.screenshot(path=str(shots / "mesh-form-problem.png"))
    assert page.evaluate("window.__fosssim.scene.particles.length") == 0
    # A rod then adds fine to the same scene.
    page.select_option("select[data-mesh-shape]", "rod")
    _mesh_field(page, "points").fill("0 0; 2 0")
    _mesh_field(page, "segments").fill("8")
    page.click("[data-action=add-mesh]")
    page.wait_for_function("window.__fosssim.scene.particles.length === 9", timeout=10_000)
    types = [f["type"] for f in page.evaluate("window.__fosssim.scene.forces")]
    assert types.count("elasticbodyspringforce") == 8 and types.count("elasticbodybendingforce") == 7
