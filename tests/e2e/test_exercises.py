"""Exercises in the browser, on a real ``fosssim serve``: a new user picks the first exercise,
reads its instructions (maths typeset), Checks the stub and sees it fail at its line, types a
right solution, Checks again and sees it pass (a tick in the picker, kept across a reload);
then runs a wrong solution on the projectiles scene: the reference is drawn as a ghost where
the user's particles are not, the distance plot is there, and the first frame over tolerance
is marked on the timeline, a click on the mark moving the playhead there."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png

READY = "window.__fosssim && window.__fosssim.ready"
EX = "window.__fosssim.exercises"
SLOW = 90_000  # ms: the sandbox's workers start from a cold disk; a check runs three scenes

FIRST = "t1-explicit-euler"

SOLUTION = '''import numpy as np

import fosssim
from fosssim import Param


@fosssim.register_force
class SimpleGravity(fosssim.InstanceForce):
    """A uniform acceleration g = (fx, fy) on every particle."""

    xml_name = "simplegravity"
    order = 1
    params = (Param("fx", doc="acceleration, x"), Param("fy", doc="acceleration, y"))

    def energy(self, x, v, p):
        m = self.system.m[0::2]
        return -float(np.sum(m * (p["fx"] * x[:, 0] + p["fy"] * x[:, 1])))

    def gradient(self, x, v, p):
        m = self.system.m[0::2]
        return -FACTOR * m[:, None] * np.array([p["fx"], p["fy"]])


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + dt * v, v + dt * F / system.m


FACTOR = {factor}
'''
RIGHT = SOLUTION.format(factor="1.0")
WRONG = SOLUTION.format(factor="2.0")  # gravity twice as strong


def state(page: Any) -> dict[str, Any]:
    return page.evaluate(EX)


def type_code(page: Any, source: str) -> None:
    page.click("#code-editor .cm-content")
    page.keyboard.press("Control+A")
    page.keyboard.insert_text(source)


def check(page: Any) -> None:
    """Press Check: while the check runs the button is disabled and says so."""
    # The button's busy state is recorded as it changes: a check that fails at once can be
    # answered before a read after the click would run.
    page.evaluate("""() => { const b = document.querySelector('#exercise-check');
        window.__busy = null;
        new MutationObserver((_, obs) => {
            if (!b.disabled) return;
            window.__busy = { disabled: b.disabled, text: b.textContent,
                              checking: window.__fosssim.exercises.checking };
            obs.disconnect();
        }).observe(b, { attributes: true, childList: true, subtree: true, characterData: true }); }""")
    page.click("#exercise-check")
    page.wait_for_function("window.__busy !== null", timeout=10_000)
    busy = page.evaluate("window.__busy")
    assert busy["disabled"] and busy["checking"] and "Checking" in busy["text"], busy
    page.wait_for_function(f"!{EX}.checking", timeout=SLOW)
    assert not page.eval_on_selector("#exercise-check", "b => b.disabled")


def pixel(page: Any, x: float, y: float) -> np.ndarray:
    """The RGB of the stage's picture at CSS point (x, y) of the canvas (a 3x3 mean)."""
    box = page.eval_on_selector("#stage", "e => { const r = e.getBoundingClientRect(); return [r.x, r.y]; }")
    png = page.screenshot(clip={"x": box[0] + x - 1, "y": box[1] + y - 1, "width": 3, "height": 3})
    return decode_png(page, png).reshape(-1, 3).mean(axis=0)


