"""The code editor in the browser, on a real ``fosssim serve``: the user's own spring force in
Python, run in the session's sandbox. A syntax error and an error at run time are marked at
their lines (the traceback cut to the user's frames); a wrong spring makes the two-particle
spring move differently from the built-in one and a right one makes it move exactly as the
built-in does; Check derivatives finds a planted gradient error; the code survives a reload
and a dropped connection; with a workspace a .py file is saved, autosaved, listed and opened."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fosssim.io.json import scene_from_dict
from fosssim.simulation import Simulation

READY = "window.__fosssim && window.__fosssim.ready"
CODE = "window.__fosssim.code"
SLOW = 60_000  # ms: a sandboxed worker starts from a cold disk in the first test

# A spring over all its instances; FACTOR scales its gradient (2.0: a planted error that
# the energy does not share). The module also brings a force type of its own, "wind".
SPRING = '''import numpy as np
import fosssim

FACTOR = {factor}


@fosssim.register_force
class MySpring(fosssim.Force):
    """My spring: U = k/2 (l - l0)^2 along an edge."""

    xml_name = "springforce"
    order = 0
    params = (
        fosssim.Param("edge", "edge", doc="the edge"),
        fosssim.Param("k", rule="nonnegative", doc="stiffness"),
        fosssim.Param("l0", rule="nonnegative", doc="rest length"),
        fosssim.Param("b", default=0.0, rule="nonnegative", doc="damping (ignored)"),
    )
    has_hess_x = False

    def __init__(self, instances, system):
        super().__init__(instances, system)
        edge = self.column(instances, "edge", np.int64)
        self.i = system.edges[edge, 0]
        self.j = system.edges[edge, 1]
        self.k = self.column(instances, "k")
        self.l0 = self.column(instances, "l0")

    def energy(self, x, v):
        d = x.reshape(-1, 2)[self.j] - x.reshape(-1, 2)[self.i]
        l = np.sqrt((d * d).sum(axis=1))
        return float(np.sum(0.5 * self.k * (l - self.l0) ** 2))

    def add_gradient(self, x, v, grad):
        d = x.reshape(-1, 2)[self.j] - x.reshape(-1, 2)[self.i]
        l = np.sqrt((d * d).sum(axis=1))
        g = (FACTOR * self.k * (l - self.l0) / l)[:, None] * d
        for c in (0, 1):
            np.add.at(grad, 2 * self.j + c, g[:, c])
            np.add.at(grad, 2 * self.i + c, -g[:, c])


@fosssim.register_force
class Wind(fosssim.Force):
    """A push to the right on every particle."""

    xml_name = "wind"
    params = (fosssim.Param("strength", rule="nonnegative", doc="the push"),)
    has_hess_x = False

    def __init__(self, instances, system):
        super().__init__(instances, system)
        self.s = self.column(instances, "strength")

    def energy(self, x, v):
        return float(-self.s.sum() * x[0::2].sum())

    def add_gradient(self, x, v, grad):
        grad[0::2] -= self.s.sum()
'''
WRONG = SPRING.format(factor="2.0")
RIGHT = SPRING.format(factor="1.0")

# __init__'s line lacks its colon.
BROKEN = RIGHT.replace("    def __init__(self, instances, system):", "    def __init__(self, instances, system)")
BROKEN_LINE = BROKEN.split("\n").index("    def __init__(self, instances, system)") + 1

# add_gradient calls a helper of the module that raises: two frames of the user's code.
RAISING = RIGHT.replace("FACTOR = 1.0\n", '''FACTOR = 1.0


def check_length(l):
    raise ValueError(f"planted failure at length {l[0]:.3f}")
''').replace("        g = (FACTOR", "        check_length(l)\n        g = (FACTOR")
RAISE_LINE = RAISING.split("\n").index('    raise ValueError(f"planted failure at length {l[0]:.3f}")') + 1
CALL_LINE = RAISING.split("\n").index("        check_length(l)") + 1

LIB = '''"""A module already in the workspace."""
import fosssim
'''


@pytest.fixture
def server_workspace(tmp_path: Path) -> Path:
    d = tmp_path / "workspace"
    d.mkdir()
    (d / "lib.py").write_text(LIB, encoding="utf-8")
    return d


def state(page: Any) -> dict[str, Any]:
    return page.evaluate(CODE + ".state")


def open_editor(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    if page.get_attribute("#code-toggle", "aria-expanded") != "true":
        page.click("#code-toggle")
    page.wait_for_selector("#code-editor .cm-content", state="visible")


def type_code(page: Any, source: str) -> None:
    """Replace the editor's text as typing would (one input event, so no auto-indent on it)."""
    page.click("#code-editor .cm-content")
    page.keyboard.press("Control+A")
    page.keyboard.insert_text(source)
    assert page.evaluate(CODE + ".text") == source


def wait_status(page: Any, text: str) -> str:
    page.wait_for_function(f"{CODE}.state.status.includes({text!r})", timeout=SLOW)
    return state(page)["status"]


