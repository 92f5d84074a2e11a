"""Browser benchmark: frame times of the page while a 101x101 cloth plays.

Starts ``fosssim serve``, opens the page in headless Debian Chromium, and measures
in the page the intervals between requestAnimationFrame callbacks
(``window.__fosssim.frameTimes``) and the frames it received from the server,
first for the two-particle spring demo (the baseline, same process, same
browser), then for a cloth of 10,201 particles and 20,200 springs as the page
draws it (on a software WebGL: on the CPU, see web/src/player/raster.ts; a big
scene's picture painted in a worker, see web/src/player/painter.ts), then for the
same cloth painted on the page's main thread (``setOffThread('off')``), then
for the same cloth drawn by WebGL alone (``setRaster('gpu')``), then for the cloth
between four walls (halfplanes) with a particle's path. Also times
the cloth's stepping in this process and the frames the server sends a plain
WebSocket client, to set the page's numbers against.

    .venv/bin/python bench/bench_web.py [--seconds 8] [--grid 101] [--dt 0.001]
        [--small-grid 101] [--profile] [--trace]

``--profile`` samples the page's main thread with V8's profiler (the hottest functions);
``--trace`` traces the browser and prints the CPU time of each of its threads per frame (on
a machine shared with other work the wall-clock figures count the time the page waited for a
core; CPU time does not). The figures of the target row are those of the big cloth
(``--grid 317 --dt 0.0001``: 100,489 particles, frames of 16-bit positions, see
``server/protocol.py``), printed last with the load average.

Headless Chromium draws with SwiftShader (WebGL on the CPU) here; a desktop
browser with a GPU draws faster, so these frame times are an upper bound.
"""

from __future__ import annotations

import argparse
import json
import os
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


# What the page counts, read at once (one round trip, so the counts belong together).
_COUNTS = ("() => { const f = window.__fosssim; return [f.framesReceived, f.framesShown, f.step, "
           "f.frames, performance.now()]; }")


def measure(page: Any, seconds: float) -> tuple[dict[str, float], dict[str, float]]:
    """Frame intervals, frames received and frames shown over ``seconds`` of playing, and
    the page's main-thread milliseconds per second in each phase (``player/perf.ts``).

    "new frames shown/s" counts the pictures of a frame other than the one shown before that
    reached the canvas (painted in the worker: when its picture came back): frames of the
    simulation that reached the screen. "frames recv/s" counts
    the frames the page took into its store (every one of them is drawable: the timeline
    reaches it)."""
    page.evaluate("window.__fosssim.frameTimes.length = 0; window.__fosssim.resetPerf()")
    (f0, n0, s0, k0, p0), t0 = page.evaluate(_COUNTS), time.perf_counter()
    page.wait_for_timeout(seconds * 1000)
    times: list[float] = page.evaluate("Array.from(window.__fosssim.frameTimes)")
    perf: dict[str, list[float]] = page.evaluate("window.__fosssim.perf")
    (f1, n1, s1, k1, p1), t1 = page.evaluate(_COUNTS), time.perf_counter()
    if len(times) < 2:
        raise RuntimeError("the page recorded no frame times: is it drawing?")
    mean = statistics.fmean(times)
    page_s = (p1 - p0) / 1000.0
    row = {
        "frames drawn": len(times), "mean ms": mean, "p50 ms": percentile(times, 0.5),
        "p95 ms": percentile(times, 0.95), "p99 ms": percentile(times, 0.99),
        "max ms": max(times), "page fps": 1000.0 / mean,
        "over 20 ms": sum(t > 20.0 for t in times) / len(times),
        "frames recv/s": (f1 - f0) / (t1 - t0),
        "new shown/s": (n1 - n0) / (t1 - t0), "steps/s": (s1 - s0) / (t1 - t0),
    }
    phases = {name: ms / page_s for name, (ms, _calls) in perf.items()}
    phases["message calls/s"] = perf["message"][1] / page_s
    return row, phases


