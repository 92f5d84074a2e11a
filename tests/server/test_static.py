"""The installed package carries the built front end (the build hook ran), and serves it."""

from __future__ import annotations

import re

from starlette.testclient import TestClient

from fosssim.server.app import STATIC_DIR, create_app


def test_the_install_built_the_front_end_into_the_package() -> None:
    index = STATIC_DIR / "index.html"
    assert index.is_file(), (f"{index} is missing: the build hook (hatch_build.py) did not run; "
                             "reinstall with pip install -e .")
    assets = re.findall(r'(?:src|href)="\./(assets/[^"]+)"', index.read_text())
    assert any(a.endswith(".js") for a in assets), assets
    for a in assets:
        assert (STATIC_DIR / a).is_file(), f"index.html names {a}, which is not in the package"


def test_the_default_app_serves_the_page_and_its_assets() -> None:
    with TestClient(create_app(None)) as c:
        page = c.get("/")
        assert page.status_code == 200 and "<title>fosssim</title>" in page.text
        for a in re.findall(r'(?:src|href)="\./(assets/[^"]+)"', page.text):
            r = c.get("/" + a)
            assert r.status_code == 200 and r.content, a
