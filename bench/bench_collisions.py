"""Speed of collision handling: the grid broad phase (contest) against all pairs.

    python bench/bench_collisions.py            # 10,000 particles
    python bench/bench_collisions.py --quick    # 2,000 particles

Rows: a gas of N discs in a box of four halfplanes, symplectic Euler with gravity, handled by
- simple collisions (impulses),
- the penalty force,
- continuous-time collisions,
each once with ``<collisiondetection type="allpairs">`` (every pair's boxes tested, in
vectorized blocks) and once with ``type="contest"`` (uniform grid), in the same process;
and a first row timing the two detectors alone on the gas's boxes.
Each row first checks that both broad phases produce the same state after a few steps
(they must: the grid never misses a pair), then times steps per second.

A second table times the compiled collision kernels (``fosssim.kernels.collisions_numba``)
against the plain numpy path (``FOSSSIM_KERNELS=numpy``) on the same gas with the contest
broad phase, for continuous-time and hybrid handling (maxiters 10, k 10, thickness 0.1):
paired runs alternating the two paths in this process, medians of the pairs, target >= 5x.
Each row first checks that both paths give the same state and impulses over a few steps.
Above it: the first compiled continuous-time and hybrid steps of a fresh process (first
minus second steps; numba's one-time set-up included), with the disk cache warm and cold,
and how many kernels compiled rather than loaded.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections.abc import Callable

import numpy as np

from fosssim.scene import Collision, ForceSpec, Halfplane, Integrator, Particle, Scene
from fosssim.simulation import Simulation

from bench_core import timed  # steps per second after a warm-up, same rule as the core rows


def gas_in_a_box(n: int, ctype: str, detection: str, seed: int = 0) -> Scene:
    """n discs of radius 0.01 (area fraction ~3%) at random in a square, random velocities."""
    rng = np.random.default_rng(seed)
    side = float(np.sqrt(n * np.pi * 0.01**2 / 0.03))
    X = rng.uniform(-side / 2, side / 2, (n, 2))
    V = rng.normal(0.0, 1.0, (n, 2))
    ps = [Particle(m=1.0, px=float(x), py=float(y), vx=float(vx), vy=float(vy), radius=0.01)
          for (x, y), (vx, vy) in zip(X, V)]
    h = side / 2 + 0.02
    walls = [Halfplane(px=-h, py=0, nx=1, ny=0), Halfplane(px=h, py=0, nx=-1, ny=0),
             Halfplane(px=0, py=-h, nx=0, ny=1), Halfplane(px=0, py=h, nx=0, ny=-1)]
    return Scene(duration=1.0, integrator=Integrator(type="symplectic-euler", dt=1e-3),
                 particles=ps, halfplanes=walls,
                 forces=[ForceSpec(type="simplegravity", fx=0.0, fy=-9.8)],
                 collision=Collision(type=ctype), collisiondetection=detection)


def row(n: int, ctype: str) -> tuple[float, float, int]:
    sims = {d: Simulation(gas_in_a_box(n, ctype, d)) for d in ("allpairs", "contest")}
    hits = [sum(len(sims[d].step()) for _ in range(3)) for d in sims]
    a, c = sims["allpairs"], sims["contest"]
    assert np.array_equal(a.x, c.x) and np.array_equal(a.v, c.v), "broad phases disagree"
    assert hits[0] == hits[1]
    slow = timed(a.step, min_seconds=2.0, min_steps=3)
    fast = timed(c.step, min_seconds=2.0, min_steps=10)
    return slow, fast, hits[0]


def broad_phase_row(n: int) -> tuple[float, float, int]:
    """Calls per second of the two detectors alone, on the gas's disc boxes."""
    from fosssim.collisions import broadphase
    from fosssim.collisions.geometry import particle_boxes
    from fosssim.system import System

    system = System(gas_in_a_box(n, "simple", "contest"))
    boxes = (*particle_boxes(system.x0.reshape(-1, 2), system.radii),
             np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2), np.int64))
    a, g = broadphase.allpairs(*boxes), broadphase.grid(*boxes)
    assert np.array_equal(a.pp, g.pp), "broad phases disagree"
    slow = timed(lambda: broadphase.allpairs(*boxes), min_seconds=2.0, min_steps=3)
    fast = timed(lambda: broadphase.grid(*boxes), min_seconds=2.0, min_steps=10)
    return slow, fast, len(a.pp)


def _plain(on: bool) -> None:
    """Switch the plain numpy path (FOSSSIM_KERNELS=numpy) on or off for what follows."""
    if on:
        os.environ["FOSSSIM_KERNELS"] = "numpy"
    else:
        os.environ.pop("FOSSSIM_KERNELS", None)


def _rate(step: Callable[[], object], seconds: float) -> float:
    """Steps per second of ``step`` over at least ``seconds`` (and 2 steps)."""
    n, start = 0, time.perf_counter()
    while n < 2 or time.perf_counter() - start < seconds:
        step()
        n += 1
    return n / (time.perf_counter() - start)