def profile(page: Any, seconds: float, top: int = 18) -> list[tuple[str, float, float]]:
    """The page's main thread sampled by V8's profiler (CDP) over ``seconds``: the ``top``
    functions by self time, as (name at url:line, self ms per s, total ms per s)."""
    cdp = page.context.new_cdp_session(page)
    cdp.send("Profiler.enable")
    cdp.send("Profiler.setSamplingInterval", {"interval": 250})  # microseconds
    cdp.send("Profiler.start")
    page.wait_for_timeout(seconds * 1000)
    prof = cdp.send("Profiler.stop")["profile"]
    cdp.detach()
    nodes = {nd["id"]: nd for nd in prof["nodes"]}
    parent: dict[int, int] = {}
    for nd in prof["nodes"]:
        for c in nd.get("children", []):
            parent[c] = nd["id"]

    def name(nid: int) -> str:
        cf = nodes[nid]["callFrame"]
        where = cf["url"].rsplit("/", 1)[-1]
        return f"{cf['functionName'] or '(anonymous)'} {where}:{cf['lineNumber'] + 1}" if where \
            else cf["functionName"] or "(anonymous)"

    self_ms: dict[str, float] = {}
    total_ms: dict[str, float] = {}
    span = (prof["endTime"] - prof["startTime"]) / 1e6  # s
    for nid, dt in zip(prof["samples"], prof["timeDeltas"]):
        ms = dt / 1000.0
        self_ms[name(nid)] = self_ms.get(name(nid), 0.0) + ms
        seen: set[str] = set()
        k: int | None = nid
        while k is not None:  # each function once per sample, however deep it recurses
            nm = name(k)
            if nm not in seen:
                seen.add(nm)
                total_ms[nm] = total_ms.get(nm, 0.0) + ms
            k = parent.get(k)
    ranked = sorted(self_ms, key=lambda k: -self_ms[k])[:top]
    return [(k, self_ms[k] / span, total_ms[k] / span) for k in ranked]


# Trace categories whose events carry thread CPU time ("tdur") on the threads that matter.
_TRACE_CATEGORIES = ["devtools.timeline", "v8", "blink", "cc", "toplevel", "viz", "gpu"]


def thread_cpu(browser: Any, page: Any, seconds: float, top: int = 10) -> dict[str, Any]:
    """CPU time by thread of every Chromium process while the page plays, from a trace:
    ``{"received/s", "shown/s", "threads": [(process/thread, cpu ms per s, wall ms per s)],
    "main": [(event, self cpu ms per s)], "browser": [...]}`` (main: the page's main thread,
    browser: the browser process's, by event).

    Wall time counts the time a thread was preempted by other processes too; CPU time does
    not: on a machine shared with other work, CPU time per frame is what the same frame costs
    a thread that has a core to itself."""
    browser.start_tracing(page=page, categories=_TRACE_CATEGORIES)
    (f0, n0, *_), t0 = page.evaluate(_COUNTS), time.perf_counter()
    page.wait_for_timeout(seconds * 1000)
    (f1, n1, *_), t1 = page.evaluate(_COUNTS), time.perf_counter()
    raw = json.loads(browser.stop_tracing())
    events = raw["traceEvents"] if isinstance(raw, dict) else raw
    threads: dict[tuple[int, int], str] = {}
    procs: dict[int, str] = {}
    for e in events:
        if e.get("ph") == "M" and e.get("name") == "thread_name":
            threads[(e["pid"], e["tid"])] = e["args"]["name"]
        elif e.get("ph") == "M" and e.get("name") == "process_name":
            procs[e["pid"]] = e["args"]["name"]
    by_thread: dict[tuple[int, int], list[dict[str, Any]]] = {}
    for e in events:
        if e.get("ph") == "X" and "dur" in e:
            by_thread.setdefault((e["pid"], e["tid"]), []).append(e)
    span = t1 - t0
    rows: list[tuple[str, float, float]] = []
    # The busiest thread of each name: the page's main thread, the browser process's.
    busiest: dict[str, tuple[float, dict[str, float]]] = {}
    for key, evs in by_thread.items():
        cpu, wall, self_cpu = _thread_times(evs)
        name = f"{procs.get(key[0], key[0])}/{threads.get(key, '?')}"
        rows.append((name, cpu / span, wall / span))
        thread = threads.get(key, "?")
        if cpu > busiest.get(thread, (-1.0, {}))[0]:
            busiest[thread] = (cpu, {k: v / span for k, v in self_cpu.items()})
    rows.sort(key=lambda r: -r[1])

    def ranked(thread: str) -> list[tuple[str, float]]:
        return sorted(busiest.get(thread, (0.0, {}))[1].items(), key=lambda kv: -kv[1])[:top]

    return {"received/s": (f1 - f0) / span, "shown/s": (n1 - n0) / span, "threads": rows[:top],
            "main": ranked("CrRendererMain"), "browser": ranked("CrBrowserMain")}


