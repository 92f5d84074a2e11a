"""The stable-fluids page: the gallery opens it, it plays, the mouse paints dye that moves."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any


def _open(page: Any, server: str) -> None:
    page.goto(server + "fluids.html")
    page.wait_for_function("window.__fluid && window.__fluid.received() > 3", timeout=30_000)


def test_the_gallery_opens_the_fluid_demo_and_it_plays(page: Any, server: str, shots: Path) -> None:
    page.wait_for_function("window.__fosssim && window.__fosssim.ready", timeout=30_000)
    page.select_option("#scene-picker", "*fluids")
    page.wait_for_url("**/fluids.html", timeout=10_000)
    page.wait_for_function("window.__fluid && window.__fluid.received() > 3", timeout=30_000)
    assert page.evaluate("window.__fluid.n()") == 64
    a = page.evaluate("window.__fluid.step()")
    page.wait_for_timeout(1000)
    b = page.evaluate("window.__fluid.step()")
    assert b > a >= 0
    dye = page.evaluate("window.__fluid.dye()")
    assert dye is not None and dye["total"] > 10  # the demo's blob
    fps = page.evaluate("window.__fluid.framesPerSecond()")
    print(f"fluid demo (64x64): {fps} frames/s received")
    assert fps >= 20
    page.screenshot(path=str(shots / "fluid-demo.png"))


def test_painting_dye_and_pushing_it(page: Any, server: str, shots: Path) -> None:
    _open(page, server)
    # a fluid at rest without dye
    page.select_option("select[name=pattern]", "0")
    page.uncheck("input[name=blob]")
    page.uncheck("input[name=source]")
    page.fill("input[name=vorticity]", "0")
    page.click("#fluid-form button[type=submit]")
    page.wait_for_function("window.__fluid.received() > 3 && window.__fluid.dye() === null",
                           timeout=30_000)
    box = page.locator("#fluid-canvas").bounding_box()
    x0, y0 = box["x"] + 0.2 * box["width"], box["y"] + 0.5 * box["height"]
    page.mouse.move(x0, y0)
    page.mouse.down()
    for k in range(1, 11):  # a quick stroke to the right
        page.mouse.move(x0 + 0.04 * k * box["width"], y0)
        time.sleep(0.016)
    page.mouse.up()
    page.wait_for_function("window.__fluid.dye() !== null", timeout=10_000)
    first = page.evaluate("window.__fluid.dye()")
    step = page.evaluate("window.__fluid.step()")
    page.wait_for_function(f"window.__fluid.step() > {step + 40}", timeout=30_000)
    later = page.evaluate("window.__fluid.dye()")
    assert later["x"] > first["x"] + 0.02, (first, later)  # carried along the stroke
    assert later["total"] > 0.5 * first["total"]  # and still there (the walls keep it in)
    page.screenshot(path=str(shots / "fluid-painted.png"))