def test_a_new_user_solves_the_first_exercise(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=SLOW)
    if page.is_visible("#first-hints-ok"):  # a first visit's hints lie over the player
        page.click("#first-hints-ok")
    listed = page.evaluate("async () => (await (await fetch('api/exercises')).json()).exercises")
    assert listed[0]["name"] == FIRST, [e["name"] for e in listed]
    # The picker lists every exercise by theme; none is ticked yet.
    options = page.eval_on_selector_all("#exercise-picker optgroup option", "os => os.map(o => [o.value, o.dataset.passed, o.textContent])")
    assert [o[0] for o in options] == [e["name"] for e in listed]
    assert all(o[1] == "false" for o in options)

    page.select_option("#exercise-picker", FIRST)
    page.wait_for_function(f"{EX}.exercise === '{FIRST}' && {EX}.scene === '01-free-flight.xml'")
    # Instructions beside the editor, the maths typeset by KaTeX; the stub in the editor.
    page.wait_for_selector("#exercise-panel #exercise-instructions .katex", state="visible")
    assert "Explicit Euler" in page.inner_text("#exercise-title")
    stub = page.evaluate("async () => (await (await fetch('api/exercises/t1-explicit-euler')).json()).stub")
    assert page.evaluate("window.__fosssim.code.text") == stub
    assert page.is_visible("#code-editor")
    page.screenshot(path=str(shots / "instructions.png"))

    # The stub fails: a table of failed scenes, and the code's error at its line.
    check(page)
    assert "Not yet" in page.inner_text("#exercise-status")
    results = page.eval_on_selector_all(".exercise-table tbody tr", "rs => rs.map(r => r.className)")
    assert results == ["fail", "fail", "fail"]
    error = page.locator(".exercise-note .problem-message").first
    assert "NotImplementedError" in error.inner_text()
    line = int(error.get_attribute("data-line"))
    assert "raise NotImplementedError" in stub.splitlines()[line - 1]
    page.click("#code-editor .cm-content")
    page.keyboard.press("Control+Home")
    error.click()
    page.wait_for_function(f"window.__fosssim.code.state.cursorLine === {line}")
    page.screenshot(path=str(shots / "stub-failed.png"))

    # A right solution passes, and the picker ticks it.
    type_code(page, RIGHT)
    check(page)
    assert "Passed" in page.inner_text("#exercise-status")
    assert page.eval_on_selector_all(".exercise-table tbody tr", "rs => rs.map(r => r.className)") == ["pass"] * 3
    ticked = page.eval_on_selector(f"#exercise-picker option[value='{FIRST}']", "o => [o.dataset.passed, o.textContent]")
    assert ticked[0] == "true" and ticked[1].startswith("✓")
    assert state(page)["passed"] == [FIRST]
    page.screenshot(path=str(shots / "passed.png"))

    # A wrong solution, run on the projectiles: the ghost shows where the reference goes.
    page.select_option("#exercise-scene", label="02-projectiles.xml")
    page.wait_for_function(f"{EX}.scene === '02-projectiles.xml' && {READY}")
    type_code(page, WRONG)
    page.keyboard.press("Control+Enter")
    page.wait_for_function("window.__fosssim.code.state.running !== null", timeout=SLOW)
    page.wait_for_function(f"{READY} && {EX}.ghostDrawn", timeout=SLOW)
    page.click("#play")
    page.wait_for_function("window.__fosssim.frames >= 151 && !window.__fosssim.playing", timeout=SLOW)
    page.wait_for_function(f"{EX}.errors.length === 151")  # compared a few times a second
    s = state(page)
    # Twice the gravity: the distance grows with t^2, far past the tolerance at the end.
    assert s["errors"][0] < s["tolerance"] and s["errors"][-1] > 1.0
    first = s["markedFrame"]
    assert first > 0 and s["errors"][first] > s["tolerance"] >= s["errors"][first - 1]
    assert page.is_visible("#plot-error canvas")

    # The ghost: particle 0 of the reference at the shown step, drawn translucent blue.
    step = page.evaluate("window.__fosssim.step")
    ref = page.evaluate("async () => (await (await fetch('api/exercises/t1-explicit-euler/reference/02-projectiles.xml')).json())")
    n = ref["n"]
    rx, ry = ref["positions"][2 * n * step], ref["positions"][2 * n * step + 1]
    sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({rx}, {ry})")
    view = page.evaluate("window.__fosssim.view")
    assert 0 < sx < view["width"] and 0 < sy < view["height"]
    # Zoom in on it (the wheel keeps the point under the pointer) until its disc is large.
    radius = page.evaluate("window.__fosssim.scene.particles[0].radius")
    box = page.eval_on_selector("#stage", "e => { const r = e.getBoundingClientRect(); return [r.x, r.y]; }")
    for _ in range(60):
        view = page.evaluate("window.__fosssim.view")
        if radius * min(view["width"], view["height"]) / (2 * view["half"]) > 5:
            break
        page.mouse.move(box[0] + sx, box[1] + sy)
        page.mouse.wheel(0, -200)
        page.wait_for_timeout(30)
        sx, sy = page.evaluate(f"window.__fosssim.worldToScreen({rx}, {ry})")
    page.wait_for_timeout(200)
    page.screenshot(path=str(shots / "ghost.png"))
    # Drawn by WebGL, and by the CPU when it draws the whole picture (big scenes, no GPU).
    for mode, on_cpu in (("gpu", False), ("cpu", True)):
        page.evaluate(f"window.__fosssim.setRaster('{mode}')")
        page.wait_for_timeout(200)
        assert page.evaluate("window.__fosssim.raster.cpuCanvas") is on_cpu
        on = pixel(page, sx, sy)
        assert on[2] > on[0] + 40 and on[2] > on[1], (mode, on)  # blue over the white background
        page.uncheck("#exercise-ghost")
        page.wait_for_function(f"!{EX}.ghost")
        page.wait_for_timeout(200)
        off = pixel(page, sx, sy)
        assert off.min() > 230, (mode, off)  # the background alone: nothing of the user's run there
        page.check("#exercise-ghost")
    page.evaluate("window.__fosssim.setRaster('auto')")

    # The first frame over tolerance is marked on the timeline; a click goes there.
    assert page.is_visible("#exercise-mark")
    page.click("#exercise-mark")
    page.wait_for_function(f"window.__fosssim.playhead === {first}")
    assert page.evaluate("window.__fosssim.playing") is False

    # Progress and the exercise's code stay across a reload.
    page.reload()
    page.wait_for_function(f"{READY} && {EX}.exercise === '{FIRST}'", timeout=SLOW)
    assert state(page)["passed"] == [FIRST]
    assert page.evaluate("window.__fosssim.code.text") == WRONG

    # Reset to stub asks first: declined, the code stays; accepted, the stub is back.
    page.once("dialog", lambda d: d.dismiss())
    page.click("#exercise-reset")
    assert page.evaluate("window.__fosssim.code.text") == WRONG
    page.once("dialog", lambda d: d.accept())
    page.click("#exercise-reset")
    assert page.evaluate("window.__fosssim.code.text") == stub
    page.wait_for_function(  # kept, as an edit is
        "JSON.parse(localStorage.getItem('fosssim.exercise.t1-explicit-euler.code')).source === "
        "window.__fosssim.code.text")

    # Leaving the exercise brings back the free code (a new user's: the editor's example).
    free = page.evaluate("async () => (await (await fetch('api/info')).json()).code_stub")
    page.select_option("#exercise-picker", "*leave")
    page.wait_for_function(f"{EX}.exercise === null")
    assert page.evaluate("window.__fosssim.code.text") == free
    assert page.is_hidden("#exercise-panel") and page.is_hidden("#plot-error")
    assert not page.evaluate(f"{EX}.ghost")