def run_until_loaded(page: Any, source: str) -> None:
    """Run ``source`` (the Run button) and wait until the server runs it and the scene restarted."""
    page.click("#code-run")
    page.wait_for_function(f"{CODE}.state.running === {source!r}", timeout=SLOW)
    page.wait_for_function(READY + " && window.__fosssim.step !== null && window.__fosssim.step < 30",
                           timeout=SLOW)


def simulated_positions(scene: dict[str, Any], step: int) -> np.ndarray:
    sim = Simulation(scene_from_dict(scene))
    for _ in range(step):
        sim.step()
    return sim.x.copy()


def played(page: Any, frames: int = 80) -> tuple[int, np.ndarray]:
    """Play until ``frames`` frames arrived, pause; the shown step and its positions."""
    if not page.evaluate("window.__fosssim.playing"):
        page.click("#play")
    page.wait_for_function(f"window.__fosssim.frames > {frames}", timeout=SLOW)
    page.click("#play")
    page.wait_for_function("!window.__fosssim.playing")
    page.wait_for_timeout(300)
    step, xy = page.evaluate("[window.__fosssim.step, window.__fosssim.positions()]")
    return int(step), np.array(xy)


def test_errors_marked_then_a_wrong_and_a_right_spring(page: Any, shots: Path) -> None:
    open_editor(page)
    page.wait_for_function("window.__fosssim.playing && window.__fosssim.frames > 5", timeout=30_000)
    scene = page.evaluate("window.__fosssim.scene")
    assert [f["type"] for f in scene["forces"]] == ["springforce"] and len(scene["particles"]) == 2
    # It starts from the server's example module.
    assert page.evaluate(CODE + ".text").strip()

    # A syntax error: marked at its line and column; the scene goes on with the built-ins.
    before = page.evaluate("window.__fosssim.framesReceived")
    type_code(page, BROKEN)
    page.click("#code-run")
    status = wait_status(page, "SyntaxError")
    assert f"line {BROKEN_LINE}" in status
    marked = state(page)["marked"]
    assert [m["line"] for m in marked] == [BROKEN_LINE], marked
    assert page.locator(".cm-lint-marker-error").count() == 1          # gutter marker
    assert page.locator(".cm-lintRange-error").count() == 1            # underline
    assert page.locator(".cm-error-line").count() == 1
    assert "SyntaxError" in page.inner_text("#code-problems")
    page.screenshot(path=str(shots / "syntax-error.png"))
    page.wait_for_function(f"window.__fosssim.framesReceived > {before + 20}", timeout=20_000)
    assert page.evaluate(CODE + ".state.running") is None

    # An error at run time: the code loads, the first step fails inside add_gradient's
    # helper; the frames so far stay, the run pauses, the traceback has the user's two frames.
    type_code(page, RAISING)
    page.click("#code-run")
    status = wait_status(page, "planted failure")
    assert "ValueError" in status and f"line {RAISE_LINE}" in status
    page.wait_for_function("!window.__fosssim.playing", timeout=20_000)
    assert page.evaluate("window.__fosssim.frames") >= 1
    assert [m["line"] for m in state(page)["marked"]] == [RAISE_LINE]
    entries = page.locator("#code-problems .traceback li")
    assert entries.count() == 2, page.inner_text("#code-problems")
    assert "in add_gradient" in entries.nth(0).inner_text() and "check_length(l)" in entries.nth(0).inner_text()
    assert "in check_length" in entries.nth(1).inner_text()
    assert "fosssim" not in page.inner_text("#code-problems .traceback")  # cut to the user's frames
    entries.nth(0).locator("button").click()
    assert state(page)["cursorLine"] == CALL_LINE
    page.screenshot(path=str(shots / "runtime-error.png"))

    # A wrong spring (twice the gradient) replaces the built-in: the motion differs from it.
    type_code(page, WRONG)
    run_until_loaded(page, WRONG)
    assert "replaces force springforce" in state(page)["status"]
    assert "adds force wind" in state(page)["status"]
    assert state(page)["marked"] == []
    step, xy = played(page)
    want = simulated_positions(scene, step)
    assert np.abs(xy - want).max() > 1e-2, (step, xy, want)

    # Check derivatives finds the planted error in the gradient.
    page.click("#code-check")
    page.wait_for_selector("#code-derivatives table.deriv-table", timeout=SLOW)
    rows = page.locator("#code-derivatives tbody tr")
    assert rows.count() >= 1
    first = rows.nth(0).inner_text()
    assert "springforce" in first and "gradient" in first and "particle" in first
    page.screenshot(path=str(shots / "derivatives-wrong.png"))

    # The right spring, run with Ctrl+Enter: the motion is the built-in's.
    type_code(page, RIGHT)
    page.keyboard.press("Control+Enter")
    page.wait_for_function(f"{CODE}.state.running === {RIGHT!r}", timeout=SLOW)
    page.wait_for_function(READY + " && window.__fosssim.step !== null && window.__fosssim.step < 30",
                           timeout=SLOW)
    step, xy = played(page)
    np.testing.assert_allclose(xy, simulated_positions(scene, step), rtol=1e-5, atol=1e-5)
    page.click("#code-check")
    page.wait_for_function("document.querySelector('#code-derivatives').innerText.includes('agrees')",
                           timeout=SLOW)

    # The builder offers the code's force types, with the fields they declare.
    assert "wind" in page.evaluate(CODE + ".forceTypes")
    assert page.locator('[data-role="force-type"] option[value="wind"]').count() == 1
    page.screenshot(path=str(shots / "right-spring.png"))

    # The code survives a reload, and runs again (it was running when the page was left).
    page.reload()
    open_editor(page)
    assert page.evaluate(CODE + ".text") == RIGHT
    page.wait_for_function(f"{CODE}.state.running === {RIGHT!r}", timeout=SLOW)
    page.wait_for_function(f"{CODE}.forceTypes.includes('wind')", timeout=SLOW)

    # After a dropped connection the code is sent again before the scene: a scene using the
    # code's own force type plays on the new session.
    page.wait_for_function(READY, timeout=30_000)
    page.evaluate("window.__fosssim.dropConnection()")
    page.wait_for_function("!window.__fosssim.connected")
    page.wait_for_function("window.__fosssim.connected", timeout=20_000)
    if page.evaluate("window.__fosssim.playing"):
        page.click("#play")
    page.wait_for_function("!window.__fosssim.playing")
    page.select_option('[data-role="force-type"]', "wind")
    page.click('[data-action="add-force"]')
    page.locator('input[data-path="forces.1.strength"]').fill("3")
    assert page.evaluate("window.__fosssim.valid") is True
    page.wait_for_function("window.__fosssim.scene.forces[1].strength === 3")
    page.wait_for_timeout(500)  # the edit's load, debounced, and its frame 0
    page.wait_for_function(READY + " && window.__fosssim.frames === 1", timeout=SLOW)
    with_wind = page.evaluate("window.__fosssim.scene")
    step, xy = played(page, 40)
    assert page.is_hidden("#problems"), page.inner_text("#problems")
    plain = simulated_positions(scene, step)
    assert (xy[0::2] - plain[0::2]).min() > 1e-3, (xy, plain)  # pushed to the right
    assert with_wind["forces"][1] == {"type": "wind", "strength": 3}

    # Built-ins only: the builder's list goes back to the built-in force types.
    page.click("#code-builtins")
    page.wait_for_function(f"!{CODE}.forceTypes.includes('wind')", timeout=SLOW)
    assert page.evaluate(CODE + ".state.running") is None