def compiled_row(n: int, ctype: str, pairs: int = 5, seconds: float = 1.0
                 ) -> tuple[float, float, float, int]:
    """Median steps/s of the compiled and the plain path, the median of the pairs' ratios,
    and the impulses of the first 3 steps (continuous-time; hybrid records none)."""
    sims = {}
    records = {}
    for plain in (True, False):
        _plain(plain)
        sim = Simulation(gas_in_a_box(n, ctype, "contest"))
        records[plain] = [[(i.key, i.n, i.time) for i in sim.step()] for _ in range(3)]
        sims[plain] = sim
    a, b = sims[False], sims[True]
    assert np.allclose(a.x, b.x, rtol=0, atol=1e-12) and np.allclose(a.v, b.v, rtol=0,
                                                                       atol=1e-9), \
        "compiled and plain paths disagree"
    assert [[r[0] for r in s] for s in records[True]] == \
        [[r[0] for r in s] for s in records[False]], "impulse lists disagree"

    def compiled_step() -> None:
        _plain(False)
        a.step()

    def plain_step() -> None:
        _plain(True)
        b.step()

    fast, slow = [], []
    for _ in range(pairs):
        fast.append(_rate(compiled_step, seconds))
        slow.append(_rate(plain_step, seconds))
    _plain(False)
    return (statistics.median(fast), statistics.median(slow),
            statistics.median(f / s for f, s in zip(fast, slow)),
            sum(len(s) for s in records[False]))


FIRST_CALL = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
import numba
from bench_collisions import gas_in_a_box
from fosssim.simulation import Simulation
from fosssim.kernels import collisions_numba as K
sims = [Simulation(gas_in_a_box(50, c, "contest", seed=1)) for c in ("continuous-time", "hybrid")]
t = time.perf_counter(); [s.step() for s in sims]; first = time.perf_counter() - t
t = time.perf_counter(); [s.step() for s in sims]; second = time.perf_counter() - t
misses = sum(sum(d.stats.cache_misses.values()) for d in vars(K).values()
             if isinstance(d, numba.core.registry.CPUDispatcher))
print(first - second, misses)
"""


def first_call_seconds(env: dict[str, str] | None = None) -> tuple[float, int]:
    """(seconds of the first compiled continuous-time and hybrid steps minus the second
    ones, kernels compiled rather than loaded from the disk cache) in a fresh process: the
    cost of loading the collision kernels from the cache (or, cold, of compiling them)."""
    import subprocess
    import sys
    from pathlib import Path

    env = {k: v for k, v in {**os.environ, **(env or {})}.items() if k != "FOSSSIM_KERNELS"}
    out = subprocess.run([sys.executable, "-c", FIRST_CALL, str(Path(__file__).parent)],
                         capture_output=True, text=True, env=env, check=True)
    seconds, misses = out.stdout.split()
    return float(seconds), int(misses)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="2,000 particles instead of 10,000")
    ap.add_argument("-n", type=int, help="number of particles")
    args = ap.parse_args()
    n = args.n or (2_000 if args.quick else 10_000)
    print(f"gas of {n:,} discs in a box, symplectic Euler, dt 1e-3 (steps per second)")
    print(f"{'collision':<18}{'allpairs':>12}{'contest':>12}{'ratio':>10}   impulses/3 steps")
    slow, fast, pairs = broad_phase_row(n)
    print(f"{'broad phase only':<18}{slow:>12.2f}{fast:>12.2f}{fast / slow:>9.1f}x   "
          f"({pairs} overlapping box pairs; calls per second)")
    for ctype in ("simple", "penalty", "continuous-time"):
        slow, fast, hits = row(n, ctype)
        shown = "-" if ctype == "penalty" else str(hits)
        print(f"{ctype:<18}{slow:>12.2f}{fast:>12.2f}{fast / slow:>9.1f}x   {shown}")
    print()
    first_call_seconds()  # fills the disk cache if it is not
    warm = sorted(first_call_seconds() for _ in range(3))[1]
    with tempfile.TemporaryDirectory() as d:
        cold = first_call_seconds({"NUMBA_CACHE_DIR": d})
    print(f"first compiled continuous-time + hybrid steps of a fresh process: warm cache "
          f"{warm[0]:.2f} s ({warm[1]} kernels compiled), cold cache {cold[0]:.1f} s "
          f"({cold[1]} compiled)")
    print("compiled collision kernels, contest broad phase (steps per second)")
    print(f"{'collision':<18}{'plain':>12}{'compiled':>12}{'ratio':>10}{'target':>8}{'met':>5}"
          "   impulses/3 steps")
    for ctype in ("continuous-time", "hybrid"):
        pairs = 3 if args.quick else 5
        fast, slow, ratio, hits = compiled_row(n, ctype, pairs=pairs,
                                               seconds=0.5 if args.quick else 1.0)
        met = "yes" if ratio >= 5.0 else "no"
        shown = "-" if ctype == "hybrid" else str(hits)
        print(f"{ctype:<18}{slow:>12.2f}{fast:>12.2f}{ratio:>9.1f}x{'>= 5x':>8}{met:>5}   "
              f"{shown}")


if __name__ == "__main__":
    main()
