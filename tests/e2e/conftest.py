"""End-to-end harness: a real ``fosssim serve`` and a headless Chromium page on it.

Fixtures:
- ``server``: the base URL (``http://127.0.0.1:PORT/``) of ``fosssim serve --no-browser
  --port PORT WORKSPACE`` started for the test, on an empty temporary folder
  (``server_workspace``; put scenes there before asking for ``server``);
- ``page``: a Playwright page (sync API) in Debian's Chromium, 1280x800, already
  on ``server``; an uncaught error in the page fails the test;
- ``shots``: a folder for the test's screenshots (kept under pytest's temporary
  folder, or under $FOSSSIM_E2E_SHOTS when that is set).

Chromium comes from Debian (``/usr/bin/chromium``, which scripts/test.sh installs);
Playwright never downloads a browser of its own here.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1280, "height": 800}
START_TIMEOUT = 60.0  # s: the first start imports numpy/scipy from a cold disk


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    here = Path(__file__).parent
    for item in items:
        if here in Path(str(item.fspath)).parents:
            item.add_marker(pytest.mark.e2e)


def _need_chromium() -> None:
    if not os.access(CHROMIUM, os.X_OK):
        msg = (f"{CHROMIUM} is missing: the browser tests need Debian's chromium "
               "(scripts/test.sh installs it: apt-get install chromium)")
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def fosssim_command() -> list[str]:
    """The installed ``fosssim`` script beside this Python, else the module through it."""
    script = Path(sys.executable).parent / "fosssim"
    if script.is_file():
        return [str(script)]
    found = shutil.which("fosssim")
    if found:
        return [found]
    return [sys.executable, "-c", "import sys; from fosssim.cli import main; sys.exit(main())"]


class Server:
    """A running ``fosssim serve``; ``url`` answers once it is up."""

    def __init__(self, workspace: Path | None, log: Path):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        cmd = fosssim_command() + ["serve", "--no-browser", "--port", str(self.port)]
        if workspace is not None:
            cmd.append(str(workspace))
        self.log = log
        self._log_file = open(log, "wb")
        self.proc = subprocess.Popen(cmd, stdout=self._log_file, stderr=subprocess.STDOUT)
        self._wait_until_up()

    def output(self) -> str:
        self._log_file.flush()
        return self.log.read_text(errors="replace")

    def _wait_until_up(self) -> None:
        deadline = time.monotonic() + START_TIMEOUT
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"fosssim serve exited with status {self.proc.returncode}:\n"
                                   + self.output())
            try:
                with urllib.request.urlopen(self.url + "api/info", timeout=2) as r:
                    if r.status == 200:
                        return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"fosssim serve did not answer on {self.url} within "
                           f"{START_TIMEOUT:.0f} s:\n" + self.output())

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._log_file.close()


@pytest.fixture
def server_workspace(tmp_path: Path) -> Path:
    d = tmp_path / "workspace"
    d.mkdir()
    return d


@pytest.fixture
def server_process(server_workspace: Path, tmp_path: Path) -> Iterator[Server]:
    s = Server(server_workspace, tmp_path / "serve.log")
    try:
        yield s
    finally:
        s.stop()


@pytest.fixture
def server(server_process: Server) -> str:
    return server_process.url


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    _need_chromium()
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def page(browser: Any, server: str) -> Iterator[Any]:
    context = browser.new_context(viewport=VIEWPORT, accept_downloads=True)
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(server)
    try:
        yield pg
    finally:
        context.close()
    assert not errors, "the page raised uncaught errors:\n" + "\n".join(errors)


@pytest.fixture
def shots(tmp_path: Path, request: pytest.FixtureRequest) -> Path:
    root = os.environ.get("FOSSSIM_E2E_SHOTS")
    d = Path(root) / request.node.name if root else tmp_path / "shots"
    d.mkdir(parents=True, exist_ok=True)
    return d
