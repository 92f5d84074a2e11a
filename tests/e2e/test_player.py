"""The player in the browser: keyboard, speed, reset, plots following the playhead, reconnection
without losing the edited scene, and the autosave in localStorage."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fosssim.demos import load_demo

READY = "window.__fosssim && window.__fosssim.ready"


def state(page: Any) -> dict[str, Any]:
    return page.evaluate("({step: __fosssim.step, playing: __fosssim.playing, frames: __fosssim.frames,"
                         " view: __fosssim.view})")


def test_keyboard_play_pause_step_reset_pan_zoom(page: Any, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.playing", timeout=30_000)
    page.keyboard.press(" ")
    page.wait_for_timeout(300)
    s = state(page)
    assert s["playing"] is False
    page.keyboard.press("s")
    page.wait_for_function(f"window.__fosssim.step === {s['step'] + 1}")
    page.keyboard.press("r")
    page.wait_for_function("window.__fosssim.step === 0 && window.__fosssim.frames === 1")
    v = state(page)["view"]
    page.keyboard.press("+")
    zoomed = state(page)["view"]
    assert abs(zoomed["half"] - v["half"] / 1.25) < 1e-9
    page.keyboard.press("-")
    assert abs(state(page)["view"]["half"] - v["half"]) < 1e-9
    page.keyboard.press("ArrowRight")
    panned = state(page)["view"]
    assert panned["cx"] > v["cx"] and panned["cy"] == v["cy"]
    page.keyboard.press("ArrowUp")
    assert state(page)["view"]["cy"] > v["cy"]
    page.click("#fit")
    fitted = state(page)["view"]
    vp = load_demo("spring").viewport
    assert vp is not None
    assert (fitted["cx"], fitted["cy"], fitted["half"]) == (vp.cx, vp.cy, vp.size)  # the demo's
    # Typing in a field is not a shortcut.
    page.locator('input[data-path="duration"]').press("s")
    page.wait_for_timeout(200)
    assert state(page)["step"] == 0
    page.screenshot(path=str(shots / "after-keys.png"))


def test_speed_steps_per_frame_and_rate(page: Any) -> None:
    page.wait_for_function(READY + " && window.__fosssim.playing", timeout=30_000)
    page.click("#play")  # pause
    page.keyboard.press("r")
    page.wait_for_function("window.__fosssim.step === 0")
    # 10x: ten steps per frame sent.
    page.evaluate("""() => { const s = document.querySelector('#speed');
        s.value = '6'; s.dispatchEvent(new Event('input', {bubbles: true})); }""")
    assert page.inner_text("#speed-label") == "10×"
    page.click("#play")
    page.wait_for_function("window.__fosssim.frames > 10", timeout=20_000)
    page.click("#play")
    page.wait_for_timeout(300)  # frames sent before the pause arrived
    step, frames, shown = page.evaluate("[__fosssim.step, __fosssim.frames, __fosssim.playhead]")
    assert shown == frames - 1 and step == 10 * shown, (step, frames, shown)
    # 0.1x: one step per frame, 6 frames a second.
    page.evaluate("""() => { const s = document.querySelector('#speed');
        s.value = '0'; s.dispatchEvent(new Event('input', {bubbles: true})); }""")
    assert page.inner_text("#speed-label") == "0.1×"
    page.keyboard.press("r")
    page.wait_for_function("window.__fosssim.step === 0")
    page.click("#play")
    page.wait_for_timeout(2000)
    page.click("#play")
    step = page.evaluate("__fosssim.step")
    assert 5 <= step <= 16, step  # about 6 frames per second for 2 s


def test_plots_follow_the_playhead(page: Any, shots: Path) -> None:
    page.wait_for_function(READY + " && window.__fosssim.frames > 60", timeout=30_000)
    assert page.locator(".uplot").count() == 2
    assert page.locator(".uplot .u-title").all_inner_texts() == ["Energy", "Linear momentum"]
    legend = page.locator("#plot-energy .u-legend").inner_text()
    for name in ("kinetic", "potential", "total"):
        assert name in legend
    page.click("#play")
    page.evaluate("""() => { const t = document.querySelector('#timeline');
        t.value = '20'; t.dispatchEvent(new Event('input', {bubbles: true})); }""")
    page.wait_for_timeout(300)
    page.locator("#plots").screenshot(path=str(shots / "plots-at-frame-20.png"))
    assert abs(page.evaluate("__fosssim.t") - 0.2) < 1e-9  # frame 20 of dt = 0.01
    # The playhead line of each chart stands at t = 0.2 on its time axis (0 to the last frame's t).
    lines = page.evaluate("""() => Array.from(document.querySelectorAll('.uplot .u-over')).map((over) => {
        const line = over.querySelector('.playhead');
        return [line.hidden, new DOMMatrix(getComputedStyle(line).transform).m41, over.clientWidth]; })""")
    t_last = page.evaluate("__fosssim.frames - 1") * 0.01
    assert len(lines) == 2
    for hidden, x, width in lines:
        assert not hidden and abs(x - width * 0.2 / t_last) < 1.5, (x, width, t_last)


def test_reconnect_keeps_the_edited_scene_and_autosave_restores_it(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.wait_for_function("window.__fosssim.playing")
    page.click("#play")  # pause, so that the reloaded scene waits at step 0
    page.locator('input[data-path="particles.0.px"]').fill("-3")
    page.wait_for_function(READY + " && window.__fosssim.positions()[0] === -3", timeout=20_000)
    received = page.evaluate("window.__fosssim.framesReceived")
    page.evaluate("window.__fosssim.dropConnection()")
    page.wait_for_function("!window.__fosssim.connected")
    page.wait_for_function("window.__fosssim.connected", timeout=20_000)
    # The new session got the edited scene: frames of it arrive again.
    page.wait_for_function(READY + f" && window.__fosssim.framesReceived > {received} && window.__fosssim.step === 0",
                           timeout=20_000)
    assert page.evaluate("window.__fosssim.positions()[0]") == -3
    page.click("#play")
    page.wait_for_function("window.__fosssim.frames > 10", timeout=20_000)
    assert page.inner_text("#connection") == "connected"
    saved = page.evaluate("JSON.parse(localStorage.getItem('fosssim.autosave'))")
    assert saved["scene"]["particles"][0]["px"] == -3
    page.reload()
    page.wait_for_selector("#restore:not([hidden])")
    assert "spring" in page.inner_text("#restore-text")
    # Opening the gallery's first scene is not an edit: the autosave still holds the edited one.
    page.wait_for_function(READY, timeout=20_000)
    assert page.evaluate("JSON.parse(localStorage.getItem('fosssim.autosave')).scene.particles[0].px") == -3
    page.reload()
    page.wait_for_selector("#restore:not([hidden])")
    page.screenshot(path=str(shots / "restore-offer.png"))
    page.click("#restore-yes")
    page.wait_for_function(READY + " && window.__fosssim.scene.particles[0].px === -3 && window.__fosssim.positions()[0] === -3", timeout=20_000)





def test_scene_colours_capsules_halfplanes_and_paths(page: Any, shots: Path) -> None:
    import numpy as np

    from e2e.harness import decode_png

    scene = {
        "description": "drawing check", "duration": 1.0, "integrator": {"type": "symplectic-euler", "dt": 0.01},
        "viewport": {"cx": 0, "cy": 0, "size": 5}, "backgroundcolor": {"r": 0.9, "g": 0.9, "b": 0.8},
        "particles": [
            {"m": 1, "px": -3, "py": 0, "vx": 0, "vy": 0, "fixed": True, "radius": 1},
            {"m": 1, "px": 3, "py": 0, "vx": 0, "vy": 0, "fixed": True, "radius": 0.5},
            {"m": 1, "px": 0, "py": 3, "vx": 1, "vy": 0, "fixed": False, "radius": 0.2},
        ],
        "edges": [{"i": 0, "j": 1, "radius": 0.3}],
        "halfplanes": [{"px": 0, "py": -3, "nx": 0, "ny": 1}],
        "particlecolors": [{"i": 0, "r": 1, "g": 0, "b": 0}],
        "edgecolors": [{"i": 0, "r": 0, "g": 0, "b": 1}],
        "particlepaths": [{"i": 2, "duration": 1.0, "r": 0, "g": 0.6, "b": 0}],
    }
    page.wait_for_function("window.__fosssim && window.__fosssim.ready", timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
    page.wait_for_function("window.__fosssim.ready && window.__fosssim.step >= 100", timeout=30_000)
    page.wait_for_timeout(300)
    assert page.evaluate("window.__fosssim.view.half") == 5  # the scene's viewport

    def at(x: float, y: float) -> list[float]:
        return page.evaluate(f"window.__fosssim.worldToScreen({x}, {y})")

    points = {
        "particle 0 (red)": at(-3, 0), "particle 1 (default)": at(3, 0), "edge (blue capsule)": at(0, 0.2),
        "beside the edge": at(0, 0.45), "inside the halfplane": at(0, -4), "background": at(0, 2),
        "halfplane line": at(0, -3.01),
    }
    px, py = at(0.5, 3)  # the path is a 1-pixel line strip: look one pixel either side
    points.update({f"path {dy}": [px, py + dy] for dy in (-1, 0, 1)})
    png = page.locator("#view").screenshot(path=str(shots / "drawing-check.png"))
    image = decode_png(page, png)
    rgb = {name: image[int(round(y)), int(round(x))].astype(float) for name, (x, y) in points.items()}
    bg = np.array([0.9, 0.9, 0.8]) * 255

    def near(name: str, want: Any, tol: float = 14) -> None:
        assert np.abs(rgb[name] - np.asarray(want, dtype=float)).max() < tol, (name, rgb[name], want)

    near("particle 0 (red)", [255, 0, 0])
    near("particle 1 (default)", np.array([0.651, 0.294, 0.0]) * 255)
    near("edge (blue capsule)", [0, 0, 255])
    near("beside the edge", bg)
    near("background", bg)
    near("inside the halfplane", bg * (1 - 0.18))  # the solid side, shaded in its colour
    near("halfplane line", [0, 0, 0], tol=40)
    green = np.array([0, 153, 0])
    assert min(np.abs(rgb[f"path {dy}"] - green).max() for dy in (-1, 0, 1)) < 60, [rgb[f"path {dy}"] for dy in (-1, 0, 1)]


def test_narrow_windows_keep_the_player_usable(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    for w, h in ((1024, 768), (800, 600), (500, 800)):
        page.set_viewport_size({"width": w, "height": h})
        page.wait_for_timeout(400)
        page.screenshot(path=str(shots / f"narrow-{w}x{h}.png"), full_page=True)
        stage, timeline, plots, side = page.evaluate("""() => ['#stage', '#timeline', '#plots', '.side']
            .map((s) => { const r = document.querySelector(s).getBoundingClientRect(); return [r.width, r.height]; })""")
        assert stage[0] >= min(600, 0.9 * w) and stage[1] >= 200, (w, h, stage)
        assert timeline[0] >= 200, (w, h, timeline)
        assert plots[0] >= stage[0] - 4, (w, h, plots)
        assert side[0] >= 300 and side[1] >= 300, (w, h, side)
        # The canvas's drawing buffer follows its size on screen.
        assert page.evaluate("document.querySelector('#view').width === document.querySelector('#stage').clientWidth")
    # Still playing and drawing at the end.
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.frames > 30", timeout=10_000)


def test_play_at_the_end_of_a_run_plays_it_again(page: Any) -> None:
    from fosssim.io.json import scene_to_dict

    scene = scene_to_dict(load_demo("spring"))
    scene["duration"] = 0.5  # 50 steps
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("(s) => window.__fosssim.loadScene(s, true)", scene)
    page.wait_for_function("window.__fosssim.ready && window.__fosssim.step === 50 && !window.__fosssim.playing",
                           timeout=30_000)
    page.click("#play")
    # Replayed from the first frame, without asking the server for anything...
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.playhead < 10", timeout=5_000)
    page.wait_for_function("window.__fosssim.playhead >= 25", timeout=5_000)
    # ...up to the end, where it stops again.
    page.wait_for_function("window.__fosssim.step === 50 && !window.__fosssim.playing", timeout=10_000)
    assert page.evaluate("window.__fosssim.frames") == 51
