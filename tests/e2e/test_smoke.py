"""The page loads and the first demo plays at once."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png


def test_first_demo_plays_on_load(page: Any, shots: Path) -> None:
    page.wait_for_function("window.__fosssim && window.__fosssim.ready", timeout=30_000)
    first = page.evaluate("window.__fosssim.framesReceived")
    page.wait_for_function(f"window.__fosssim.framesReceived > {first + 30}", timeout=30_000)
    step_a = page.evaluate("window.__fosssim.step")
    page.wait_for_timeout(500)
    step_b = page.evaluate("window.__fosssim.step")
    assert step_b > step_a > 0, (step_a, step_b)
    assert page.evaluate("window.__fosssim.playing") is True
    # The demo is the 2014 port's spring: two particles, both on screen.
    xy = page.evaluate("window.__fosssim.positions()")
    assert len(xy) == 4
    box = page.locator("canvas").first.bounding_box()
    assert box is not None and box["width"] > 200 and box["height"] > 200
    for k in range(2):
        sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({xy[2 * k]}, {xy[2 * k + 1]})")
        assert 0 <= sx <= box["width"] and 0 <= sy <= box["height"], (k, sx, sy, box)
    shot = shots / "first-demo-playing.png"
    pixels = decode_png(page, page.screenshot(path=str(shot)))
    assert pixels.shape == (800, 1280, 3)
    x, y, w, h = (int(box[k]) for k in ("x", "y", "width", "height"))
    canvas = pixels[y:y + h, x:x + w].reshape(-1, 3)
    colours = np.unique(canvas, axis=0)
    assert len(colours) > 2, "the canvas is blank"  # background alone, or one flat colour
    print(f"screenshot: {shot}")


def test_the_page_script_is_split_into_its_chunks(page: Any) -> None:
    """The page's own chunk stays small: the editor and the exercises' Markdown and KaTeX
    come in chunks of their own (web/vite.config.ts)."""
    page.wait_for_function("window.__fosssim && window.__fosssim.ready", timeout=30_000)
    scripts = page.evaluate("""() => performance.getEntriesByType('resource')
        .filter((e) => e.name.endsWith('.js')).map((e) => [e.name.split('/').pop(), e.decodedBodySize])""")
    sizes = {name.split("-")[0]: size for name, size in scripts}
    assert {"main", "codemirror", "markdown"} <= sizes.keys(), scripts
    assert sizes["main"] < 300_000, scripts  # it was 554 kB with markdown-it and KaTeX in it
    assert sizes["markdown"] > 200_000, scripts
