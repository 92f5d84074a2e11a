"""The Study panel in the browser: a study of the spring demo shows its progress, the
measured orders (near 1 for the Euler methods) on log-log axes and the largest stable dt;
a long study is cancelled."""

from __future__ import annotations

from pathlib import Path
from typing import Any

READY = "window.__fosssim && window.__fosssim.ready"


def _open_panel(page: Any) -> None:
    page.wait_for_function(READY, timeout=30_000)
    page.click("#study-toggle")
    page.wait_for_selector("#study-panel:not([hidden]) .study-integrators input", timeout=10_000)


def _tick(page: Any, integrators: list[str]) -> None:
    for box in page.locator("#study-panel .study-integrators input").all():
        box.set_checked(box.get_attribute("value") in integrators)


def test_a_study_shows_progress_orders_and_the_stable_dt(page: Any, shots: Path) -> None:
    _open_panel(page)
    # the scene's own integrator is ticked at first
    ticked = page.locator("#study-panel .study-integrators input:checked").all()
    assert [b.get_attribute("value") for b in ticked] == ["symplectic-euler"]
    _tick(page, ["explicit-euler", "symplectic-euler"])
    page.fill("#study-panel .study-levels", "4")
    page.fill("#study-panel .study-end", "1")
    page.locator("#study-panel .study-stability").check()
    page.click("#study-panel .study-run")
    page.wait_for_function("document.querySelector('#study-panel').dataset.state === 'running'")
    assert page.locator("#study-panel .study-run").is_disabled()
    # progress arrives while it runs, then the result
    page.wait_for_function("Number(document.querySelector('#study-panel').dataset.progress) > 0",
                           timeout=60_000)
    page.wait_for_function("document.querySelector('#study-panel').dataset.state === 'done'",
                           timeout=120_000)
    for name in ("explicit-euler", "symplectic-euler"):
        row = page.locator(f"#study-panel tr[data-integrator='{name}']")
        assert abs(float(row.locator(".study-order").inner_text()) - 1.0) < 0.1
        stable = row.locator(".study-stable").inner_text()
        assert float(stable) > 0.01, stable
    # the log-log chart: a uPlot with one labelled series per integrator, orders in the labels
    legend = page.locator("#study-panel .study-plot .u-legend").inner_text()
    assert "explicit-euler (order 1.0" in legend and "symplectic-euler (order 1.0" in legend
    assert page.locator("#study-panel .study-plot canvas").count() == 1
    assert "RK4" in page.locator("#study-panel .study-notes").inner_text()
    page.locator("#study-panel").screenshot(path=str(shots / "study.png"))


def test_a_long_study_is_cancelled(page: Any) -> None:
    _open_panel(page)
    _tick(page, ["implicit-euler", "linearized-implicit-euler"])
    page.fill("#study-panel .study-levels", "8")   # 255 x 2000 steps of Newton: minutes
    page.click("#study-panel .study-run")
    page.wait_for_function("Number(document.querySelector('#study-panel').dataset.progress) > 0",
                           timeout=60_000)
    page.click("#study-panel .study-cancel")
    page.wait_for_function("document.querySelector('#study-panel').dataset.state === 'cancelled'",
                           timeout=15_000)
    assert "Cancelled" in page.locator("#study-panel .study-stage").inner_text()
    assert not page.locator("#study-panel .study-run").is_disabled()
    # the player goes on after it: frames keep coming
    if page.locator("#first-hints-ok").is_visible():
        page.click("#first-hints-ok")
    if not page.evaluate("window.__fosssim.playing"):
        page.click("#play")
    received = page.evaluate("window.__fosssim.framesReceived")
    page.wait_for_function(f"window.__fosssim.framesReceived > {received + 10}", timeout=30_000)
