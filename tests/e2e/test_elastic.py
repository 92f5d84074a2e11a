"""Elastic bodies in the page: the strain colours of constant strain triangles, the Mesh form."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png
from fosssim.demos import load_demo
from fosssim.forces.elastic_cst import triangle_strain
from fosssim.io.json import scene_from_dict
from fosssim.simulation import Simulation

READY = "window.__fosssim && window.__fosssim.ready"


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
    page.evaluate("window.__fosssim.playhead")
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
        assert sign * strain[t] > 0.2 * R, (strain[t], R)  # clearly coloured, not near white
        cx, cy = X[tris[t]].mean(axis=0)
        r, g, b = _pixel_at(page, pixels, box, cx, cy)
        if sign > 0:
            assert r > b + 40 and r > g + 30, (t, strain[t], (r, g, b))  # reddish: stretched
        else:
            assert b > r + 40, (t, strain[t], (r, g, b))  # bluish: compressed


def test_elastic_sheet_demo_shows_strain_colours(page: Any, shots: Path) -> None:
    _open_demo(page, "elastic-sheet")
    assert page.locator("#strain-toggle").is_checked()
    _pause_at(page, 40)
    from fosssim.io.json import scene_to_dict
    _check_triangle_colours(page, scene_to_dict(load_demo("elastic-sheet")), shots / "elastic-sheet.png")
    # The toggle turns the fill and the bar off (and on again).
    page.click("#strain-toggle")
    page.wait_for_function("!window.__fosssim.strainShown", timeout=5_000)
    assert not page.locator("#strain-bar").is_visible()
    page.screenshot(path=str(shots / "elastic-sheet-no-strain.png"))
    page.click("#strain-toggle")
    page.wait_for_function("window.__fosssim.strainShown", timeout=5_000)
