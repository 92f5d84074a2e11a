"""Browser benchmark: frame times of the page while a 101x101 cloth plays.

Starts ``fosssim serve``, opens the page in headless Debian Chromium, and measures
in the page the intervals between requestAnimationFrame callbacks
(``window.__fosssim.frameTimes``) and the frames it received from the server,
first for the two-particle spring demo (the baseline, same process, same
browser), then for a cloth of 10,201 particles and 20,200 springs as the page
draws it (on a software WebGL: on the CPU, see web/src/player/raster.ts), then
for the same cloth drawn by WebGL alone (``setRaster('gpu')``), then for the cloth
between four walls (halfplanes) with a particle's path. Also times
the cloth's stepping in this process and the frames the server sends a plain
WebSocket client, to set the page's numbers against.

    .venv/bin/python bench/bench_web.py [--seconds 8] [--grid 101] [--dt 0.001]

Headless Chromium draws with SwiftShader (WebGL on the CPU) here; a desktop
browser with a GPU draws faster, so these frame times are an upper bound.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from e2e.harness import VIEWPORT, Server, launch  # noqa: E402

from fosssim.demos import cloth  # noqa: E402
from fosssim.io.json import scene_to_dict  # noqa: E402
from fosssim.scene import Halfplane, ParticlePath  # noqa: E402
from fosssim.server import protocol as P  # noqa: E402
from fosssim.server.stepping import LocalStepper  # noqa: E402


def percentile(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def measure(page: Any, seconds: float) -> dict[str, float]:
    """Frame intervals and frames received over ``seconds`` of playing."""
    page.evaluate("window.__fosssim.frameTimes.length = 0")
    f0, s0, t0 = page.evaluate("window.__fosssim.framesReceived"), \
        page.evaluate("window.__fosssim.step"), time.perf_counter()
    page.wait_for_timeout(seconds * 1000)
    times: list[float] = page.evaluate("Array.from(window.__fosssim.frameTimes)")
    f1, s1, t1 = page.evaluate("window.__fosssim.framesReceived"), \
        page.evaluate("window.__fosssim.step"), time.perf_counter()
    if len(times) < 2:
        raise RuntimeError("the page recorded no frame times: is it drawing?")
    mean = statistics.fmean(times)
    return {
        "frames drawn": len(times), "mean ms": mean, "p50 ms": percentile(times, 0.5),
        "p95 ms": percentile(times, 0.95), "p99 ms": percentile(times, 0.99),
        "max ms": max(times), "page fps": 1000.0 / mean,
        "over 20 ms": sum(t > 20.0 for t in times) / len(times),
        "frames recv/s": (f1 - f0) / (t1 - t0), "steps/s": (s1 - s0) / (t1 - t0),
    }


def wait_playing(page: Any, n: int, timeout_s: float = 600.0, also: str = "true") -> None:
    """Until the page shows frames of an ``n``-particle scene (for which the JavaScript
    condition ``also`` holds) past step 0 and more arrive."""
    opts = {"timeout": timeout_s * 1000, "polling": 250}
    page.wait_for_function(
        f"window.__fosssim && window.__fosssim.ready && window.__fosssim.positions().length === {2 * n}"
        f" && window.__fosssim.step > 0 && ({also})", **opts)
    start = page.evaluate("window.__fosssim.framesReceived")
    page.wait_for_function(f"window.__fosssim.framesReceived > {start + 10}", **opts)


def stepping_rate(scene: Any, steps: int = 100) -> float:
    """Steps per second of the server's own stepper (a step and its frame), in this process."""
    stepper = LocalStepper(scene)
    stepper.advance(1, 1)
    t0 = time.perf_counter()
    stepper.advance(steps, 1)
    return steps / (time.perf_counter() - t0)


def socket_rate(url: str, scene: Any, fps: float, seconds: float) -> float:
    """Frames per second the server sends one plain WebSocket client playing ``scene``."""
    from websockets.sync.client import connect
    with connect(url.replace("http", "ws", 1) + P.WS_PATH.lstrip("/"), compression=None,
                 max_size=None) as ws:
        ws.send(json.dumps({"type": "load", "scene": scene_to_dict(scene)}))
        while not isinstance(ws.recv(), bytes):  # `loaded`, then frame 0
            pass
        ws.send(json.dumps({"type": "rate", "fps": fps}))
        ws.send(json.dumps({"type": "play"}))
        frames, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            if isinstance(ws.recv(timeout=30), bytes):
                frames += 1
        return frames / (time.perf_counter() - t0)


