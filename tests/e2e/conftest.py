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
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from e2e.harness import CHROMIUM, VIEWPORT, Server, launch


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


# Package-scoped: Playwright's sync API keeps an event loop running in the main thread while
# it lives; the tests after this folder run asyncio loops of their own.
@pytest.fixture(scope="package")
def browser() -> Iterator[Any]:
    _need_chromium()
    with launch() as b:
        yield b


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
