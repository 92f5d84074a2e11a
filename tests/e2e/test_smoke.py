"""The page loads and the first demo plays at once."""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

# Count the distinct colours of a rectangle of a PNG, decoded by the browser itself.
_COLOURS = """async ([png, x, y, w, h]) => {
  const img = new Image();
  img.src = "data:image/png;base64," + png;
  await img.decode();
  const c = document.createElement("canvas");
  c.width = img.width; c.height = img.height;
  const g = c.getContext("2d");
  g.drawImage(img, 0, 0);
  const d = g.getImageData(x, y, w, h).data;
  const seen = new Set();
  for (let i = 0; i < d.length; i += 4) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
  return [img.width, img.height, seen.size];
}"""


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
    png = page.screenshot(path=str(shot))
    rect = [int(box["x"]), int(box["y"]), int(box["width"]), int(box["height"])]
    w, h, colours = page.evaluate(_COLOURS, [base64.b64encode(png).decode()] + rect)
    assert (w, h) == (1280, 800)
    assert colours > 2, "the canvas is blank"  # background alone, or one flat colour
    print(f"screenshot: {shot}")
