"""Scenes shared by link: Copy link in one page, the link opened in another browser (a fresh
context: no storage in common) shows the same scene paused at t = 0; the code a link brings
waits in the editor, not run; a corrupt link says so and keeps the user's work; a scene too
big for a link offers a file."""

from __future__ import annotations

import base64
import json
import zlib
from pathlib import Path
from typing import Any

from e2e.harness import VIEWPORT
from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict

READY = "window.__fosssim && window.__fosssim.ready"


def custom_scene() -> dict[str, Any]:
    """The spring demo with numbers of its own (not the gallery's)."""
    scene = scene_to_dict(load_demo("spring"))
    scene["particles"][0].update(px=-2.75, py=0.5, vx=0.125)
    scene["particles"][1].update(px=3.25, m=2.5)
    scene["forces"][0]["k"] = 7.5
    scene["duration"] = 12.0
    scene["description"] = "shared by link"
    return scene


def link_of(base: str, payload: dict[str, Any]) -> str:
    """A link made here as the page makes it: deflate-raw, then base64url without padding."""
    raw = zlib.compressobj(9, zlib.DEFLATED, -15)
    packed = raw.compress(json.dumps(payload).encode()) + raw.flush()
    return base + "#s=" + base64.urlsafe_b64encode(packed).decode().rstrip("=")


def test_copied_link_opens_the_same_scene_paused_at_zero(page: Any, browser: Any, server: str,
                                                         shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    scene = custom_scene()
    page.evaluate("(scene) => window.__fosssim.loadScene(scene, true)", scene)
    page.wait_for_function(READY + " && window.__fosssim.scene.description === 'shared by link'"
                           " && window.__fosssim.step > 5", timeout=30_000)
    page.click("#share-link")
    page.wait_for_function("window.__fosssim.share.copied !== null")
    url = page.evaluate("window.__fosssim.share.copied")
    assert page.url == url and "#s=" in url and len(url) < 4000
    assert "Link copied" in page.inner_text("#canvas-hint") or "address bar" in page.inner_text("#canvas-hint")

    other = browser.new_context(viewport=VIEWPORT)
    try:
        p2 = other.new_page()
        errors: list[str] = []
        p2.on("pageerror", lambda exc: errors.append(str(exc)))
        p2.goto(url)
        p2.wait_for_function(READY + " && window.__fosssim.scene.description === 'shared by link'",
                             timeout=30_000)
        p2.wait_for_timeout(500)
        got = p2.evaluate("window.__fosssim.scene")
        for key in ("particles", "edges", "forces", "integrator", "duration"):
            assert got[key] == scene[key], key
        state = p2.evaluate("({playing: __fosssim.playing, step: __fosssim.step, t: __fosssim.t,"
                            " xy: __fosssim.positions()})")
        assert state["playing"] is False and state["step"] == 0 and state["t"] == 0
        assert state["xy"] == [-2.75, 0.5, 3.25, 0.0]
        assert p2.locator("#share-banner").is_hidden()  # no code came with it
        assert p2.locator("#restore").is_hidden()
        p2.screenshot(path=str(shots / "opened-link.png"))
        assert not errors, errors
    finally:
        other.close()


def test_code_from_a_link_waits_in_the_editor(browser: Any, server: str, shots: Path) -> None:
    code = "import fosssim\n\n# from a link: shown, never run by itself\nprint('hello')\n"
    url = link_of(server, {"v": 1, "scene": custom_scene(), "code": code})
    context = browser.new_context(viewport=VIEWPORT)
    try:
        p = context.new_page()
        p.goto(url)
        p.wait_for_function(READY + " && window.__fosssim.scene.description === 'shared by link'",
                            timeout=30_000)
        assert p.evaluate("window.__fosssim.code.text") == code
        assert p.evaluate("window.__fosssim.code.state.running") is None  # not run
        banner = p.evaluate("window.__fosssim.share.banner")
        assert "has not run" in banner and "your choice" in banner
        assert p.evaluate("window.__fosssim.playing") is False
        p.screenshot(path=str(shots / "code-banner.png"))
    finally:
        context.close()


def test_a_corrupt_link_says_so_and_keeps_the_users_work(page: Any, server: str) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.locator('input[data-path="particles.0.px"]').fill("-3.5")
    page.wait_for_function("JSON.parse(localStorage.getItem('fosssim.autosave') || 'null')?.scene.particles[0].px === -3.5")
    page.goto("about:blank")  # else only the fragment would change, without a new page
    page.goto(server + "#s=bm90IGEgc2NlbmU$$")
    page.wait_for_selector("#problems:not([hidden])", timeout=30_000)
    text = page.inner_text("#problems")
    assert "could not be opened" in text and "cannot be in it" in text and "as you left it" in text
    # The user's own edited scene is still offered, and the page works on (the gallery's scene).
    page.wait_for_selector("#restore:not([hidden])")
    assert page.evaluate("JSON.parse(localStorage.getItem('fosssim.autosave')).scene.particles[0].px") == -3.5
    page.wait_for_function(READY, timeout=30_000)
    assert "#s=" not in page.url


def test_a_scene_too_big_for_a_link_offers_a_file(page: Any) -> None:
    import numpy as np

    page.wait_for_function(READY, timeout=30_000)
    rng = np.random.default_rng(7)
    scene = scene_to_dict(load_demo("spring"))
    scene["particles"] = [{"m": 1.0, "px": float(x), "py": float(y), "vx": 0.0, "vy": 0.0,
                           "radius": 0.05} for x, y in rng.uniform(-5, 5, (3000, 2))]
    scene["edges"], scene["forces"] = [], []
    page.evaluate("(scene) => window.__fosssim.loadScene(scene, false)", scene)
    page.wait_for_function(READY + " && window.__fosssim.scene.particles.length === 3000", timeout=30_000)
    before = page.url
    page.click("#share-link")
    page.wait_for_selector("#share-banner:not([hidden])")
    assert "too big for a link" in page.inner_text("#share-text")
    assert "32 KB" in page.inner_text("#share-text")
    assert page.url == before  # no link was made
    with page.expect_download() as download:
        page.click("#share-save")
    assert download.value.suggested_filename.endswith(".json")