def test_workspace_files_saved_autosaved_listed_opened(page: Any, server_workspace: Path,
                                                       shots: Path) -> None:
    open_editor(page)
    picker = page.locator("#code-picker")
    page.wait_for_function("[...document.querySelectorAll('#code-picker option')].some(o => o.value === 'lib.py')")

    # Save as forces.py (the default name): written, listed, and the editor is bound to it.
    type_code(page, RIGHT)
    assert page.input_value("#code-name") == "forces.py"
    page.click("#code-save")
    wait_status(page, "Saved forces.py")
    assert (server_workspace / "forces.py").read_text(encoding="utf-8") == RIGHT
    # the status comes first, the refreshed list a moment later
    page.wait_for_function("[...document.querySelectorAll('#code-picker option')].some(o => o.value === 'forces.py')")
    options = picker.locator("option").all_inner_texts()
    assert "forces.py" in options and "lib.py" in options
    assert picker.input_value() == "forces.py"

    # Edits are autosaved to it (debounced).
    page.click("#code-editor .cm-content")
    page.keyboard.press("Control+End")
    page.keyboard.insert_text("\n# tuned\n")
    page.wait_for_function(f"{CODE}.text.endsWith('# tuned\\n')")
    edited = page.evaluate(CODE + ".text")
    for _ in range(100):  # about a second of debounce, then the write
        if (server_workspace / "forces.py").read_text(encoding="utf-8") == edited:
            break
        page.wait_for_timeout(100)
    assert (server_workspace / "forces.py").read_text(encoding="utf-8") == edited
    page.wait_for_function(f"{CODE}.state.fileSaved")

    # Saving as another existing file asks first: dismissed, the file is kept.
    page.fill("#code-name", "lib.py")
    page.once("dialog", lambda d: d.dismiss())
    page.click("#code-save")
    page.wait_for_timeout(500)
    assert (server_workspace / "lib.py").read_text(encoding="utf-8") == LIB
    assert state(page)["file"] == "forces.py"
    # Accepted, it is replaced and becomes the editor's file.
    page.once("dialog", lambda d: d.accept())
    page.click("#code-save")
    wait_status(page, "Saved lib.py")
    assert (server_workspace / "lib.py").read_text(encoding="utf-8") == edited
    assert state(page)["file"] == "lib.py"

    # Opening a file shows its text; it is then the file edits go to.
    (server_workspace / "forces.py").write_text(WRONG, encoding="utf-8")
    picker.select_option("forces.py")
    page.wait_for_function(f"{CODE}.text === {WRONG!r}")
    assert state(page)["file"] == "forces.py"
    page.screenshot(path=str(shots / "workspace-file.png"))
    # Run: tracebacks and the status name the file.
    run_until_loaded(page, WRONG)
