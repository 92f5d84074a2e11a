"""The rigid-body page (rigid.html): a stack built with the mouse and the forms falls and
settles; every demo opens and plays; contacts are drawn and hidden; a free polygon clicked
counter-clockwise is stored clockwise and a spring dragged to the world holds it; a bad
field is marked at its input; undo and redo; files open and download."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from e2e.harness import decode_png


def _open(page: Any, server: str, scene: str | None = None) -> None:
    page.goto(server + "rigid.html" + (f"?scene={scene}" if scene else ""))
    page.wait_for_function("window.__rigid && window.__rigid.ready", timeout=30_000)


def _screen(page: Any, x: float, y: float) -> tuple[float, float]:
    """A world point (m) as a point of the page (CSS pixels) over the canvas."""
    v = page.evaluate("window.__rigid.view()")
    box = page.locator("#rb-canvas").bounding_box()
    sx = (x - v["cx"]) * v["scale"] + v["width"] / 2
    sy = v["height"] / 2 - (y - v["cy"]) * v["scale"]
    return box["x"] + sx * box["width"] / v["width"], box["y"] + sy * box["height"] / v["height"]


def _field(page: Any, field: str) -> Any:
    return page.locator(f'input[data-field="{field}"]:not([data-index])')


def _set(page: Any, field: str, value: str) -> None:
    el = _field(page, field)
    el.fill(value)
    el.press("Tab")  # a change event, as a user leaving the field


def _new_scene(page: Any) -> None:
    page.select_option("#rb-picker", "*new")
    page.wait_for_function("window.__rigid.scene().bodies.length === 0")


def _add_box(page: Any, cx: float, cy: float, w: float, h: float) -> None:
    count = page.evaluate("window.__rigid.scene().bodies.length")
    for f, v in (("new.box.cx", cx), ("new.box.cy", cy), ("new.box.w", w), ("new.box.h", h)):
        _set(page, f, str(v))
    page.click("#rb-add-box")
    page.wait_for_function(f"window.__rigid.scene().bodies.length === {count + 1}")


def _loaded(page: Any, bodies: int) -> None:
    page.wait_for_function(f"window.__rigid.n() === {bodies} && window.__rigid.step() === 0",
                           timeout=20_000)


def test_a_stack_built_with_the_mouse_and_forms_falls_and_settles(page: Any, server: str,
                                                                  shots: Path) -> None:
    _open(page, server)
    _new_scene(page)
    _set(page, "dt", "0.001")
    _set(page, "duration", "10")
    page.select_option("#rb-response", "lcp")
    # the slab: a fixed box dragged with the mouse, from (-3, 0) to (3, -0.5)
    page.check("#rb-new-fixed")
    _set(page, "new.r", "0.15")
    page.check('input[name="tool"][value="box"]')
    page.mouse.move(*_screen(page, -3.0, 0.0))
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(*_screen(page, -3.0 + 1.2 * k, -0.1 * k))
    page.mouse.up()
    page.wait_for_function("window.__rigid.scene().bodies.length === 1")
    slab = page.evaluate("window.__rigid.scene()")
    assert slab["bodies"][0]["fixed"] is True and slab["bodies"][0]["r"] == 0.15
    ys = [v["y"] for v in slab["vertices"]]
    assert abs(max(ys)) < 0.05 and abs(min(ys) + 0.5) < 0.05  # where it was dragged
    slab_top = max(ys)
    # three boxes from the form, free, with 0.25 m of air under each
    page.uncheck("#rb-new-fixed")
    _set(page, "new.r", "0.05")
    _add_box(page, 0.0, slab_top + 0.55, 1.0, 0.6)
    _add_box(page, 0.04, slab_top + 1.4, 1.0, 0.6)
    _add_box(page, 0.08, slab_top + 2.25, 1.0, 0.6)
    scene = page.evaluate("window.__rigid.scene()")
    assert [b["fixed"] for b in scene["bodies"]] == [True, False, False, False]
    assert scene["collision"]["response"] == "lcp" and scene["gravity"] == [{"fx": 0, "fy": -9.81}]
    _loaded(page, 4)
    page.select_option("#rb-speed", "0.25")
    page.click("#rb-play")
    page.wait_for_function("window.__rigid.t() > 0.05", timeout=30_000)
    start = page.evaluate("window.__rigid.bodies()")
    assert all(b["vy"] < -0.3 for b in start[1:]), start  # falling (all land after 0.2 s)
    page.select_option("#rb-speed", "4")
    page.wait_for_function("window.__rigid.t() > 1.2", timeout=60_000)  # landed by 0.5 s
    page.click("#rb-play")  # pause
    page.wait_for_function("!window.__rigid.playing()")
    bodies = page.evaluate("window.__rigid.bodies()")
    for b in bodies[1:]:
        assert abs(b["vx"]) < 1e-3 and abs(b["vy"]) < 1e-3 and abs(b["omega"]) < 1e-3, b
    heights = [b["y"] for b in bodies[1:]]
    assert heights == sorted(heights)  # in the order they were stacked
    assert heights[0] - 0.3 > slab_top  # the bottom box above the slab
    for lower, upper in zip(heights, heights[1:]):
        assert 0.6 < upper - lower < 0.6 + 0.1 + 1e-3  # resting on each other
    assert page.evaluate("window.__rigid.contacts()") >= 6  # two corners on each support
    page.screenshot(path=str(shots / "rigid-stack-built.png"))


def test_the_gallery_links_here_and_every_demo_opens_and_plays(page: Any, server: str,
                                                                shots: Path) -> None:
    page.wait_for_function("window.__fosssim && window.__fosssim.ready", timeout=30_000)
    gallery = page.eval_on_selector_all("#scene-picker option", "os => os.map(o => o.value)")
    assert [n for n in gallery if n.startswith("*rigid:")] == [
        "*rigid:rigid-box-stack", "*rigid:rigid-box-pendulum", "*rigid:rigid-windmill"]
    page.select_option("#scene-picker", "*rigid:rigid-windmill")
    page.wait_for_url("**/rigid.html?scene=rigid-windmill", timeout=10_000)
    page.wait_for_function("window.__rigid && window.__rigid.ready", timeout=30_000)
    assert page.locator("#rb-name").inner_text() == "rigid-windmill"
    names = page.eval_on_selector_all("#rb-picker option", "os => os.map(o => o.value)")
    demos = [n for n in names if n.startswith("rigid-")]
    assert demos == ["rigid-box-stack", "rigid-box-pendulum", "rigid-windmill"]
    for name in demos:
        loads = page.evaluate("window.__rigid.loads()")
        page.select_option("#rb-picker", name)
        # frames of the scene before may still come in: wait for this one's
        page.wait_for_function(f"window.__rigid.loads() > {loads} && window.__rigid.step() > 200",
                               timeout=30_000)
        assert page.locator("#rb-name").inner_text() == name
        assert page.locator("#rb-description").inner_text().strip()
        assert page.evaluate("window.__rigid.playing()")
        bodies = page.evaluate("window.__rigid.bodies()")
        if name == "rigid-windmill":
            page.wait_for_function("Math.abs(window.__rigid.bodies()[1].omega) > 0.05",
                                   timeout=30_000)
        elif name == "rigid-box-pendulum":
            assert max(abs(b["vx"]) + abs(b["vy"]) for b in bodies) > 0.5  # swinging
        else:
            page.wait_for_function("window.__rigid.contacts() > 0", timeout=30_000)
        page.screenshot(path=str(shots / f"{name}.png"))


def _red_pixels(page: Any) -> int:
    px = decode_png(page, page.locator("#rb-canvas").screenshot()).astype(int)
    return int(((px[:, :, 0] > 190) & (px[:, :, 1] < 60) & (px[:, :, 2] < 60)).sum())


def test_contacts_are_drawn_as_they_happen_and_the_toggle_hides_them(page: Any, server: str,
                                                                     shots: Path) -> None:
    _open(page, server, "rigid-box-stack")
    page.wait_for_function("window.__rigid.contacts() >= 2 && window.__rigid.playing()",
                           timeout=30_000)
    page.click("#rb-play")
    page.wait_for_function("!window.__rigid.playing()")
    page.wait_for_timeout(200)
    assert page.evaluate("window.__rigid.drawnContacts()") == page.evaluate(
        "window.__rigid.contacts()") > 0
    shown = _red_pixels(page)
    page.uncheck("#rb-contacts")
    page.wait_for_function("window.__rigid.drawnContacts() === 0")
    hidden = _red_pixels(page)
    assert shown > hidden + 50, (shown, hidden)
    page.check("#rb-contacts")
    page.wait_for_function("window.__rigid.drawnContacts() > 0")
    # The plots' playhead lines stand at the shown frame: the last one, at the charts' right end.
    page.wait_for_timeout(300)  # the plots take the last frames (five times a second)
    for hidden, x, width in _playhead_lines(page):
        assert not hidden and width > 100 and abs(x - width) < 1.5, (x, width)
    # scrubbing back to frame 0 shows its contacts: none
    page.locator("#rb-timeline").fill("0")
    page.wait_for_function("window.__rigid.drawnContacts() === 0")
    page.screenshot(path=str(shots / "rigid-contacts.png"))
    for hidden, x, width in _playhead_lines(page):
        assert not hidden and abs(x) < 1.5, (x, width)


def _playhead_lines(page: Any) -> list[tuple[bool, float, float]]:
    """Each chart's playhead line: (hidden, x from the plotting area's left, that area's width)."""
    return [tuple(r) for r in page.evaluate("""() => Array.from(document.querySelectorAll('.uplot .u-over'))
        .map((over) => { const line = over.querySelector('.playhead');
            return [line.hidden, new DOMMatrix(getComputedStyle(line).transform).m41, over.clientWidth]; })""")]


