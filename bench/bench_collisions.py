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
"""

from __future__ import annotations

import argparse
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


if __name__ == "__main__":
    main()
