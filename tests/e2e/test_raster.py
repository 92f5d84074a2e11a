"""Big scenes in a browser without a GPU: the page draws thin edges and small discs on the CPU
(web/src/player/raster.ts) and must show the same picture as WebGL does, on screen and in the
PNG export."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from e2e.harness import decode_png

READY = "window.__fosssim && window.__fosssim.ready"
G = 45  # a G x G grid: 2025 discs and 1980 edges, enough for the CPU path
PARTICLE = np.array([0.651, 0.294, 0.0]) * 255  # the default particle colour
EDGE = np.array([0.0, 0.0, 255.0])
BACKGROUND = np.array([255.0, 255.0, 255.0])


PATH_RGB = np.array([0.0, 0.6, 0.0]) * 255


def grid_scene(extras: bool = False) -> dict[str, Any]:
    """Fixed particles one unit apart, each row joined by thin blue edges; with ``extras``, a
    halfplane right of the grid (x > 26) and a particle left of it moving up at 2 units/s,
    drawing its path."""
    particles = [{"m": 1, "px": c - (G - 1) / 2, "py": r - (G - 1) / 2, "vx": 0, "vy": 0, "fixed": True,
                  "radius": 0.3} for r in range(G) for c in range(G)]
    edges = [{"i": r * G + c, "j": r * G + c + 1, "radius": 0.0} for r in range(G) for c in range(G - 1)]
    scene = {
        "description": "raster check", "duration": 10.0, "integrator": {"type": "symplectic-euler", "dt": 0.01},
        "viewport": {"cx": 0, "cy": 0, "size": (G + 1) / 2}, "particles": particles, "edges": edges,
        "edgecolors": [{"i": k, "r": 0, "g": 0, "b": 1} for k in range(len(edges))],
    }
    if extras:
        particles.append({"m": 1, "px": -30, "py": -15, "vx": 0, "vy": 2, "fixed": False, "radius": 0.3})
        scene["halfplanes"] = [{"px": 26, "py": 0, "nx": -1, "ny": 0}]
        scene["particlepaths"] = [{"i": G * G, "duration": 10.0, "r": 0, "g": 0.6, "b": 0}]
    return scene


def screen(page: Any, x: float, y: float) -> tuple[int, int]:
    sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")
    return int(sx), int(sy)


def picture(page: Any, mode: str, shot: Path) -> tuple[dict[str, Any], np.ndarray]:
    page.evaluate(f"window.__fosssim.setRaster('{mode}')")
    page.wait_for_timeout(200)
    raster = page.evaluate("window.__fosssim.raster")
    return raster, decode_png(page, page.locator("#view").screenshot(path=str(shot))).astype(float)


def check_picture(page: Any, image: np.ndarray, what: str) -> None:
    """Discs at particle centres, blue between joined neighbours, background between rows."""
    half = (G - 1) / 2
    for r, c in ((0, 0), (10, 30), (G - 1, G - 1), (22, 7)):
        x, y = c - half, r - half
        sx, sy = screen(page, x, y)
        assert np.abs(image[sy, sx] - PARTICLE).max() < 30, (what, "disc", r, c, image[sy, sx])
        # Half-way to the right-hand neighbour: the 1-pixel line, in one of the rows around y.
        if c < G - 1:
            ex, ey = screen(page, x + 0.5, y)
            best = min(np.abs(image[ey + d, ex] - EDGE).max() for d in (-1, 0, 1))
            assert best < 30, (what, "edge", r, c, [image[ey + d, ex] for d in (-1, 0, 1)])
        # Half-way to the row above: nothing there.
        if r < G - 1:
            bx, by = screen(page, x + 0.5, y + 0.5)
            assert np.abs(image[by, bx] - BACKGROUND).max() < 5, (what, "gap", r, c, image[by, bx])


@pytest.mark.parametrize("extras", [False, True], ids=["grid", "grid-halfplane-path"])
def test_cpu_and_webgl_draw_the_same_picture(page: Any, shots: Path, extras: bool) -> None:
    scene = grid_scene(extras)
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * len(scene['particles'])}"
                           " && window.__fosssim.step > 100", timeout=60_000)
    page.keyboard.press(" ")  # pause: the picture stays put

    raster, auto = picture(page, "auto", shots / "raster-auto.png")
    if raster["software"]:  # headless Chromium here: WebGL is SwiftShader, so auto draws on the CPU
        assert raster["cpuEdges"] and raster["cpuDiscs"] and raster["cpuCanvas"], raster
    cpu_raster, cpu = picture(page, "cpu", shots / "raster-cpu.png")
    assert cpu_raster["cpuEdges"] and cpu_raster["cpuDiscs"] and cpu_raster["cpuCanvas"], cpu_raster
    assert page.locator("#view-cpu").is_visible()
    gpu_raster, gpu = picture(page, "gpu", shots / "raster-webgl.png")
    assert not (gpu_raster["cpuEdges"] or gpu_raster["cpuDiscs"] or gpu_raster["cpuCanvas"]), gpu_raster
    assert not page.locator("#view-cpu").is_visible()

    check_picture(page, cpu, "cpu")
    check_picture(page, gpu, "webgl")
    if extras:
        # The halfplane's tint, its boundary line and the path look the same either way.
        y_path = page.evaluate("window.__fosssim.positions()")[-1] - 0.5
        for what, (x, y) in (("tint", (35, 0)), ("path", (-30, y_path))):
            sx, sy = screen(page, x, y)
            assert np.abs(cpu[sy, sx] - gpu[sy, sx]).max() < 4, (what, cpu[sy, sx], gpu[sy, sx])
        tint = cpu[screen(page, 35, 0)[1], screen(page, 35, 0)[0]]
        assert 200 < tint.max() < 250 and tint.min() < 230, tint  # tinted, not the white background
        path = cpu[screen(page, -30, y_path)[1], screen(page, -30, y_path)[0]]
        assert np.abs(path - PATH_RGB).max() < 30, path
        lx, ly = screen(page, 26, 0)
        line_cpu = [cpu[ly, lx + d] for d in (0, 1, 2)]
        line_gpu = [gpu[ly, lx + d] for d in (0, 1, 2)]
        assert any(np.abs(p - line_cpu[0]).max() < 4 for p in line_gpu), (line_cpu, line_gpu)
    # Pixel for pixel the two differ only where a line or a disc's rim falls on another pixel.
    differs = (np.abs(cpu - gpu).max(axis=2) > 60).mean()
    assert differs < 0.02, f"{differs:.1%} of the pixels differ between the CPU and WebGL pictures"


def test_png_export_of_a_cpu_drawn_picture_shows_it(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", grid_scene())
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * G * G}"
                           " && window.__fosssim.step > 5", timeout=60_000)
    page.keyboard.press(" ")
    page.evaluate("window.__fosssim.setRaster('cpu')")
    assert page.evaluate("window.__fosssim.raster.cpuCanvas")
    with page.expect_download() as info:
        page.click("#export-png")
    png = Path(info.value.path()).read_bytes()
    (shots / "raster-export.png").write_bytes(png)
    check_picture(page, decode_png(page, png).astype(float), "export")
    # The page draws on the CPU canvas again afterwards.
    page.wait_for_timeout(200)
    assert page.evaluate("window.__fosssim.raster.cpuCanvas")
    assert page.locator("#view-cpu").is_visible()


def _read(page: Any, redraw: bool) -> np.ndarray:
    """The picture on the canvas (``redraw``: painted again on the page's thread first), (H, W, 3)."""
    import base64
    pic = page.evaluate(f"window.__fosssim.readPicture({'true' if redraw else 'false'})")
    rgba = np.frombuffer(base64.b64decode(pic["data"]), dtype=np.uint8).reshape(pic["height"], pic["width"], 4)
    return rgba[:, :, :3].astype(int)


def test_a_picture_painted_in_the_worker_is_the_one_painted_on_the_page(page: Any, shots: Path) -> None:
    """Big scenes are painted in a worker (web/src/player/painter.ts); forced on here for a small
    one, the pictures it sends back reach the canvas while the run plays, and the last one is,
    pixel for pixel, the picture of the same frame painted on the page's main thread."""
    scene = grid_scene(extras=True)  # a moving particle and its path: a stale picture would differ
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("window.__fosssim.setOffThread('on')")
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * len(scene['particles'])}"
                           " && window.__fosssim.step > 20", timeout=60_000)
    shown = page.evaluate("window.__fosssim.framesShown")
    page.wait_for_function(f"window.__fosssim.framesShown > {shown + 5}", timeout=30_000)
    raster = page.evaluate("window.__fosssim.raster")
    assert raster["cpuCanvas"] and raster["offThread"], raster
    page.keyboard.press(" ")  # pause: the last frame's picture comes from the worker
    page.wait_for_timeout(300)
    page.wait_for_function("!window.__fosssim.raster.painting", timeout=10_000)
    from_worker = _read(page, redraw=False)
    on_page = _read(page, redraw=True)
    assert from_worker.shape == on_page.shape
    differ = int((from_worker != on_page).any(axis=2).sum())
    assert differ == 0, f"{differ} pixels differ between the worker's picture and the page's"
    # The picture shows the scene, path included (not a blank or stale canvas).
    y_path = page.evaluate("window.__fosssim.positions()")[-1] - 0.5
    sx, sy = screen(page, -30, y_path)
    assert np.abs(from_worker[sy, sx] - PATH_RGB).max() < 30, from_worker[sy, sx]
    check_picture(page, from_worker.astype(float), "worker")
    # Painting on the page's thread again: no worker picture follows.
    page.evaluate("window.__fosssim.setOffThread('off')")
    page.keyboard.press(" ")
    page.wait_for_timeout(300)
    assert not page.evaluate("window.__fosssim.raster.offThread")