def test_a_free_polygon_clicked_counter_clockwise_is_stored_clockwise_and_hangs_on_a_spring(
        page: Any, server: str, shots: Path) -> None:
    _open(page, server)
    _new_scene(page)
    page.select_option("#rb-response", "")
    page.check('input[name="tool"][value="free"]')
    ccw = [(-0.5, 0.0), (0.5, 0.0), (0.7, 0.8), (-0.3, 1.0)]  # counter-clockwise (y up)
    for x, y in ccw:
        page.mouse.click(*_screen(page, x, y))
    page.mouse.click(*_screen(page, *ccw[0]))  # closes it
    page.wait_for_function("window.__rigid.scene().bodies.length === 1")
    s = page.evaluate("window.__rigid.scene()")
    pts = np.array([(s["vertices"][i]["x"], s["vertices"][i]["y"])
                    for i in s["bodies"][0]["vertices"]])
    area2 = float(np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1]))
    assert area2 < 0  # clockwise, as the course requires
    np.testing.assert_allclose(sorted(map(tuple, pts)), sorted(ccw), atol=0.02)
    # a regular hexagon clicked at (2.5, 1), then dragged 1 m to the left with the Select tool
    page.check('input[name="tool"][value="polygon"]')
    _set(page, "new.sides", "6")
    _set(page, "new.radius", "0.4")
    page.mouse.click(*_screen(page, 2.5, 1.0))
    page.wait_for_function("window.__rigid.scene().bodies.length === 2")
    page.check('input[name="tool"][value="select"]')
    page.mouse.move(*_screen(page, 2.5, 1.0))
    page.mouse.down()
    for k in range(1, 5):
        page.mouse.move(*_screen(page, 2.5 - 0.25 * k, 1.0))
    page.mouse.up()
    page.wait_for_function("window.__rigid.scene().vertices.slice(4).every(v => v.x < 2.0)")
    s = page.evaluate("window.__rigid.scene()")
    hexagon = np.array([(s["vertices"][i]["x"], s["vertices"][i]["y"])
                        for i in s["bodies"][1]["vertices"]])
    assert len(hexagon) == 6 and page.evaluate("window.__rigid.selected()") == 1
    np.testing.assert_allclose(hexagon.mean(axis=0), [1.5, 1.0], atol=0.03)
    np.testing.assert_allclose(np.linalg.norm(hexagon - hexagon.mean(axis=0), axis=1), 0.4,
                               atol=1e-9)
    # a spring from the first body to a point of the world above it
    _set(page, "new.k", "200")
    page.check('input[name="tool"][value="spring"]')
    page.mouse.move(*_screen(page, 0.1, 0.5))
    page.mouse.down()
    page.mouse.move(*_screen(page, 0.1, 1.5))
    page.mouse.move(*_screen(page, 0.1, 2.5))
    page.mouse.up()
    page.wait_for_function("window.__rigid.scene().springs.length === 1")
    sp = page.evaluate("window.__rigid.scene().springs[0]")
    assert (sp["i"], sp["j"], sp["k"]) == (0, -1, 200)  # from the body to the world
    assert abs(sp["pjx"] - 0.1) < 0.03 and abs(sp["pjy"] - 2.5) < 0.03  # the world end
    assert abs(sp["l0"] - 2.0) < 0.05  # rest length as drawn
    _loaded(page, 2)
    page.click("#rb-play")
    page.wait_for_function("window.__rigid.t() > 3", timeout=30_000)
    y = page.evaluate("window.__rigid.bodies()[0].y")
    assert -2.0 < y < 1.5  # held by the spring: it bobs below the anchor, it does not fall away
    page.screenshot(path=str(shots / "rigid-free-polygon.png"))


