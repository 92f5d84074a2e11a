"""The mesher's size limit, under a memory bound: every request is refused before it allocates.

The requests below would each take gigabytes (up to 86 GB) if they were meshed. They run in
a child process whose address space is capped (RLIMIT_AS), so a request that started to
allocate would die there with a MemoryError instead of taking the machine down.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from fosssim import mesh
from fosssim.scene import SceneError

_CHILD = textwrap.dedent("""
    import resource, sys, time
    cap = 1536 * 2**20  # numpy, scipy, pydantic and fastapi fit in far less
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    from starlette.testclient import TestClient
    from fosssim import mesh
    from fosssim.scene import SceneError
    from fosssim.server.app import create_app

    calls = [
        lambda: mesh.polygon([(0, 0), (3, 0), (3, 2), (0, 2)], 1e-5),
        lambda: mesh.disc(1.0, 2000),
        lambda: mesh.rod([(0, 0), (2, 0)], segments=10**7),
        lambda: mesh.rectangle((1, 1), (10**6, 10**6)),
    ]
    for call in calls:
        t0 = time.perf_counter()
        try:
            call()
        except SceneError as exc:
            assert "the limit is" in str(exc), exc
        else:
            sys.exit("meshed a body over the limit")
        assert time.perf_counter() - t0 < 1, "the refusal came after work"
    bodies = [
        {"shape": "polygon", "points": [[0, 0], [3, 0], [3, 2], [0, 2]], "spacing": 1e-5},
        {"shape": "disc", "rings": 2000},
        {"shape": "rod", "points": [[0, 0], [2, 0]], "segments": 10**7},
    ]
    with TestClient(create_app(None)) as client:
        for body in bodies * 4:  # four at a time reached 20 GB before the limit
            r = client.post("/api/mesh", json=body)
            assert r.status_code == 422, (r.status_code, r.text[:200])
        # the biggest body allowed is still made under the cap
        r = client.post("/api/mesh", json={"shape": "rectangle", "nx": 150, "ny": 100})
        assert r.status_code == 200, r.text[:200]
    print("refused")
""")


def test_huge_meshes_are_refused_under_a_memory_cap() -> None:
    r = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "refused", r.stderr[-2000:]


@pytest.mark.parametrize("call, attribute", [
    (lambda: mesh.rectangle((1, 1), (float("inf"), 2)), "cells"),
    (lambda: mesh.disc(1.0, float("nan")), "rings"),
    (lambda: mesh.rod([(0, 0), (1, 0)], segments=float("inf")), "segments"),
    (lambda: mesh.rod([(float(i), 0.0) for i in range(60_000)]), "points"),
    (lambda: mesh.polygon([(0, 0), (1e308, 0), (1e308, 1e308), (0, 1e308)], 1e-300), "spacing"),
])
def test_sizes_that_are_not_numbers_are_refused(call, attribute: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SceneError) as info:
        call()
    assert info.value.problems[0].attribute == attribute


def test_meshing_stops_when_cancelled() -> None:
    import threading
    import time

    event = threading.Event()
    threading.Timer(0.2, event.set).start()
    t0 = time.perf_counter()
    with pytest.raises(mesh.Cancelled), mesh.cancel_when(event):
        mesh.rectangle((1, 1), (220, 200))
    assert time.perf_counter() - t0 < 2
    mesh.rectangle((1, 1), (2, 2))  # outside the block nothing is cancelled
