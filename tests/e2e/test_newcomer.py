"""The page as a newcomer meets it: the motion stays in sight without touching the view, discs
are round (the CPU and WebGL pictures agree), the scene's own words, help, editing small
particles with the mouse, plots and fields that show their numbers, the server's state in
plain sight, and the page from the keyboard and at 800 px."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
from playwright.sync_api import TimeoutError as PlaywrightTimeout
import pytest

from e2e.harness import Server, decode_png
from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from oracle import oracle_dir

READY = "window.__fosssim && window.__fosssim.ready"

# Course scenes copied into the test's workspace (read from the oracle folder, never kept).
COURSE = {
    "pendulum.xml": "t1m3/SystemTests/MultiplePendulumLinearizedImplicit.xml",
    "floor-ceiling.xml": "t2m1/HalfplaneTests/test01.xml",
    "drop.xml": "t2m1/HalfplaneTests/test00.xml",
}


@pytest.fixture
def server_workspace(tmp_path: Path) -> Path:
    d = tmp_path / "workspace"
    d.mkdir()
    src = oracle_dir()
    if src is None:
        pytest.skip("the course's scenes (../shared/oracle) are not here; set FOSSSIM_ORACLE_DIR")
    for name, rel in COURSE.items():
        assert (src / rel).is_file(), f"{src / rel} is missing (FOSSSIM_ORACLE_DIR={src})"
        shutil.copy(src / rel, d / name)
    return d


def open_scene(page: Any, name: str) -> None:
    """Choose `name` in the picker and wait for its first frame."""
    page.wait_for_function(READY, timeout=30_000)
    page.select_option("#scene-picker", name)
    page.wait_for_function(f"{READY} && document.querySelector('#scene-name').textContent === {name!r}"
                           " && window.__fosssim.frames > 0", timeout=30_000)


def set_speed(page: Any, index: int) -> None:
    page.evaluate(f"""() => {{ const s = document.querySelector('#speed');
        s.value = '{index}'; s.dispatchEvent(new Event('input', {{bubbles: true}})); }}""")


# In the page: at every drawn frame, count the particles not wholly on the canvas and the
# halfplanes' points off it, until the run has ended (or `ms` have passed).
WATCH = """async (ms) => {
  const f = window.__fosssim;
  const w = { frames: 0, maxOut: 0, halfplanesOff: 0, steps: new Set() };
  const t0 = performance.now();
  await new Promise((done) => {
    const tick = () => {
      if (f.ready) {
        w.frames++;
        w.steps.add(f.step);
        w.maxOut = Math.max(w.maxOut, f.outOfView());
        for (const h of f.scene.halfplanes) {
          const [sx, sy] = f.worldToScreen(h.px, h.py);
          if (!(sx >= 0 && sx <= f.view.width && sy >= 0 && sy <= f.view.height)) w.halfplanesOff++;
        }
      }
      const ended = !f.playing && f.frames > 1;
      if (ended || performance.now() - t0 > ms) done(); else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
  return { frames: w.frames, maxOut: w.maxOut, halfplanesOff: w.halfplanesOff, steps: w.steps.size,
           lastStep: f.step, playing: f.playing };
}"""


@pytest.mark.parametrize("scene", ["spring", "pendulum.xml", "floor-ceiling.xml"])
def test_the_whole_motion_stays_in_sight_without_touching_the_view(page: Any, shots: Path,
                                                                 scene: str) -> None:
    if scene == "spring":  # the demo that greets a newcomer: it drifts away as it swings
        page.wait_for_function(READY + " && window.__fosssim.frames > 0", timeout=30_000)
        page.evaluate("(s) => window.__fosssim.loadScene(s, false)", scene_to_dict(load_demo("spring")))
        page.wait_for_function(READY, timeout=30_000)
    else:
        open_scene(page, scene)
        page.click("#play")  # pause: the run starts below at 10x from its first frame
    page.keyboard.press("r")
    page.wait_for_function("window.__fosssim.step === 0 && !window.__fosssim.playing")
    set_speed(page, 6)  # 10x
    page.click("#play")
    seen = page.evaluate(WATCH, 90_000)
    steps = page.evaluate("window.__fosssim.scene.duration / window.__fosssim.scene.integrator.dt")
    assert not seen["playing"] and seen["lastStep"] == round(steps), seen  # the whole run was watched
    assert seen["frames"] > 30 and seen["steps"] > 30, seen
    assert seen["maxOut"] == 0, f"particles left the picture: {seen}"
    assert seen["halfplanesOff"] == 0, f"a wall was out of the picture: {seen}"
    # Not by zooming out to nothing: the run's box fills a good part of the canvas.
    run, view = page.evaluate("[window.__fosssim.camera.run, window.__fosssim.view]")
    scale = min(view["width"], view["height"]) / (2 * view["half"])
    fill = max((run["maxX"] - run["minX"]) * scale / view["width"],
               (run["maxY"] - run["minY"]) * scale / view["height"])
    assert fill > 0.5, (fill, run, view)
    page.screenshot(path=str(shots / f"in-sight-{scene}.png"))


def test_follow_mode_keeps_the_particles_in_view_and_moves_with_them(page: Any) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 0", timeout=30_000)
    page.click("#play")
    page.keyboard.press("r")
    page.wait_for_function("window.__fosssim.step === 0 && !window.__fosssim.playing")
    page.select_option("#camera-mode", "follow")
    assert page.evaluate("window.__fosssim.camera.mode") == "follow"
    start = page.evaluate("window.__fosssim.view")
    set_speed(page, 6)
    page.click("#play")
    seen = page.evaluate(WATCH, 90_000)
    assert seen["maxOut"] == 0 and seen["frames"] > 30, seen
    end = page.evaluate("window.__fosssim.view")
    # The pair drifts 20 units right and up: the view went with it, without zooming far out.
    assert end["cx"] > start["cx"] + 10 and end["cy"] > start["cy"] + 5, (start, end)
    assert end["half"] < 2 * start["half"], (start, end)


def test_fit_view_fits_the_whole_run_and_a_scenes_own_viewport_is_kept(page: Any) -> None:
    open_scene(page, "drop.xml")  # has <viewport cx="0" cy="0" size="3"/>
    assert page.evaluate("[window.__fosssim.view.cx, window.__fosssim.view.cy, window.__fosssim.view.half]") == [0, 0, 3]
    open_scene(page, "pendulum.xml")  # no viewport: the run decides
    page.wait_for_function("window.__fosssim.t > 1.5", timeout=30_000)
    page.click("#play")  # pause
    for _ in range(6):
        page.keyboard.press("+")
    page.keyboard.press("ArrowLeft")
    assert page.evaluate("window.__fosssim.camera.manual") is True
    assert page.evaluate("window.__fosssim.outOfView()") > 0  # zoomed in on part of it
    page.click("#fit")
    run, view, manual = page.evaluate("[__fosssim.camera.run, __fosssim.view, __fosssim.camera.manual]")
    assert manual is False
    scale = min(view["width"], view["height"]) / (2 * view["half"])
    # Every place the particles have been, not only the shown frame.
    for x, y in ((run["minX"], run["minY"]), (run["maxX"], run["maxY"])):
        sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")
        assert -1 <= sx <= view["width"] + 1 and -1 <= sy <= view["height"] + 1, (x, y, sx, sy, view)
    assert (run["maxY"] - run["minY"]) > 3, run  # the chain swung down: the run is more than frame 0
    assert (run["maxX"] - run["minX"]) * scale > 0.5 * view["width"] or (run["maxY"] - run["minY"]) * scale > 0.5 * view["height"]


DISC_RADII = [0.03, 0.06, 0.1, 0.16, 0.25, 0.4, 0.6, 0.9]


def disc_scene() -> dict[str, Any]:
    ps = [{"m": 1, "px": -7 + 2 * k, "py": 0, "vx": 0, "vy": 0, "fixed": True, "radius": r}
          for k, r in enumerate(DISC_RADII)]
    return {"description": "discs of many sizes", "duration": 1.0,
            "integrator": {"type": "symplectic-euler", "dt": 0.01},
            "viewport": {"cx": 0, "cy": 0, "size": 2.5}, "particles": ps}


def read_picture(page: Any) -> np.ndarray:
    """The canvas's pixels as drawn (read back by the page, not a screenshot): (H, W, 3) floats."""
    import base64
    pic = page.evaluate("window.__fosssim.readPicture()")
    rgba = np.frombuffer(base64.b64decode(pic["data"]), dtype=np.uint8).reshape(pic["height"], pic["width"], 4)
    return rgba[:, :, :3].astype(float)


def coverage(img: np.ndarray) -> np.ndarray:
    """How much of each pixel a disc of the default colour covers, on the white background."""
    return np.clip((255.0 - img[:, :, 1]) / (255.0 - 75.0), 0, 1)


def model_coverage(shape: tuple[int, ...], cx: float, cy: float, r: float) -> np.ndarray:
    """The anti-aliased disc both paths draw: coverage clamp(r + 1/2 - d) at each pixel centre."""
    ys, xs = np.mgrid[0:shape[0], 0:shape[1]]
    return np.clip(r + 0.5 - np.hypot(xs + 0.5 - cx, ys + 0.5 - cy), 0, 1)


def check_round(img: np.ndarray, cx: float, cy: float, r: float, what: str) -> None:
    """The row and the column through the centre span the disc's whole width (a flat side
    cuts them short by its anti-aliased rim) and the disc covers the area it should."""
    got = coverage(img)
    want = model_coverage(img.shape, cx, cy, r)
    near = np.hypot(*np.meshgrid(np.arange(img.shape[1]) + 0.5 - cx, np.arange(img.shape[0]) + 0.5 - cy)) < r + 3
    row, col = int(np.floor(cy)), int(np.floor(cx))
    lo_x, hi_x = max(0, int(cx - r - 3)), int(cx + r + 4)
    lo_y, hi_y = max(0, int(cy - r - 3)), int(cy + r + 4)
    for name, a, b in (("row", got[row, lo_x:hi_x], want[row, lo_x:hi_x]),
                       ("column", got[lo_y:hi_y, col], want[lo_y:hi_y, col])):
        assert abs(a.sum() - b.sum()) < 0.15, (what, r, name, a.sum(), b.sum())
    area, model_area = got[near].sum(), want[near].sum()
    assert abs(area - model_area) < 0.02 * model_area + 0.5, (what, r, area, model_area)


def test_discs_are_round_at_every_radius_and_cpu_agrees_with_webgl(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, false)", disc_scene())
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * len(DISC_RADII)}",
                           timeout=30_000)
    pictures = {}
    for mode in ("gpu", "cpu"):
        page.evaluate(f"window.__fosssim.setRaster('{mode}')")
        page.wait_for_timeout(250)
        raster = page.evaluate("window.__fosssim.raster")
        assert raster["cpuDiscs"] is (mode == "cpu"), raster
        page.locator("#view").screenshot(path=str(shots / f"discs-{mode}.png"))
        pictures[mode] = read_picture(page)
    view = page.evaluate("window.__fosssim.view")
    assert pictures["gpu"].shape[1] == view["width"]  # one device pixel per CSS pixel
    scale = min(view["width"], view["height"]) / (2 * view["half"])
    for k, r in enumerate(DISC_RADII):
        cx, cy = page.evaluate(f"window.__fosssim.worldToScreen({-7 + 2 * k}, 0)")
        for mode, img in pictures.items():
            check_round(img, cx, cy, max(r * scale, 0.75), mode)
    # CPU and WebGL agree pixel for pixel, but for the anti-aliased rims (a level or two).
    diff = np.abs(pictures["cpu"] - pictures["gpu"]).max(axis=2)
    assert diff.max() < 48 and (diff > 8).mean() < 0.005, (diff.max(), (diff > 8).mean())
    # The PNG export draws the same round discs.
    page.evaluate("window.__fosssim.setRaster('auto')")
    with page.expect_download() as info:
        page.click("#export-png")
    png = decode_png(page, Path(info.value.path()).read_bytes()).astype(float)
    for k in (3, 4, 5):
        cx, cy = page.evaluate(f"window.__fosssim.worldToScreen({-7 + 2 * k}, 0)")
        check_round(png, cx, cy, DISC_RADII[k] * scale, "export")


def test_the_scenes_own_words_above_the_player_in_the_picker_edited_and_saved(page: Any, server_workspace: Path) -> None:
    words = "A particle drops onto a floor. The particle should reverse direction."
    page.wait_for_function(READY, timeout=30_000)
    option = page.locator("#scene-picker option[value='drop.xml']")
    assert words in option.inner_text() and option.get_attribute("title") == words
    open_scene(page, "drop.xml")
    assert page.inner_text("#scene-description") == words
    assert page.locator("#scene-description").is_visible()
    box = page.locator("textarea[data-role=description]")
    assert box.input_value() == words
    new = "A ball falls & bounces back up: the floor reverses its velocity."
    box.fill(new)
    page.wait_for_function(f"document.querySelector('#scene-description').textContent === {new!r}")
    assert page.evaluate("window.__fosssim.scene.description") == new
    page.once("dialog", lambda d: d.accept("drop-described.xml"))
    page.click("#save-as")
    page.wait_for_function("document.querySelector('#scene-name').textContent === 'drop-described.xml'", timeout=10_000)
    text = (server_workspace / "drop-described.xml").read_text()
    assert '<description text="A ball falls &amp; bounces back up: the floor reverses its velocity."' in text
    assert new in page.locator("#scene-picker option[value='drop-described.xml']").inner_text()
    # A scene without words shows none.
    open_scene(page, "pendulum.xml")
    assert not page.locator("#scene-description").is_visible()


def test_help_overlay_keys_first_visit_hints_and_the_code_panel(page: Any, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 5", timeout=30_000)
    hints = page.locator("#first-hints")
    assert hints.is_visible() and hints.locator("li").count() == 3
    page.click("#help")
    dialog = page.locator("#help-dialog")
    assert dialog.is_visible()
    text = dialog.inner_text()
    for needle in ("arrows", "pan the view", "+ and −", "zoom in and out", "one frame back", "one frame forward",
                   "Click empty space", "Shift+drag", "Fit view"):
        assert needle in text, needle
    page.screenshot(path=str(shots / "help.png"))
    page.keyboard.press("Escape")
    assert not dialog.is_visible()
    page.keyboard.press("?")
    assert dialog.is_visible()
    page.keyboard.press("?")
    assert not dialog.is_visible()
    # One frame back and forth with , and .
    page.click("#play")
    page.wait_for_timeout(200)
    k = page.evaluate("window.__fosssim.playhead")
    page.keyboard.press(",")
    page.keyboard.press(",")
    assert page.evaluate("window.__fosssim.playhead") == k - 2
    page.keyboard.press(".")
    assert page.evaluate("window.__fosssim.playhead") == k - 1
    # The hints go once dismissed, for good.
    page.click("#first-hints-ok")
    assert not hints.is_visible()
    page.reload()
    page.wait_for_function(READY, timeout=30_000)
    assert not page.locator("#first-hints").is_visible()
    # The code panel says what it does.
    page.click("#code-toggle")
    intro = page.locator("#code-intro")
    assert intro.is_visible() and "forces and integrators in Python" in intro.inner_text() and "Run" in intro.inner_text()


def test_the_help_dialog_keeps_the_keyboard_and_gives_it_back(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.focus("#help")
    page.keyboard.press("Enter")
    dialog = page.locator("#help-dialog")
    assert dialog.is_visible()
    focused = "document.activeElement && document.activeElement.id"
    inside = "document.querySelector('#help-dialog').contains(document.activeElement)"
    assert page.evaluate(focused) == "help-close"
    # Tab and Shift+Tab go round the dialog's buttons and never reach the page under it.
    seen = []
    for _ in range(5):
        page.keyboard.press("Tab")
        assert page.evaluate(inside)
        seen.append(page.evaluate(focused))
    assert seen == ["help-done", "help-close", "help-done", "help-close", "help-done"]
    for _ in range(3):
        page.keyboard.press("Shift+Tab")
        assert page.evaluate(inside)
    assert page.evaluate(focused) == "help-close"
    # Focus sent out by other means comes back in.
    page.evaluate("document.querySelector('#play').focus()")
    assert page.evaluate(inside)
    # Esc closes it and the "?" button has the focus again; so does Close.
    page.keyboard.press("Escape")
    assert not dialog.is_visible()
    assert page.evaluate(focused) == "help"
    page.click("#help")
    page.click("#help-done")
    assert not dialog.is_visible() and page.evaluate(focused) == "help"
    # Opened with the ? key from the canvas, it gives the focus back to the canvas.
    page.focus("#overlay")
    page.keyboard.press("?")
    assert dialog.is_visible()
    page.keyboard.press("Escape")
    assert page.evaluate(focused) == "overlay"


@pytest.mark.parametrize("size", [(1280, 800), (1440, 900), (800, 900)])
def test_the_top_bar_is_one_line_and_the_first_hints_cover_no_control(page: Any, shots: Path,
                                                                     size: tuple[int, int]) -> None:
    width, height = size
    page.set_viewport_size({"width": width, "height": height})
    page.wait_for_function(READY + " && window.__fosssim.frames > 5", timeout=30_000)
    page.wait_for_timeout(300)
    page.screenshot(path=str(shots / f"first-visit-{width}x{height}.png"))
    # The top bar's controls: one line from 1280 px on, two lines in an 800 px window.
    tops = page.evaluate("""() => Array.from(document.querySelectorAll('.topbar > :not([hidden]):not(.spacer)'))
        .filter((e) => e.getClientRects().length > 0).map((e) => { const r = e.getBoundingClientRect();
        return [e.id || e.className, Math.round(r.top + r.height / 2), r.right]; })""")
    mids = sorted(mid for _, mid, _ in tops)
    lines = 1 + sum(1 for a, b in zip(mids, mids[1:]) if b - a > 12)
    assert lines == (1 if width >= 1280 else 2), tops
    assert all(right <= width for _, _, right in tops), tops
    # The first-visit hints are shown, and no button, field or canvas under them.
    hints = page.locator("#first-hints")
    assert hints.is_visible()
    covered = page.evaluate("""() => {
        const box = document.querySelector('#first-hints').getBoundingClientRect();
        const controls = document.querySelectorAll('button, select, input, canvas, [role=tab], .uplot');
        return Array.from(controls).filter((e) => !document.querySelector('#first-hints').contains(e)
            && e.getClientRects().length > 0).filter((e) => { const r = e.getBoundingClientRect();
            return r.width > 0 && r.height > 0 && r.left < box.right && box.left < r.right && r.top < box.bottom && box.top < r.bottom; })
            .map((e) => e.id || e.outerHTML.slice(0, 80)); }""")
    assert covered == []
    # And the Play button is what a click on its middle reaches.
    play = page.locator("#play").bounding_box()
    hit = page.evaluate(f"document.elementFromPoint({play['x'] + play['width'] / 2}, {play['y'] + play['height'] / 2}).closest('#play') !== null")
    assert hit


def canvas_point(page: Any, x: float, y: float) -> tuple[float, float]:
    box = page.locator("#overlay").bounding_box()
    sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")
    return box["x"] + sx, box["y"] + sy


def test_a_particle_a_few_pixels_across_moves_and_new_particles_go_to_free_space(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    scene = {"description": "small", "duration": 5.0, "integrator": {"type": "symplectic-euler", "dt": 0.01},
             "viewport": {"cx": 0, "cy": 0, "size": 10},
             "particles": [{"m": 1, "px": 0, "py": 0, "vx": 0, "vy": 0, "fixed": False, "radius": 0.1},
                           {"m": 1, "px": 3, "py": 0, "vx": 0, "vy": 0, "fixed": False, "radius": 0.1}]}
    for _ in range(2):  # the second time with the canvas's size as this scene lays it out
        page.evaluate("(s) => window.__fosssim.loadScene(s, false)", scene)
        page.wait_for_function(READY + " && window.__fosssim.positions().length === 4", timeout=30_000)
        page.wait_for_timeout(200)
        # Radius 0.1 drawn 3.5 px across: 17.5 px per unit.
        scene["viewport"]["size"] = page.evaluate("window.__fosssim.view.height") / (2 * 17.5)
    scale = page.evaluate("Math.min(__fosssim.view.width, __fosssim.view.height) / (2 * __fosssim.view.half)")
    assert abs(2 * 0.1 * scale - 3.5) < 0.01
    # Pressed at its centre (and 6 px off it), dragged 50 px: it moves, its velocity stays 0.
    for dx in (0, 6):
        p0 = page.evaluate("window.__fosssim.scene.particles[0]")
        x0, y0 = canvas_point(page, p0["px"], p0["py"])
        page.mouse.move(x0 + dx, y0)
        page.mouse.down()
        page.mouse.move(x0 + dx + 50, y0 - 25, steps=6)
        page.mouse.up()
        p1 = page.evaluate("window.__fosssim.scene.particles[0]")
        assert abs(p1["px"] - (p0["px"] + 50 / scale)) < 0.01 and abs(p1["py"] - (p0["py"] + 25 / scale)) < 0.01, (p0, p1)
        assert p1["vx"] == 0 and p1["vy"] == 0, p1
        page.wait_for_function(READY)
    # Shift+drag sets its velocity instead.
    x0, y0 = canvas_point(page, p1["px"], p1["py"])
    page.keyboard.down("Shift")
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x0 + 35, y0, steps=5)
    page.mouse.up()
    page.keyboard.up("Shift")
    v = page.evaluate("window.__fosssim.scene.particles[0]")
    assert abs(v["vx"] - 35 / scale) < 0.01 and abs(v["px"] - p1["px"]) < 1e-9, v
    # "+ Add particle": each new one in free space, in view.
    for _ in range(4):
        page.click("[data-action=add-particle]")
    ps = page.evaluate("window.__fosssim.scene.particles")
    assert len(ps) == 6
    view = page.evaluate("window.__fosssim.view")
    for i, p in enumerate(ps[2:], start=2):
        sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({p['px']}, {p['py']})")
        assert 0 < sx < view["width"] and 0 < sy < view["height"], (i, p)
        for j, q in enumerate(ps[:i]):
            assert np.hypot(p["px"] - q["px"], p["py"] - q["py"]) > p["radius"] + q["radius"], (i, j, p, q)


def test_plot_ticks_are_distinct_hover_shows_values_and_a_plot_can_be_enlarged(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    cases = {
        # At rest: energy 0 and momentum 0 on a tiny range ("0 / 0", "0 / -0" before).
        "still": {"m": 1, "vx": 0, "vy": 0, "g": 0.0},
        # Heavy and fast: energies of millions ("00,000" cut before).
        "big": {"m": 3e4, "vx": 30, "vy": 0, "g": -9.81},
        # Light: energies of micro-units.
        "tiny": {"m": 1e-5, "vx": 0.3, "vy": 0.1, "g": -0.5},
    }
    for name, c in cases.items():
        scene = {"description": name, "duration": 3.0, "integrator": {"type": "symplectic-euler", "dt": 0.01},
                 "particles": [{"m": c["m"], "px": 0, "py": 0, "vx": c["vx"], "vy": c["vy"], "fixed": False, "radius": 0.2}],
                 "forces": [{"type": "simplegravity", "fx": 0, "fy": c["g"]}] if c["g"] else []}
        page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
        page.wait_for_function(READY + " && window.__fosssim.frames > 60", timeout=30_000)
        page.wait_for_timeout(500)  # a refresh of the plots
        ticks = page.evaluate("window.__fosssim.plotTicks")
        for which, labels in ticks.items():
            assert len(labels) >= 1, (name, which, labels)
            assert len(set(labels)) == len(labels), (name, which, labels)
            assert all(len(t) <= 7 for t in labels), (name, which, labels)
            assert not any(t in ("-0", "-0.0") for t in labels), (name, which, labels)
        page.screenshot(path=str(shots / f"plots-{name}.png"))
    # Not hovered, the legend gives the values at the playhead...
    page.click("#play")  # pause
    # Frames the server sent before it read the pause still arrive, and the playhead follows
    # them: wait until none came for half a second.
    page.wait_for_function("""() => { const f = window.__fosssim.frames, now = performance.now();
        const w = window.__settle ?? (window.__settle = { f, since: now });
        if (w.f !== f) { w.f = f; w.since = now; }
        return now - w.since > 500; }""", timeout=10_000)
    # The legend follows the playhead on the page's next refresh of the plots (later on a
    # loaded machine). Both are read at once, so that they are of the same moment.
    legend_and_time = """() => { const v = document.querySelector('#plot-energy .u-legend .u-value');
        return { legend: v === null ? null : v.textContent, t: window.__fosssim.t }; }"""
    legend_time = f"""() => {{ const r = ({legend_and_time})();
        return r.legend !== null && Math.abs(parseFloat(r.legend) - r.t) < 1e-3 * Math.max(1, r.t); }}"""
    try:
        page.wait_for_function(legend_time, timeout=10_000)
    except PlaywrightTimeout:  # the assertion below says what the legend showed
        pass
    shown = page.evaluate(legend_and_time)
    t_now = shown["t"]
    assert abs(float(shown["legend"]) - t_now) < 1e-3 * max(1, t_now), shown
    # ...and hovering a plot shows the values at that time.
    over = page.locator("#plot-energy .u-over")
    box = over.bounding_box()
    page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] + box["height"] * 0.5)
    values = page.locator("#plot-energy .u-legend .u-value").all_inner_texts()
    assert len(values) == 4 and all(v not in ("", "—") for v in values), values
    t_shown = float(values[0])
    assert 0 < t_shown < t_now and abs(t_shown - t_now / 2) < 0.2 * t_now, (values, t_now)  # half-way along
    # Shown larger, and back.
    page.click("#plot-momentum .plot-enlarge")
    assert page.evaluate("window.__fosssim.plotEnlarged") == "momentum"
    big = page.locator("#plot-momentum .u-over").bounding_box()
    assert big["width"] > 700 and big["height"] > 300, big
    page.screenshot(path=str(shots / "plot-enlarged.png"))
    page.keyboard.press("Escape")
    assert page.evaluate("window.__fosssim.plotEnlarged") is None
    assert page.locator("#plot-momentum .u-over").bounding_box()["width"] < 500


def test_fields_show_every_digit_and_the_builder_widens(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    values = {"px": -3.853, "py": 12.75, "vx": -0.0123, "vy": 1.5e-7, "m": 4.4e-5, "radius": 0.125}
    scene = {"description": "", "duration": 1.0, "integrator": {"type": "symplectic-euler", "dt": 0.01},
             "particles": [{**values, "fixed": False}]}
    page.evaluate("(s) => window.__fosssim.loadScene(s, false)", scene)
    page.wait_for_function(READY, timeout=30_000)

    def shown() -> dict[str, Any]:
        return page.evaluate("""() => Object.fromEntries([...document.querySelectorAll('input[data-path^="particles.0."]')]
            .filter((i) => i.type === 'text')
            .map((i) => [i.dataset.path.split('.')[2], [i.value, i.scrollWidth <= i.clientWidth, i.title]]))""")

    for key, (text, whole, title) in shown().items():
        assert float(text) == values[key], (key, text)
        assert title.endswith(text), (key, title)
        assert whole, f"{key} = {text} is cut in its field"
    # A long value: whole in the wider builder.
    field = page.locator('input[data-path="particles.0.px"]')
    field.fill("-12.3456789")
    page.click("[data-action=widen]")
    page.wait_for_timeout(200)
    assert page.locator(".side").bounding_box()["width"] >= 600
    text, whole, _ = shown()["px"]
    assert text == "-12.3456789" and whole
    page.screenshot(path=str(shots / "wide-builder.png"))
    page.click("[data-action=widen]")
    assert page.locator(".side").bounding_box()["width"] < 500


def test_a_large_scene_shows_its_upload_and_a_stopped_run_plays_again_after_an_edit(page: Any) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 0", timeout=30_000)
    set_speed(page, 5)
    # 30,000 particles: about 2.5 MB of JSON.
    n = 30_000
    page.evaluate("""() => { window.__uploadSeen = [];
        new MutationObserver(() => { const u = document.querySelector('#upload');
          if (!u.hidden) window.__uploadSeen.push(document.querySelector('#upload-text').textContent); })
          .observe(document.querySelector('#upload'), { attributes: true, childList: true, subtree: true }); }""")
    page.evaluate(f"""() => {{ const ps = [];
        for (let i = 0; i < {n}; i++) ps.push({{ m: 1, px: i % 300, py: Math.floor(i / 300), vx: 0, vy: 0, fixed: true, radius: 0.3 }});
        window.__fosssim.loadScene({{ description: 'big', duration: 0.5, integrator: {{ type: 'symplectic-euler', dt: 0.01 }}, particles: ps }}, false); }}""")
    # A new scene starts at 1x.
    assert page.inner_text("#speed-label") == "1×"
    page.wait_for_function(READY + f" && window.__fosssim.positions().length === {2 * n}", timeout=60_000)
    seen = page.evaluate("window.__uploadSeen")
    assert any("the scene (30,000 particles" in s for s in seen), seen  # sending it, then building it
    assert page.locator("#upload").is_hidden()
    # A run that blows up stops with a message...
    blow = {"description": "", "duration": 10.0, "integrator": {"type": "explicit-euler", "dt": 0.1},
            "particles": [{"m": 1, "px": 0, "py": 0, "vx": 0, "vy": 0, "fixed": True, "radius": 0.1},
                          {"m": 1, "px": 1, "py": 0, "vx": 0, "vy": 0, "fixed": False, "radius": 0.1}],
            "edges": [{"i": 0, "j": 1, "radius": 0.02}],
            "forces": [{"type": "springforce", "edge": 0, "k": 1e8, "l0": 0.5, "b": 0}]}
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", blow)
    page.wait_for_function("!window.__fosssim.playing && !document.querySelector('#problems').hidden", timeout=30_000)
    assert "NaN" in page.inner_text("#problems") or "infinite" in page.inner_text("#problems")
    # ...and a valid edit plays again, as the builder promises.
    page.locator('input[data-path="forces.0.k"]').fill("10")
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.step > 3", timeout=30_000)
    page.wait_for_timeout(300)
    assert page.locator("#problems").is_hidden(), page.inner_text("#problems")


def test_when_the_server_is_gone_the_player_says_so(page: Any, server_process: Server, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.playing", timeout=30_000)
    assert page.locator("#offline").is_hidden()
    server_process.stop()
    page.wait_for_selector("#offline", state="visible", timeout=15_000)
    assert "not answering" in page.inner_text("#offline")
    assert page.locator("#play").is_disabled() and page.locator("#step").is_disabled()
    assert page.evaluate("window.__fosssim.playing") is False
    assert "not answering" in page.inner_text("#canvas-hint")  # the stale hint is gone
    assert page.evaluate("getComputedStyle(document.querySelector('#stage')).opacity") == "0.45"
    page.screenshot(path=str(shots / "server-gone.png"))


def test_errors_are_tied_to_their_inputs_and_the_canvas_works_from_the_keyboard(page: Any) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 0", timeout=30_000)
    field = page.locator('input[data-path="particles.0.m"]')
    field.fill("-2")
    described = field.get_attribute("aria-describedby")
    assert described and page.inner_text(f"#{described}") == "must be greater than 0, got -2"
    assert field.get_attribute("aria-invalid") == "true"
    field.fill("1")
    assert page.inner_text(f"#{described}") == ""
    # The canvas from the keyboard: focus it, select a particle, move it, give it a velocity.
    page.focus("#overlay")
    page.keyboard.press("n")
    page.keyboard.press("n")  # particle 1
    assert "Particle 1 selected" in page.inner_text("#canvas-hint")
    before = page.evaluate("window.__fosssim.scene.particles[1]")
    view0 = page.evaluate("window.__fosssim.view")
    scale = min(view0["width"], view0["height"]) / (2 * view0["half"])
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    page.keyboard.press("Shift+ArrowUp")
    after = page.evaluate("window.__fosssim.scene.particles[1]")
    assert abs(after["px"] - (before["px"] + 20 / scale)) < 0.01 and after["py"] == before["py"], (before, after)
    assert abs(after["vy"] - (before["vy"] + 10 / scale)) < 0.01, (before, after)
    assert page.evaluate("window.__fosssim.view") == view0  # the arrows moved the particle, not the view
    page.keyboard.press("Escape")
    page.keyboard.press("ArrowRight")
    assert page.evaluate("window.__fosssim.view")["cx"] > view0["cx"]  # now they pan


def test_at_800_px_the_canvas_and_the_form_are_usable_together(page: Any, shots: Path) -> None:
    page.set_viewport_size({"width": 800, "height": 900})
    page.wait_for_function(READY + " && window.__fosssim.frames > 0", timeout=30_000)
    field = page.locator('input[data-path="particles.1.px"]')
    field.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
    inside = """(sel) => { const r = document.querySelector(sel).getBoundingClientRect();
        return [r.top >= 0 && r.bottom <= innerHeight && r.left >= 0 && r.right <= innerWidth, r.width, r.height]; }"""
    stage = page.evaluate(inside, "#stage")
    form = page.evaluate(inside, 'input[data-path="particles.1.px"]')
    play = page.evaluate(inside, "#play")
    assert stage[0] and stage[1] >= 700 and stage[2] >= 220, stage
    assert form[0] and play[0], (form, play)
    page.screenshot(path=str(shots / "at-800.png"))
    # Typing there changes what the canvas shows at once.
    field.fill("2")
    page.wait_for_function("window.__fosssim.scene.particles[1].px === 2")
    assert page.evaluate(inside, "#stage")[0]