def test_a_bad_field_is_marked_at_its_input_undo_and_files_open_and_download(
        page: Any, server: str, shots: Path, tmp_path: Path) -> None:
    _open(page, server, "rigid-box-stack")
    page.wait_for_function("window.__rigid.n() === 4")
    page.click('#rb-bodies [data-body="2"]')
    r = _field(page, "body.r")
    assert r.input_value() == "0.05"
    r.fill("-1")
    r.press("Tab")
    error = page.locator("#err-body\\.r")
    assert error.inner_text() == "must be greater than 0 (got -1)"
    assert r.get_attribute("aria-invalid") == "true"
    assert r.get_attribute("aria-describedby") == "err-body.r"
    assert page.evaluate("window.__rigid.scene().bodies[2].r") == 0.05  # not applied
    page.click("#rb-export-xml")  # refused while the field is bad, naming it
    assert "body.r: must be greater than 0" in page.locator("#rb-problems").inner_text()
    r.fill("0.08")
    r.press("Tab")
    assert not error.is_visible() and r.get_attribute("aria-invalid") is None
    page.wait_for_function("window.__rigid.scene().bodies[2].r === 0.08")
    page.locator("#rb-canvas").focus()  # keys go to the page, not to a field
    page.keyboard.press("Control+z")
    page.wait_for_function("window.__rigid.scene().bodies[2].r === 0.05")
    page.keyboard.press("Control+Shift+z")
    page.wait_for_function("window.__rigid.scene().bodies[2].r === 0.08")
    with page.expect_download() as dl:
        page.click("#rb-export-xml")
    text = Path(dl.value.path()).read_text()
    assert '<simtype type="rigid-body"' in text and 'r="0.08"' in text
    # open it back (as a user would pick the file), and a broken file
    good = tmp_path / "mine.xml"
    good.write_text(text.replace('r="0.08"', 'r="0.09"'))
    page.set_input_files("#rb-file", str(good))
    page.wait_for_function("window.__rigid.scene().bodies[2].r === 0.09", timeout=10_000)
    assert page.locator("#rb-name").inner_text() == "mine.xml"
    bad = tmp_path / "bad.xml"
    bad.write_text(text.replace('type="symplectic-euler"', 'type="verlet"'))
    page.set_input_files("#rb-file", str(bad))
    page.wait_for_function("window.__rigid.problems().includes('verlet')", timeout=10_000)
    assert "bad.xml could not be opened" in page.evaluate("window.__rigid.problems()")
    page.screenshot(path=str(shots / "rigid-bad-field.png"))
