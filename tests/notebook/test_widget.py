"""fosssim.widget in a real JupyterLab: started here on loopback (a free port, a token, a
temporary root folder), a notebook opened in headless Chromium, a cell running
``fosssim.widget("spring")``, Play pressed: frames are drawn (the canvas changes) and the
time read-out advances; scrubbing goes back."""

from __future__ import annotations

import json
import os
import secrets
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import fosssim
from e2e.harness import CHROMIUM, free_port, launch, wait_until_answers

pytest.importorskip("anywidget", reason="the notebook player needs anywidget (pip install '.[notebook]')")
pytest.importorskip("jupyterlab", reason="the notebook test needs jupyterlab (the test extra)")

START_TIMEOUT = 90.0  # s: JupyterLab's first start on a busy machine


class Lab:
    """A JupyterLab server on 127.0.0.1 for one test, ended (with its kernels) by stop()."""

    def __init__(self, root: Path, log: Path):
        self.port = free_port()
        self.token = secrets.token_hex(16)
        self.url = f"http://127.0.0.1:{self.port}/"
        env = dict(os.environ)
        # The kernel imports this checkout's fosssim, whether or not it is installed.
        src = str(Path(fosssim.__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
        env["JUPYTER_CONFIG_DIR"] = str(root.parent / "jupyter-config")
        env["JUPYTER_RUNTIME_DIR"] = str(root.parent / "jupyter-runtime")
        env["IPYTHONDIR"] = str(root.parent / "ipython")
        env["JUPYTER_DATA_DIR"] = str(root.parent / "jupyter-data")  # not the user's home
        self._log = open(log, "wb")
        self.log = log
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1",
             f"--port={self.port}", "--port-retries=0", f"--ServerApp.root_dir={root}",
             f"--IdentityProvider.token={self.token}", "--ServerApp.open_browser=False", "--allow-root",
             "--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
            stdout=self._log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        # the token in the query: the status page answers 200 only to an authorised request
        wait_until_answers(self.proc, f"{self.url}api/status?token={self.token}",
                           "jupyter lab", self.output, self.stop, START_TIMEOUT, poll=0.2)

    def output(self) -> str:
        self._log.flush()
        return self.log.read_text(errors="replace")[-4000:]

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()   # the server shuts its kernels down on SIGTERM
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, 9)  # its own session: the server and its kernels
                self.proc.wait(timeout=10)
        self._log.close()


def _notebook(path: Path, source: str) -> None:
    nb = {"cells": [{"cell_type": "code", "execution_count": None, "id": "player",
                     "metadata": {}, "outputs": [], "source": source}],
          "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python",
                                      "name": "python3"}},
          "nbformat": 4, "nbformat_minor": 5}
    path.write_text(json.dumps(nb))


@pytest.fixture
def lab(tmp_path: Path) -> Iterator[Lab]:
    root = tmp_path / "notebooks"
    root.mkdir()
    _notebook(root / "player.ipynb", 'import fosssim\nfosssim.widget("spring")')
    server = Lab(root, tmp_path / "lab.log")
    try:
        yield server
    finally:
        server.stop()


def _kernel_ready(page: Any, timeout: float = 60.0) -> None:
    """Wait until the notebook's kernel is idle, accepting JupyterLab's kernel dialog
    (it may ask which kernel to start) if it shows."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        accept = page.locator(".jp-Dialog .jp-mod-accept")
        if accept.count() and accept.first.is_visible():
            accept.first.click()
        elif page.evaluate("() => /\\|\\s*Idle/.test(document.querySelector('.jp-StatusBar-Widget,"
                           " #jp-main-statusbar')?.innerText ?? '')"):
            if not page.locator(".jp-Dialog").count():
                return
        time.sleep(0.3)
    raise TimeoutError("the notebook's kernel did not become idle")


def _canvas_pixels(page: Any) -> str:
    return page.evaluate("() => document.querySelector('.fosssim-player canvas.scene').toDataURL()")


@pytest.mark.slow
@pytest.mark.e2e
def test_widget_plays_in_jupyterlab(lab: Lab) -> None:
    if not os.access(CHROMIUM, os.X_OK):
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium)")
    with launch() as browser:
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(f"{lab.url}lab/tree/player.ipynb?token={lab.token}")
        try:
            cell = page.locator(".jp-Cell .jp-InputArea-editor").first
            cell.wait_for(timeout=60_000)
            _kernel_ready(page)
            cell.click()
            page.keyboard.press("Shift+Enter")
            player = page.locator(".fosssim-player")
            player.wait_for(timeout=60_000)
            # frame 0 and the frames asked for ahead arrive from the kernel
            page.wait_for_function(
                "() => Number(document.querySelector('.fosssim-player').dataset.received) > 10",
                timeout=30_000)
            readout = player.locator(".readout")
            assert readout.inner_text().startswith("t = 0.000 s")
            before = _canvas_pixels(page)
            player.locator("button.play").click()
            page.wait_for_function(
                "() => Number(document.querySelector('.fosssim-player').dataset.t) > 1.0",
                timeout=30_000)
            # frames beyond the first batch came on request while playing
            page.wait_for_function(
                "() => Number(document.querySelector('.fosssim-player').dataset.received) > 150",
                timeout=30_000)
            player.locator("button.play").click()  # pause
            t_paused = float(player.get_attribute("data-t") or "nan")
            assert t_paused > 1.0
            assert readout.inner_text().startswith("t = ")
            assert float(readout.inner_text().split()[2]) == pytest.approx(t_paused, abs=1e-3)
            after = _canvas_pixels(page)
            assert after != before, "the canvas did not change while playing"
            time.sleep(0.3)
            assert float(player.get_attribute("data-t") or "nan") == t_paused  # paused stays
            # scrub back to the start: frame 0 is drawn again
            player.locator("input.scrub").fill("0")
            page.wait_for_function(
                "() => document.querySelector('.fosssim-player').dataset.frame === '0'",
                timeout=10_000)
            assert _canvas_pixels(page) == before
            energy = page.evaluate(
                "() => document.querySelector('.fosssim-player canvas.energy').toDataURL()")
            blank = page.evaluate(
                "() => { const c = document.createElement('canvas');"
                " const p = document.querySelector('.fosssim-player canvas.energy');"
                " c.width = p.width; c.height = p.height; const g = c.getContext('2d');"
                " g.fillStyle = '#fff'; g.fillRect(0, 0, c.width, c.height); return c.toDataURL(); }")
            assert energy != blank, "the energy plot is empty"
        except Exception as exc:
            page.screenshot(path=str(lab.log.with_name("lab.png")))
            raise AssertionError(f"the notebook player failed ({exc}); page errors: {errors}; "
                                 f"server log:\n{lab.output()}") from exc
        assert not [e for e in errors if "fosssim" in e.lower()], errors
