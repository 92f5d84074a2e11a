"""Run to first frame: how long a user waits after pressing Run, through the WebSocket.

    python bench/bench_sandbox.py                 # the spring demo, N=20 warm, N=10 cold
    python bench/bench_sandbox.py --scene cloth -n 10

A real server (uvicorn in a thread, per-message deflate off as ``fosssim serve`` has it)
and a WebSocket client on loopback. Rows:
- baseline: ``load`` of the scene with the built-ins to its frame 0 (no sandbox at all).
- warm: ``code`` (a per-instance spring replacing the built-in) on a session with the scene
  loaded, to frame 0 of the new run, with a ready worker waiting in the pool (the pool
  refills between repetitions, as it does between presses of Run).
- cold: the same with no spare worker: the press starts a worker (Python, numpy, fosssim).
The goal is a warm run to first frame under 200 ms.
"""

from __future__ import annotations

import argparse
import json
import select
import socket
import statistics
import threading
import time
from typing import Any

import uvicorn
from websockets.sync.client import ClientConnection, connect

from fosssim import examples
from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from fosssim.sandbox import Limits, describe
from fosssim.server import protocol as P
from fosssim.server.app import create_app

GOAL_MS = 200.0
# The whole spring of the course, one instance at a time (the README's worked example).
CODE = examples.source("spring.py")


class Server:
    """``create_app`` under uvicorn in a thread, on a free loopback port."""

    def __init__(self, spare: int):
        self.app = create_app(None, limits=Limits(), spare_workers=spare, prestart=True)
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        self.port = sock.getsockname()[1]
        self.sock = sock
        config = uvicorn.Config(self.app, log_level="warning", ws_per_message_deflate=False,
                                ws_max_size=256 * 2**20, lifespan="on")
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [sock]},
                                       daemon=True)
        self.thread.start()
        while not self.server.started:
            time.sleep(0.01)

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self.port}{P.WS_PATH}"

    def wait_warm(self, timeout: float = 60.0) -> None:
        """Until every spare worker has said it is ready (its imports done)."""
        pool = self.app.state.pool.pool
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            spares = list(pool._spare)
            if len(spares) >= pool.spare_count and all(
                    w.ready or select.select([w._from_child], [], [], 0)[0] for w in spares):
                return
            time.sleep(0.02)
        raise TimeoutError("the pool's spare workers did not start")

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(30)


def until_frame(ws: ClientConnection) -> dict[str, Any]:
    """Messages up to the first binary frame; the last JSON one seen (code_error fails)."""
    last: dict[str, Any] = {}
    while True:
        m = ws.recv(timeout=120)
        if isinstance(m, bytes):
            return last
        last = json.loads(m)
        if last["type"] in ("code_error", "error", "problems"):
            raise RuntimeError(f"the server answered {last}")


def drain_state(ws: ClientConnection) -> None:
    m = json.loads(ws.recv(timeout=30))
    assert m["type"] == "state", m


def measure(spare: int, scene: dict[str, Any], n: int, *, baseline: bool) -> dict[str, list[float]]:
    server = Server(spare)
    out: dict[str, list[float]] = {"baseline": [], "code": []}
    try:
        with connect(server.url, compression=None, max_size=None) as ws:
            if baseline:
                for _ in range(n):
                    t0 = time.perf_counter()
                    ws.send(json.dumps({"type": "load", "scene": scene}))
                    until_frame(ws)
                    out["baseline"].append(time.perf_counter() - t0)
                    drain_state(ws)
            else:
                ws.send(json.dumps({"type": "load", "scene": scene}))
                until_frame(ws)
                drain_state(ws)
            for k in range(n):
                if spare:
                    server.wait_warm()
                t0 = time.perf_counter()
                ws.send(json.dumps({"type": "code", "source": CODE, "id": k + 1}))
                until_frame(ws)
                out["code"].append(time.perf_counter() - t0)
                drain_state(ws)
    finally:
        server.stop()
    return out


def row(name: str, seconds: list[float]) -> float:
    ms = sorted(1000 * s for s in seconds)
    med = statistics.median(ms)
    print(f"{name:<30} {len(ms):>3} {ms[0]:>9.1f} {med:>9.1f} {ms[-1]:>9.1f}")
    return med


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="spring", help="a demo scene (default spring)")
    ap.add_argument("-n", type=int, default=20, help="repetitions of the warm rows (default 20)")
    ap.add_argument("--cold", type=int, default=10, help="repetitions of the cold row (default 10)")
    args = ap.parse_args()
    scene = scene_to_dict(load_demo(args.scene))
    layers, missing = describe()
    print(f"scene {args.scene} ({len(scene['particles'])} particles); sandbox: "
          f"{len(layers)} layers, missing: {', '.join(missing) or 'none'}")
    print(f"{'':<30} {'N':>3} {'min ms':>9} {'median ms':>9} {'max ms':>9}")
    warm = measure(2, scene, args.n, baseline=True)
    row("baseline: load to frame 0", warm["baseline"])
    med = row("warm: code to frame 0", warm["code"])
    cold = measure(0, scene, args.cold, baseline=False)
    row("cold: code to frame 0", cold["code"])
    print(f"goal: warm median under {GOAL_MS:g} ms: {'met' if med < GOAL_MS else 'NOT met'} "
          f"({med:.1f} ms; {med - statistics.median(warm['baseline']) * 1000:+.1f} ms over the "
          "baseline)")


if __name__ == "__main__":
    main()
