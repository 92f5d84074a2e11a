"""The HTTP API against bad requests: each answered with a 4xx and ``{"problems": [...]}``,
never a 500 or plain text; no request can make the server exhaust the machine."""

from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from starlette.testclient import TestClient

from fosssim.server.app import create_app

_XML = ('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.01"/>'
        '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/>'
        '<particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/>{}</scene>')
DEEP = "[" * 100_000 + "]" * 100_000
LONG = "a" * 300


def _problems(r: Any, status: int) -> list[dict[str, Any]]:
    assert r.status_code == status, (r.status_code, r.text[:300])
    assert r.headers["content-type"].startswith("application/json"), r.text[:300]
    problems = r.json()["problems"]
    assert problems and all(p["message"] for p in problems)
    return problems


@pytest.mark.parametrize("text, attribute, words", [
    ('<edge i="0" j="inf"/>', "j", "finite"),
    ('<edge i="0" j="1e400"/>', "j", "too large"),
    ('<edge i="0" j="1"/><springforce edge="-inf" k="1" l0="1"/>', "edge", "finite"),
    ('<edge i="0" j="1_000"/>', "j", "'_'"),
    ('<edge i="0" j="\uff11"/>', "j", "ASCII"),
])
def test_parse_of_bad_numbers_names_the_attribute(client: TestClient, text: str, attribute: str,
                                                  words: str) -> None:
    r = client.post("/api/parse", json={"text": _XML.format(text), "format": "xml"})
    problems = _problems(r, 422)
    assert any(p["attribute"] == attribute and words in p["message"] and p["line"] == 1
               for p in problems), problems


@pytest.mark.parametrize("method, url, body", [
    ("post", "/api/parse", {"text": DEEP, "format": "json"}),
    ("post", "/api/parse", {"text": '{"a":' * 50_000 + "1" + "}" * 50_000, "format": "json"}),
    ("post", "/api/parse", {"text": '{"duration": ' + "9" * 5000 + "}", "format": "json"}),
    ("post", "/api/export", DEEP),
    ("put", "/api/scenes/deep.json", DEEP),
    ("post", "/api/mesh", DEEP),
    ("post", "/api/mesh", "[" * 1000),
    ("post", "/api/parse", "{not json"),
])
def test_malformed_and_deep_bodies_are_4xx_with_problems(client: TestClient, method: str, url: str,
                                                         body: Any) -> None:
    if isinstance(body, str):
        r = client.request(method.upper(), url, content=body,
                           headers={"content-type": "application/json"})
    else:
        r = client.request(method.upper(), url, json=body)
    assert 400 <= r.status_code < 500, (r.status_code, r.text[:300])
    _problems(r, r.status_code)


@pytest.mark.parametrize("name", [LONG + ".xml", f"{LONG}/{LONG}.json", "a/" * 600 + "x.xml",
                                  "\u00e9" * 200 + ".xml"])
def test_over_long_names_are_refused_with_a_reason(client: TestClient, name: str) -> None:
    for r in (client.get(f"/api/scenes/{name}"),
              client.put(f"/api/scenes/{name}", json={"scene": {}, "format": name.rsplit(".")[-1]}),
              client.get(f"/api/code/{name}.py"),
              client.put(f"/api/code/{name}.py", json={"name": "x.py", "source": ""})):
        problems = _problems(r, 400)
        assert "at most" in problems[0]["message"]


def test_a_body_over_the_limit_is_refused_and_nothing_written(client: TestClient,
                                                             workspace: Path) -> None:
    big = {"scene": {"description": "x" * (41 * 2**20)}, "format": "json"}
    r = client.put("/api/scenes/big.json", json=big)
    problems = _problems(r, 413)
    assert "the limit is 41,943,040 bytes (40 MiB)" in problems[0]["message"]
    assert "--max-body" in problems[0]["message"]
    assert not (workspace / "big.json").exists()


def test_the_body_limit_counts_chunked_bodies_and_is_configurable(workspace: Path) -> None:
    app = create_app(workspace, static_dir=workspace / "none", max_body=1000)
    with TestClient(app) as c:
        chunks = (b'{"text": "' + b"x" * 600, b"y" * 600 + b'", "format": "xml"}')
        r = c.post("/api/parse", content=iter(chunks), headers={"content-type": "application/json"})
        assert "the limit is 1,000 bytes" in _problems(r, 413)[0]["message"]
        r = c.post("/api/parse", json={"text": "<scene/>", "format": "xml"})
        assert r.status_code == 422  # small bodies pass


@pytest.mark.parametrize("body, field", [
    ({"shape": "polygon", "points": [[0, 0], [1, 0], [1, 1]], "spacing": 1e-5}, "spacing"),
    ({"shape": "disc", "radius": 1, "rings": 2000}, "rings"),
    ({"shape": "rod", "points": [[0, 0], [1, 0]], "segments": 10_000_000}, "segments"),
    ({"shape": "rectangle", "nx": 100_000, "ny": 100_000}, "nx"),
    ({"shape": "polygon", "points": [[i, (i % 2) * 1e-3] for i in range(5000)] + [[0, 5]],
      "spacing": 0.5}, "points"),
])
def test_mesh_requests_over_the_limit_are_refused_at_once(client: TestClient, body: dict[str, Any],
                                                          field: str) -> None:
    t0 = time.perf_counter()
    problems = _problems(client.post("/api/mesh", json=body), 422)
    assert time.perf_counter() - t0 < 2
    assert problems[0]["attribute"] == field
    assert "the limit is" in problems[0]["message"] or "at most" in problems[0]["message"]


def test_the_mesh_limit_is_configurable(workspace: Path) -> None:
    app = create_app(workspace, static_dir=workspace / "none", max_particles=10)
    with TestClient(app) as c:
        r = c.post("/api/mesh", json={"shape": "disc", "radius": 1, "rings": 2})
        assert "would make 19 particles; the limit is 10" in _problems(r, 422)[0]["message"]


async def _call_and_leave(app: FastAPI, body: dict[str, Any], leave_after: float) -> float:
    """POST /api/mesh, the client hanging up ``leave_after`` s later; seconds until the app returns."""
    data = json.dumps(body).encode()
    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": "POST",
             "scheme": "http", "path": "/api/mesh", "raw_path": b"/api/mesh", "query_string": b"",
             "root_path": "", "server": ("test", 80), "client": ("test", 1),
             "headers": [(b"content-type", b"application/json"),
                         (b"content-length", str(len(data)).encode())]}
    start = time.monotonic()
    sent = False

    async def receive() -> dict[str, Any]:
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": data, "more_body": False}
        while time.monotonic() - start < leave_after:
            await asyncio.sleep(0.01)
        return {"type": "http.disconnect"}

    async def send(message: dict[str, Any]) -> None:
        pass

    await app(scope, receive, send)
    return time.monotonic() - start


def test_meshing_stops_when_its_client_leaves(app: FastAPI, client: TestClient) -> None:
    body = {"shape": "rectangle", "nx": 220, "ny": 200}  # 44,421 particles: several seconds
    t0 = time.perf_counter()
    assert client.post("/api/mesh", json={**body, "nx": 110, "ny": 100}).status_code == 200
    quarter = time.perf_counter() - t0  # a quarter of the work, done to the end
    took = asyncio.run(_call_and_leave(app, body, leave_after=0.3))
    assert took < 0.3 + max(1.0, quarter), (took, quarter)