def _thread_times(evs: list[dict[str, Any]]) -> tuple[float, float, dict[str, float]]:
    """Top-level CPU and wall ms of one thread's complete events, and each event name's
    self CPU ms (its own less that of the events nested in it)."""
    evs.sort(key=lambda e: (e["ts"], -e["dur"]))
    cpu = wall = 0.0
    end = -1.0
    self_cpu: dict[str, float] = {}
    stack: list[dict[str, Any]] = []
    for e in evs:
        while stack and stack[-1]["ts"] + stack[-1]["dur"] <= e["ts"]:
            stack.pop()
        td = e.get("tdur", 0) / 1000.0
        if stack:
            parent = stack[-1]["name"]
            self_cpu[parent] = self_cpu.get(parent, 0.0) - td
        if e["ts"] >= end:  # not inside the last top-level event
            cpu += td
            wall += e["dur"] / 1000.0
            end = e["ts"] + e["dur"]
        self_cpu[e["name"]] = self_cpu.get(e["name"], 0.0) + td
        stack.append(e)
    return cpu, wall, self_cpu


def wait_playing(page: Any, n: int, timeout_s: float = 600.0, also: str = "true") -> None:
    """Until the page shows frames of an ``n``-particle scene (for which the JavaScript
    condition ``also`` holds) past step 0 and more arrive."""
    opts = {"timeout": timeout_s * 1000, "polling": 250}
    page.wait_for_function(
        f"window.__fosssim && window.__fosssim.ready && window.__fosssim.positions().length === {2 * n}"
        f" && window.__fosssim.step > 0 && ({also})", **opts)
    start = page.evaluate("window.__fosssim.framesReceived")
    page.wait_for_function(f"window.__fosssim.framesReceived > {start + 10}", **opts)


def stepping_rate(scene: Any, steps: int = 100) -> tuple[float, int]:
    """Steps per second of the server's own stepper (a step and its frame), in this process,
    and the bytes of one frame as the server sends it."""
    stepper = LocalStepper(scene)
    size = len(stepper.advance(1, 1)[-1])
    t0 = time.perf_counter()
    stepper.advance(steps, 1)
    return steps / (time.perf_counter() - t0), size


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


TARGET_FPS = 30.0  # the speed target's row: frames/s received and drawn for the big cloth