def boxed(scene: Any) -> Any:
    """``scene`` between four halfplanes just outside its particles, with particle 0's path."""
    xs = [p.px for p in scene.particles]
    ys = [p.py for p in scene.particles]
    pad = 0.25 * (max(xs) - min(xs))
    walls = [Halfplane(px=min(xs) - pad, py=0, nx=1, ny=0), Halfplane(px=max(xs) + pad, py=0, nx=-1, ny=0),
             Halfplane(px=0, py=min(ys) - 4 * pad, nx=0, ny=1), Halfplane(px=0, py=max(ys) + pad, nx=0, ny=-1)]
    path = ParticlePath(i=len(scene.particles) - 1, duration=scene.duration, r=0.0, g=0.6, b=0.0)
    return scene.model_copy(update={"halfplanes": walls, "particlepaths": [path]})


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=8.0, help="measuring time per scene")
    ap.add_argument("--grid", type=int, default=101, help="cloth size (grid x grid particles)")
    ap.add_argument("--dt", type=float, default=0.001, help="cloth time step")
    args = ap.parse_args()

    from threadpoolctl import threadpool_limits
    threadpool_limits(1, user_api="blas")  # as the server does (fosssim serve)
    big = cloth(g=args.grid, shear=False, integrator="symplectic-euler", dt=args.dt)
    big = big.model_copy(update={"duration": 1000.0})
    n, springs = len(big.particles), len(big.forces) - 1
    rate = stepping_rate(big)

    rows: list[tuple[str, dict[str, float]]] = []
    with tempfile.TemporaryDirectory() as tmp, launch() as browser:
        server = Server(None, Path(tmp) / "serve.log")
        try:
            socket_rates = {fps: socket_rate(server.url, big, fps, args.seconds)
                            for fps in (P.RATE_DEFAULT, P.RATE_MAX)}
            page = browser.new_page(viewport=VIEWPORT)
            page.goto(server.url)
            wait_playing(page, 2)
            rows.append(("spring demo (baseline)", measure(page, args.seconds)))
            t0 = time.perf_counter()
            # As JSON text: Playwright's serialisation of a 4 MB object argument takes ~35 s.
            page.evaluate("t => window.__fosssim.loadScene(JSON.parse(t), true)",
                          json.dumps(scene_to_dict(big)))
            wait_playing(page, n)
            load_s = time.perf_counter() - t0
            rows.append((f"cloth {args.grid}x{args.grid}", measure(page, args.seconds)))
            raster = page.evaluate("window.__fosssim.raster")
            # The same cloth with every primitive drawn by WebGL (no CPU pixel layer).
            page.evaluate("window.__fosssim.setRaster('gpu')")
            page.wait_for_timeout(500)
            rows.append(("cloth, WebGL only", measure(page, args.seconds)))
            # The cloth between four walls, a corner's path drawn: all still on the CPU canvas.
            page.evaluate("window.__fosssim.setRaster('auto')")
            page.evaluate("t => window.__fosssim.loadScene(JSON.parse(t), true)",
                          json.dumps(scene_to_dict(boxed(big))))
            wait_playing(page, n, also="window.__fosssim.scene.halfplanes.length === 4")
            rows.append(("cloth, walls and a path", measure(page, args.seconds)))
            boxed_raster = page.evaluate("window.__fosssim.raster")
        finally:
            server.stop()

    keys = list(rows[0][1])
    print(f"cloth: {n} particles, {springs} springs, symplectic Euler dt={args.dt}; "
          f"{args.seconds:g} s measured per scene; headless Chromium {VIEWPORT['width']}x"
          f"{VIEWPORT['height']}")
    print(f"{'':24}" + "".join(f"{k:>14}" for k in keys))
    for name, r in rows:
        print(f"{name:24}" + "".join(
            f"{r[k]:>14.1%}" if k == "over 20 ms" else f"{r[k]:>14.2f}" for k in keys))
    base, cl, gl, bx = rows[0][1], rows[1][1], rows[2][1], rows[3][1]
    for name, r in (("ratio cloth / baseline", cl), ("ratio WebGL / baseline", gl),
                    ("ratio walls / baseline", bx)):
        print(f"{name:24}" + "".join(
            f"{(r[k] / base[k] if base[k] else float('nan')):>14.2f}" for k in keys))
    print(f"cloth, walls and a path: whole picture on the CPU canvas: {boxed_raster['cpuCanvas']}")
    print(f"WebGL: {raster['renderer']} (software: {raster['software']}); the cloth's thin edges "
          f"{'and' if raster['cpuDiscs'] else 'but not'} small discs drawn on the CPU: "
          f"{raster['cpuEdges']}/{raster['cpuDiscs']}, whole picture on the CPU canvas: "
          f"{raster['cpuCanvas']}")
    print(f"cloth load (send, compile, first frames): {load_s:.2f} s")
    print(f"cloth stepping (a step and its frame) in this process: {rate:.1f} steps/s")
    for fps, r in socket_rates.items():
        print(f"server -> a plain WebSocket client, rate {fps:g} fps, 1 step per frame: "
              f"{r:.1f} frames/s ({r / min(fps, rate):.2f} of min(rate, in-process stepping))")
    print(f"server -> the page: {cl['frames recv/s']:.1f} frames/s "
          f"({cl['frames recv/s'] / min(P.RATE_DEFAULT, rate):.2f} of min(60, in-process stepping))")
    return 0


if __name__ == "__main__":
    sys.exit(main())
