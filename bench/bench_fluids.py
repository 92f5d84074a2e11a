"""Speed of the stable-fluids step: compiled sweeps (numba) against the numpy ones.

    python bench/bench_fluids.py            # N = 64, 128, 256
    python bench/bench_fluids.py --quick    # N = 64 only
    python bench/bench_fluids.py --page     # also the fluid page in headless Chromium

Each row is a whole step of a course scene's settings (diffusion with viscosity,
two projections, advection: SystemTests_test05 with visc = 1e-8) with dye being
advected and diffused too (what the web page runs), on an NxN grid, in steps per
second. Both kernels are run on the same states first and must agree bit for bit.

With ``--page``: starts ``fosssim serve``, opens the fluid page (web/fluids.html) in
headless Debian Chromium at N = 64 and 256 (the page's demo: dye, a source,
vorticity confinement), and counts the frames the page received and drew per
second over ``--seconds``.
"""

from __future__ import annotations

import argparse
import time

from bench_core import timed  # the same steps-per-second clock as the core benchmark

from fosssim.kinds.fluids import DyeBlob, FluidScene, FluidSimulation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--page", action="store_true", help="also measure the page in Chromium")
    ap.add_argument("--seconds", type=float, default=5.0)
    args = ap.parse_args()
    sizes = [64] if args.quick else [64, 128, 256]
    print(f"{'grid':>8} {'numba steps/s':>14} {'numpy steps/s':>14} {'ratio':>7}")
    for n in sizes:
        scene = FluidScene(pattern=5, n=n, visc=1e-8, diff=1e-4, duration=10.0,
                           dye=[DyeBlob(x=0.5, y=0.5, radius=0.2)])
        fast, slow = FluidSimulation(scene, "numba"), FluidSimulation(scene, "numpy")
        for _ in range(3):
            a, b = fast.step(), slow.step()
            assert a.u.tobytes() == b.u.tobytes() and a.d.tobytes() == b.d.tobytes()
        rate_fast, rate_slow = timed(fast.step), timed(slow.step)
        print(f"{n:>4}x{n:<3} {rate_fast:>14.1f} {rate_slow:>14.1f} {rate_fast / rate_slow:>6.1f}x")
    if args.page:
        page_rates([64] if args.quick else [64, 256], args.seconds)


def page_rates(sizes: list[int], seconds: float) -> None:
    """Frames received and drawn per second by the fluid page, per grid size."""
    import sys
    import tempfile
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from e2e.harness import VIEWPORT, Server, launch

    with tempfile.TemporaryDirectory() as tmp, launch() as browser:
        server = Server(None, Path(tmp) / "serve.log")
        try:
            page = browser.new_context(viewport=VIEWPORT).new_page()
            page.goto(server.url + "fluids.html")
            page.wait_for_function("window.__fluid && window.__fluid.received() > 3",
                                   timeout=60_000)
            print(f"{'grid':>8} {'frames received/s':>18} {'frames drawn/s':>15}")
            for n in sizes:
                page.select_option("select[name=n]", str(n))
                page.click("#fluid-form button[type=submit]")
                page.wait_for_function(f"window.__fluid.n() === {n} && window.__fluid.received() > 10",
                                       timeout=60_000)
                page.wait_for_timeout(1000)
                r0, d0, t0 = (page.evaluate("window.__fluid.received()"),
                              page.evaluate("window.__fluid.drawn()"), time.perf_counter())
                page.wait_for_timeout(seconds * 1000)
                r1, d1, t1 = (page.evaluate("window.__fluid.received()"),
                              page.evaluate("window.__fluid.drawn()"), time.perf_counter())
                print(f"{n:>4}x{n:<3} {(r1 - r0) / (t1 - t0):>18.1f} {(d1 - d0) / (t1 - t0):>15.1f}")
        finally:
            server.stop()


if __name__ == "__main__":
    main()