def load(page: Any, scene: Any, n: int, also: str = "true") -> float:
    """Seconds from handing the page ``scene`` to its playing (frames past step 0 arriving)."""
    t0 = time.perf_counter()
    # As JSON text: Playwright's serialisation of a 4 MB object argument takes ~35 s.
    page.evaluate("t => window.__fosssim.loadScene(JSON.parse(t), true)", json.dumps(scene_to_dict(scene)))
    wait_playing(page, n, also=also)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=8.0, help="measuring time per scene")
    ap.add_argument("--grid", type=int, default=101, help="cloth size (grid x grid particles)")
    ap.add_argument("--dt", type=float, default=0.001, help="cloth time step")
    ap.add_argument("--small-grid", type=int, default=101,
                    help="also measure this smaller cloth (dt 0.001) when --grid differs (0: no)")
    ap.add_argument("--profile", action="store_true",
                    help="also sample the page's main thread (V8 profiler) while the big cloth plays")
    ap.add_argument("--trace", action="store_true",
                    help="also trace the browser while the big cloth plays: CPU time per thread "
                         "and per frame (what a frame costs on a machine not shared with others)")
    args = ap.parse_args()

    load_start = os.getloadavg()
    from threadpoolctl import threadpool_limits
    threadpool_limits(1, user_api="blas")  # as the server does (fosssim serve)
    big = cloth(g=args.grid, shear=False, integrator="symplectic-euler", dt=args.dt)
    big = big.model_copy(update={"duration": 1000.0})
    n, springs = len(big.particles), len(big.forces) - 1
    rate, frame_bytes = stepping_rate(big)
    small = None
    if args.small_grid and args.small_grid != args.grid:
        small = cloth(g=args.small_grid, shear=False, integrator="symplectic-euler", dt=0.001)
        small = small.model_copy(update={"duration": 1000.0})

    rows: list[tuple[str, dict[str, float], dict[str, float]]] = []
    hot: list[tuple[str, float, float]] = []
    traced: dict[str, Any] | None = None
    loads: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp, launch() as browser:
        server = Server(None, Path(tmp) / "serve.log")
        try:
            socket_rates = {fps: socket_rate(server.url, big, fps, args.seconds)
                            for fps in (P.RATE_DEFAULT, P.RATE_MAX)}
            page = browser.new_page(viewport=VIEWPORT)
            page.goto(server.url)
            wait_playing(page, 2)
            rows.append(("spring demo (baseline)", *measure(page, args.seconds)))
            if small is not None:
                g = args.small_grid
                loads[f"cloth {g}x{g}"] = load(page, small, g * g)
                rows.append((f"cloth {g}x{g}", *measure(page, args.seconds)))
            loads[f"cloth {args.grid}x{args.grid}"] = load(page, big, n)
            rows.append((f"cloth {args.grid}x{args.grid}", *measure(page, args.seconds)))
            raster = page.evaluate("window.__fosssim.raster")
            if args.profile:
                hot = profile(page, args.seconds)
            if args.trace:
                traced = thread_cpu(browser, page, args.seconds)
            # The same cloth painted on the page's main thread (no painting worker).
            page.evaluate("window.__fosssim.setOffThread('off')")
            page.wait_for_timeout(500)
            rows.append(("cloth, painted on main", *measure(page, args.seconds)))
            page.evaluate("window.__fosssim.setOffThread('auto')")
            # The same cloth with every primitive drawn by WebGL (no CPU pixel layer).
            page.evaluate("window.__fosssim.setRaster('gpu')")
            page.wait_for_timeout(500)
            rows.append(("cloth, WebGL only", *measure(page, args.seconds)))
            # The cloth between four walls, a corner's path drawn: all still on the CPU canvas.
            page.evaluate("window.__fosssim.setRaster('auto')")
            loads["cloth, walls and a path"] = load(
                page, boxed(big), n, also="window.__fosssim.scene.halfplanes.length === 4")
            rows.append(("cloth, walls and a path", *measure(page, args.seconds)))
            boxed_raster = page.evaluate("window.__fosssim.raster")
        finally:
            server.stop()

    keys = list(rows[0][1])
    print(f"cloth: {n} particles, {springs} springs, symplectic Euler dt={args.dt}; "
          f"{args.seconds:g} s measured per scene; headless Chromium {VIEWPORT['width']}x"
          f"{VIEWPORT['height']}")
    print(f"{'':24}" + "".join(f"{k:>14}" for k in keys))
    for name, r, _ in rows:
        print(f"{name:24}" + "".join(
            f"{r[k]:>14.1%}" if k == "over 20 ms" else f"{r[k]:>14.2f}" for k in keys))
    base = rows[0][1]
    for name, r, _ in rows[1:]:
        print(f"{'ratio ' + name[:12] + ' / base':24}" + "".join(
            f"{(r[k] / base[k] if base[k] else float('nan')):>14.2f}" for k in keys))
    print("the page's main thread, ms per second of playing, by phase (player/perf.ts):")
    pkeys = list(rows[0][2])
    print(f"{'':24}" + "".join(f"{k:>16}" for k in pkeys))
    for name, _, ph in rows:
        print(f"{name:24}" + "".join(f"{ph[k]:>16.1f}" for k in pkeys))
    if hot:
        print(f"hottest functions of the page's main thread, cloth {args.grid}x{args.grid} "
              "(V8 profiler; ms per second, self and total):")
        for nm, self_ms, total in hot:
            print(f"  {self_ms:8.1f} {total:8.1f}  {nm}")
    if traced:
        per = max(traced["shown/s"], 1e-9)
        print(f"CPU time by thread, cloth {args.grid}x{args.grid}, traced ({traced['received/s']:.1f} "
              f"frames/s received, {traced['shown/s']:.1f} shown while tracing): cpu ms/s, wall ms/s, "
              "cpu ms per frame shown")
        for nm, cpu, wall in traced["threads"]:
            print(f"  {cpu:8.1f} {wall:8.1f} {cpu / per:8.2f}  {nm}")
        print("  the page's main thread by event (self cpu ms/s; FunctionCall: the page's script):")
        for nm, ms in traced["main"]:
            print(f"  {ms:8.1f}           {ms / per:8.2f}  {nm}")
        print("  the browser process's main thread by event (self cpu ms/s):")
        for nm, ms in traced["browser"]:
            print(f"  {ms:8.1f}           {ms / per:8.2f}  {nm}")
    print(f"cloth, walls and a path: whole picture on the CPU canvas: {boxed_raster['cpuCanvas']}")
    print(f"WebGL: {raster['renderer']} (software: {raster['software']}); the cloth's thin edges "
          f"{'and' if raster['cpuDiscs'] else 'but not'} small discs drawn on the CPU: "
          f"{raster['cpuEdges']}/{raster['cpuDiscs']}, whole picture on the CPU canvas: "
          f"{raster['cpuCanvas']}, painted in a worker: {raster['offThread']}")
    for name, secs in loads.items():
        print(f"{name} load (send, check, build, first frames): {secs:.2f} s")
    print(f"cloth stepping (a step and its frame) in this process: {rate:.1f} steps/s; "
          f"a frame is {frame_bytes:,} bytes")
    for fps, r in socket_rates.items():
        print(f"server -> a plain WebSocket client, rate {fps:g} fps, 1 step per frame: "
              f"{r:.1f} frames/s ({r / min(fps, rate):.2f} of min(rate, in-process stepping))")
    cl = next(r for name, r, _ in rows if name == f"cloth {args.grid}x{args.grid}")
    print(f"server -> the page: {cl['frames recv/s']:.1f} frames/s "
          f"({cl['frames recv/s'] / min(P.RATE_DEFAULT, rate):.2f} of min(60, in-process stepping))")
    print("load average (1, 5, 15 min) at the start: " + ", ".join(f"{v:.2f}" for v in load_start)
          + "; at the end: " + ", ".join(f"{v:.2f}" for v in os.getloadavg())
          + f" ({os.cpu_count()} cores)")
    got = min(cl["frames recv/s"], cl["new shown/s"])
    print(f"target: streaming a {args.grid}x{args.grid} cloth ({n} particles) to the page: "
          f"{cl['frames recv/s']:.1f} frames/s received, {cl['new shown/s']:.1f} new frames/s shown, "
          f"{cl['page fps']:.1f} fps drawn; target >= {TARGET_FPS:g}; "
          f"met: {'yes' if got >= TARGET_FPS and cl['page fps'] >= TARGET_FPS else 'no'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
