"""Speed of a rigid-body step: contact handling against the same step without it.

    python bench/bench_rigid.py            # stacks of 2, 5 and 10 boxes
    python bench/bench_rigid.py --quick    # 5 boxes only

Each row is a column of boxes dropped on a fixed slab (gravity, symplectic Euler),
run until the boxes rest on each other, then timed in steps per second: without
contact handling (the baseline, run in the same process on the same state: forces and
integration only), with detection only (all pairs, vertex against edge), and with each
response. The ratio is the step's cost over the baseline's.
"""

from __future__ import annotations

import argparse

from bench_core import timed  # the same steps-per-second clock as the core benchmark

from fosssim.kinds.rigid import (RigidBody, RigidCollision, RigidGravity, RigidScene,
                                 RigidSimulation, RigidVertex, compile_model)
from fosssim.kinds.rigid.step import contacts_of, step

RESPONSES = ("lcp", "velocity-projection", "gr-lcp", "gr-velocity-projection")


def stack(boxes: int, response: str | None) -> RigidScene:
    verts: list[RigidVertex] = []
    bodies: list[RigidBody] = []
    for k in range(boxes + 1):
        cx, cy, w, h = (0.0, -0.5, 8.0, 1.0) if k == boxes else (0.03 * k, 0.35 + 0.62 * k, 0.8, 0.5)
        verts += [RigidVertex(x=x, y=y, m=1.0) for x, y in
                  [(cx - w / 2, cy + h / 2), (cx + w / 2, cy + h / 2), (cx + w / 2, cy - h / 2),
                   (cx - w / 2, cy - h / 2)]]
        bodies.append(RigidBody(vertices=list(range(4 * k, 4 * k + 4)), r=0.05,
                                fixed=k == boxes))
    return RigidScene(duration=10.0, integrator="symplectic-euler", dt=0.01, vertices=verts,
                      bodies=bodies, gravity=[RigidGravity(fx=0.0, fy=-9.81)],
                      collision=RigidCollision(response=response) if response else None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    sizes = [5] if args.quick else [2, 5, 10]
    print(f"{'boxes':>5} {'what':>24} {'steps/s':>10} {'contacts':>9} {'vs baseline':>12}")
    for boxes in sizes:
        settle = RigidSimulation(stack(boxes, "lcp"))
        for _ in range(150):   # let the boxes come to rest on each other
            settle.step()
        state = settle.state
        bare = compile_model(stack(boxes, None))
        base = timed(lambda: step(bare, state))
        print(f"{boxes:>5} {'no contact handling':>24} {base:>10.0f} {'':>9} {'1.0x':>12}")
        model = compile_model(stack(boxes, "lcp"))
        rate = timed(lambda: contacts_of(model, state))
        k = len(contacts_of(model, state))
        print(f"{boxes:>5} {'detection only':>24} {rate:>10.0f} {k:>9} {base / rate:>11.1f}x")
        for response in RESPONSES:
            model = compile_model(stack(boxes, response))
            rate = timed(lambda: step(model, state))
            print(f"{boxes:>5} {response:>24} {rate:>10.0f} {k:>9} {base / rate:>11.1f}x")


if __name__ == "__main__":
    main()
