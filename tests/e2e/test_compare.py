"""Compare runs in the browser: the orbit demo with symplectic and explicit Euler side by side
(one energy line stays flat, the other climbs), one shared timeline, the overlaid layout, a
run that blows up keeping its message while the other goes on, and back to the single run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fosssim.io.json import scene_from_dict, scene_to_dict

READY = "window.__fosssim && window.__fosssim.ready"


def compare_state(page: Any) -> dict[str, Any]:
    return page.evaluate("window.__fosssim.compare")


def open_demo(page: Any, name: str) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.select_option("#scene-picker", name)
    page.wait_for_function(f"window.__fosssim.scene.description && {READY} && "
                           "window.__fosssim.positions().length === 2 * window.__fosssim.scene.particles.length",
                           timeout=30_000)
    if page.evaluate("window.__fosssim.playing"):
        page.click("#play")  # pause


def start_comparison(page: Any) -> None:
    page.click("#compare")
    page.wait_for_selector("#compare-setup:not([hidden])")
    page.click("#compare-start")
    page.wait_for_function("window.__fosssim.compare.active && window.__fosssim.compare.runs.every((r) => r.frames >= 1)",
                           timeout=30_000)


def set_speed(page: Any, index: int) -> None:
    page.evaluate(f"""() => {{ const s = document.querySelector('#speed');
        s.value = '{index}'; s.dispatchEvent(new Event('input', {{bubbles: true}})); }}""")


def test_orbit_symplectic_stays_flat_explicit_climbs(page: Any, shots: Path) -> None:
    open_demo(page, "orbit")
    start_comparison(page)
    s = compare_state(page)
    assert [r["label"] for r in s["runs"]] == ["symplectic-euler, dt=0.005", "explicit-euler, dt=0.005"]
    assert s["layout"] == "side-by-side"
    assert page.locator(".compare-cell:not([hidden])").count() == 2
    assert page.locator("#compare-legend li").count() == 2
    set_speed(page, 6)  # 10 steps a frame
    page.click("#play")
    # 2500 steps (12.5 s of the orbit, more than two revolutions).
    page.wait_for_function("window.__fosssim.compare.runs.every((r) => r.frames > 250)", timeout=90_000)
    page.click("#play")  # pause
    page.wait_for_function("!window.__fosssim.playing")
    # Frames the server sent before it read the pause still arrive: wait until none came for
    # half a second, then until the plot (refreshed a few times a second) shows them all.
    page.wait_for_function("""() => { const f = window.__fosssim.compare.runs.map((r) => r.frames).join();
        const now = performance.now(), w = window.__settle ?? (window.__settle = { f, since: now });
        if (w.f !== f) { w.f = f; w.since = now; }
        return now - w.since > 500; }""", timeout=20_000)
    page.wait_for_function("""() => { const c = window.__fosssim.compare, p = c.plotted;
        const n = Math.min(...c.runs.map((r) => r.frames));
        return p !== null && p.data[0].length >= n
            && p.data.slice(1).every((d) => d.slice(0, n).every((e) => e !== null)); }""", timeout=20_000)
    page.screenshot(path=str(shots / "side-by-side.png"))
    s = compare_state(page)
    plotted = s["plotted"]
    assert plotted["labels"] == ["symplectic-euler, dt=0.005", "explicit-euler, dt=0.005"]
    t, symplectic, explicit = plotted["data"]
    count = min(len(t), s["runs"][0]["frames"], s["runs"][1]["frames"])
    assert count > 250
    e0 = symplectic[0]
    assert explicit[0] == e0 < 0  # the same start; a bound orbit
    # Symplectic Euler: bounded oscillation of the energy around its start (no drift).
    assert max(abs(e - e0) for e in symplectic[:count]) / abs(e0) < 0.02
    # Explicit Euler: the energy climbs, revolution after revolution.
    drift = [(e - e0) / abs(e0) for e in explicit[:count]]
    assert drift[count - 1] > 0.1
    thirds = [drift[count // 3], drift[2 * count // 3], drift[count - 1]]
    assert thirds[0] < thirds[1] < thirds[2], thirds
    # The plotted lines are the frame stores' energies.
    assert symplectic[:count] == s["runs"][0]["total"][:count]
    assert explicit[:count] == s["runs"][1]["total"][:count]
    # The legend says so in numbers.
    legend = page.inner_text("#compare-legend")
    assert "symplectic-euler, dt=0.005" in legend and "ΔE/E₀ +" in legend

    # One shared timeline: scrubbing moves both runs to the same frame.
    page.evaluate("""() => { const t = document.querySelector('#timeline');
        t.value = '100'; t.dispatchEvent(new Event('input', {bubbles: true})); }""")
    page.wait_for_function("window.__fosssim.playhead === 100")
    s = compare_state(page)
    assert abs(s["t"] - 100 * 10 * 0.005) < 1e-9 and s["step"] == 1000
    assert "step 1000" in page.inner_text("#readout")

    # Overlaid: the panels give way to the player's canvas with the runs as coloured tracks.
    page.check("input[name=compare-layout][value=overlaid]")
    page.wait_for_timeout(300)
    assert compare_state(page)["layout"] == "overlaid"
    assert page.locator(".compare-cell:visible").count() == 0
    page.screenshot(path=str(shots / "overlaid.png"))

    # Exit: the single run again, with its own plots.
    page.click("#compare-exit")
    page.wait_for_function("!window.__fosssim.compare.active")
    assert page.locator("#plot-energy").is_visible() and not page.locator("#plot-compare").is_visible()
    assert page.locator("#compare-grid").is_hidden()
    page.wait_for_timeout(200)
    before = page.evaluate("window.__fosssim.step")
    page.click("#step")  # the single run goes on from where it was
    page.wait_for_function(f"window.__fosssim.step === {before + 1}", timeout=20_000)
    assert page.evaluate("window.__fosssim.frames") > 0


def test_a_run_that_blows_up_keeps_its_message_the_other_goes_on(page: Any, shots: Path) -> None:
    page.wait_for_function(READY, timeout=30_000)
    # omega dt = 0.5: symplectic Euler is stable, explicit Euler passes float32's range near
    # step 800.
    scene = scene_to_dict(scene_from_dict({
        "duration": 60.0, "integrator": {"type": "symplectic-euler", "dt": 0.05},
        "particles": [{"m": 1, "px": 0, "py": 0, "fixed": True}, {"m": 1, "px": 1.5, "py": 0}],
        "edges": [{"i": 0, "j": 1}],
        "forces": [{"type": "springforce", "edge": 0, "k": 100.0, "l0": 1.0}],
    }))
    page.evaluate("(scene) => window.__fosssim.loadScene(scene, false)", scene)
    page.wait_for_function(READY + " && window.__fosssim.scene.particles.length === 2", timeout=30_000)
    start_comparison(page)
    set_speed(page, 6)
    page.click("#play")
    page.wait_for_function("window.__fosssim.compare.runs[1].failure !== null", timeout=90_000)
    page.wait_for_function("window.__fosssim.compare.runs[0].frames > window.__fosssim.compare.runs[1].frames + 5",
                           timeout=30_000)
    page.click("#play")
    page.wait_for_timeout(300)
    s = compare_state(page)
    assert "infinite or NaN" in s["runs"][1]["failure"] and s["runs"][0]["failure"] is None
    legend = page.locator("#compare-legend li.failed")
    assert legend.count() == 1 and "stopped at step" in legend.inner_text()
    assert page.locator(".compare-cell.failed").count() == 1
    page.screenshot(path=str(shots / "one-failed.png"))
    # The shared energy plot keeps the scale of the run that goes on: the failed run reached
    # ~1e38 before its numbers stopped being finite, and is marked failed (dashed, in the legend).
    page.wait_for_function("window.__fosssim.compare.plotted.failed[1] === true", timeout=5_000)
    plotted = compare_state(page)["plotted"]
    assert plotted["failed"] == [False, True]
    assert plotted["labels"][0] == s["runs"][0]["label"]
    assert plotted["labels"][1].startswith(s["runs"][1]["label"]) and "failed at step" in plotted["labels"][1]
    _, stable, exploded = plotted["data"]
    assert max(abs(e) for e in exploded if e is not None) > 1e30  # what would have set the axis
    stable = [e for e in stable if e is not None]
    lo, hi = plotted["y"]
    assert lo <= min(stable) and max(stable) <= hi
    assert max(stable) - min(stable) >= 0.8 * (hi - lo), (lo, hi, min(stable), max(stable))
    legend = page.locator("#plot-compare .u-legend .u-series.failed")
    assert legend.count() == 1 and "failed at step" in legend.inner_text()
    page.locator("#plot-compare").screenshot(path=str(shots / "one-failed-energy.png"))
