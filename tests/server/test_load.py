"""20 tabs running users' code at once on a real ``fosssim serve``: all of them progress.

The server runs in a subprocess, as a user starts it; 20 WebSocket clients (asyncio,
``websockets``) each load the spring scene, send a per-instance spring force and play
for RUN_SECONDS. Every session must receive frames with increasing steps; the frame
rate of each is printed (a table: how the machine shares its cores), not asserted
beyond being positive. When the clients close, their workers end; when the server
ends, so do the spares.
"""

from __future__ import annotations

import asyncio
import json
import os
import signal
import socket
import struct
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from fosssim import examples
from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from fosssim.sandbox import worker_pids
from fosssim.server import protocol as P
from sandbox.procs import wait_no_workers

websockets = pytest.importorskip("websockets")

SESSIONS = 20
RUN_SECONDS = 10.0
SPARES = 2

# The whole spring of the course, one instance at a time (the README's worked example).
CODE = examples.source("spring.py")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Tally:
    """What one client saw while playing."""

    steps: list[int] = field(default_factory=list)
    errors: list[Any] = field(default_factory=list)
    started: float = 0.0
    ended: float = 0.0

    @property
    def fps(self) -> float:
        return len(self.steps) / max(self.ended - self.started, 1e-9)


async def _json(ws: Any, kind: str) -> dict[str, Any]:
    """The next JSON message of ``kind`` (frames and output before it are skipped)."""
    while True:
        m = await asyncio.wait_for(ws.recv(), 90)
        if isinstance(m, str):
            msg = json.loads(m)
            if msg["type"] == kind:
                return msg
            assert msg["type"] in ("output", "loaded", "state"), msg


async def client(url: str, tally: Tally, go: "_Counting") -> None:
    async with websockets.connect(url, compression=None, max_size=None) as ws:
        await ws.send(json.dumps({"type": "load", "scene": scene_to_dict(load_demo("spring"))}))
        await _json(ws, "state")
        await ws.send(json.dumps({"type": "code", "source": CODE, "id": 1}))
        loaded = await _json(ws, "code_loaded")
        assert loaded["replaced"] == ["springforce"]
        await _json(ws, "state")  # the scene again, with the code's force: paused at 0
        await go.wait()  # every client plays at the same time
        await ws.send(json.dumps({"type": "play"}))
        tally.started = time.monotonic()
        end = tally.started + RUN_SECONDS
        while (left := end - time.monotonic()) > 0:
            try:
                m = await asyncio.wait_for(ws.recv(), left)
            except asyncio.TimeoutError:
                break
            if isinstance(m, bytes):
                tally.steps.append(struct.unpack_from(P.FRAME_HEADER_FORMAT, m, 0)[1])
            else:
                msg = json.loads(m)
                if msg["type"] in ("code_error", "error"):
                    tally.errors.append(msg)
        tally.ended = time.monotonic()


def _worker_children(pid: int) -> int:
    """Workers started by the server ``pid`` (bubblewrap's outer process of each)."""
    n = 0
    for w in worker_pids():
        try:
            if int(Path(f"/proc/{w}/stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                n += 1
        except (OSError, ValueError, IndexError):
            pass
    return n


@pytest.mark.slow
def test_twenty_sessions_running_user_code(tmp_path: Path) -> None:
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    port = free_port()
    env = {**os.environ, "TMPDIR": str(tmp)}  # the workers' folders: found again below
    server = subprocess.Popen(
        [sys.executable, "-c", "import sys; from fosssim.cli import main; sys.exit(main())", "serve", str(tmp_path), "--no-browser",
         "--host", "127.0.0.1", "--port", str(port), "--spare-workers", str(SPARES)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    t0 = time.monotonic()
    try:
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/info", timeout=2) as r:
                    assert json.load(r)["sandbox"]["enabled"] is True
                break
            except OSError:
                assert server.poll() is None, server.stdout.read().decode() if server.stdout else ""
                assert time.monotonic() - t0 < 30, "the server did not start"
                time.sleep(0.1)
        tallies = asyncio.run(_run(f"ws://127.0.0.1:{port}{P.WS_PATH}"))

        print(f"\n{SESSIONS} sessions, {RUN_SECONDS:g} s each, user code in sandboxed workers:")
        print(f"{'session':>8} {'frames':>7} {'first':>6} {'last':>6} {'fps':>7}")
        for k, t in enumerate(tallies):
            first, last = (t.steps[0], t.steps[-1]) if t.steps else (0, 0)
            print(f"{k:>8} {len(t.steps):>7} {first:>6} {last:>6} {t.fps:>7.1f}")
        total = sum(len(t.steps) for t in tallies)
        print(f"{'all':>8} {total:>7} {'':>6} {'':>6} {total / RUN_SECONDS:>7.1f}")

        for k, t in enumerate(tallies):
            assert not t.errors, (k, t.errors)
            assert len(t.steps) >= 2 and t.fps > 0, k
            assert t.steps == sorted(t.steps) and t.steps[-1] > t.steps[0], k

        # The clients are gone: their workers end; the spares stay for the next tab.
        deadline = time.monotonic() + 10
        while _worker_children(server.pid) > SPARES and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _worker_children(server.pid) <= SPARES
    finally:
        if server.poll() is None:
            os.killpg(server.pid, signal.SIGINT)
            try:
                server.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(server.pid, signal.SIGKILL)
                server.wait(5)
    assert wait_no_workers(str(tmp)) == []
    # A guard against a hang, not a speed goal: twenty sandboxed workers start on two cores,
    # which took 50-60 s on a busy day.
    assert time.monotonic() - t0 < 150


async def _run(url: str) -> list[Tally]:
    tallies = [Tally() for _ in range(SESSIONS)]
    loaded = asyncio.Semaphore(0)
    go = asyncio.Event()

    async def one(t: Tally) -> None:
        await client(url, t, _Counting(go, loaded))

    tasks = [asyncio.create_task(one(t)) for t in tallies]
    for _ in range(SESSIONS):
        waiter = asyncio.create_task(loaded.acquire())
        done, _ = await asyncio.wait({waiter, *tasks}, return_when=asyncio.FIRST_COMPLETED)
        if waiter not in done:  # a client ended before loading: its error is raised below
            waiter.cancel()
            break
    go.set()
    await asyncio.gather(*tasks)
    return tallies


class _Counting:
    """The `go` event as a client sees it: waiting on it counts the client as loaded."""

    def __init__(self, go: asyncio.Event, loaded: asyncio.Semaphore):
        self.go, self.loaded = go, loaded

    async def wait(self) -> None:
        self.loaded.release()
        await self.go.wait()
