"""Built-in demo scenes, written for this project (not course files).

Each demo is a function returning a :class:`~fosssim.scene.Scene`; the gallery
shows them in the order of ``DEMOS``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from fosssim.scene import (Collision, Edge, ForceSpec, Halfplane, IndexedColor, Integrator,
                           Particle, ParticlePath, Scene, Viewport, validate)

__all__ = ["DEMOS", "demo_names", "load_demo", "cloth", "cloth_arrays", "elastic_sheet"]


def two_particle_spring() -> Scene:
    """The 2014 online port's example: two particles joined by a spring."""
    return Scene(
        description="Two particles joined by a spring, thrown sideways (the classic first scene).",
        duration=20.0, integrator=Integrator(type="symplectic-euler", dt=0.01),
        viewport=Viewport(cx=0.0, cy=6.0, size=9.0),
        particles=[Particle(m=1, px=-4, py=0, vx=1, vy=1, radius=1),
                   Particle(m=1, px=4, py=0, vx=1, vy=1, radius=1)],
        edges=[Edge(i=0, j=1)],
        forces=[ForceSpec(type="springforce", edge=0, k=1.0, l0=4.0, b=0.0)],
    )


def pendulum_chain(links: int = 6) -> Scene:
    """A chain of stiff springs hanging from a fixed particle, released sideways."""
    ps = [Particle(m=1, px=0, py=0, fixed=True, radius=0.08)]
    ps += [Particle(m=1, px=0.5 * k, py=0, radius=0.08) for k in range(1, links + 1)]
    edges = [Edge(i=k, j=k + 1, radius=0.02) for k in range(links)]
    forces = [ForceSpec(type="springforce", edge=k, k=2000.0, l0=0.5, b=0.0) for k in range(links)]
    forces.append(ForceSpec(type="simplegravity", fx=0.0, fy=-9.81))
    return Scene(
        description="A pendulum chain of stiff springs under gravity (linearized implicit Euler).",
        duration=20.0, integrator=Integrator(type="linearized-implicit-euler", dt=0.005),
        viewport=Viewport(cx=0.0, cy=-1.5, size=3.5), particles=ps, edges=edges, forces=forces,
        particlecolors=[IndexedColor(i=0, r=0.2, g=0.2, b=0.2)],
        particlepaths=[ParticlePath(i=links, duration=4.0, r=0.1, g=0.3, b=0.9)],
    )


def cloth_arrays(g: int, size: float = 4.0, *, shear: bool = True, pinned: bool = True
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Arrays of a g x g cloth: x (2N,), m (N,), fixed (N,), edges (E, 2), rest lengths (E,).

    Particles row by row from the top; structural springs along rows and columns, and
    with ``shear`` both diagonals of every cell. Total mass 100, top corners fixed.
    """
    h = size / (g - 1)
    r, c = np.divmod(np.arange(g * g), g)
    x = np.stack([-size / 2 + c * h, -r * h], axis=1).ravel()
    m = np.full(g * g, 100.0 / (g * g))
    fixed = pinned & (r == 0) & ((c == 0) | (c == g - 1))
    idx = np.arange(g * g).reshape(g, g)
    parts = [(idx[:, :-1], idx[:, 1:], h), (idx[:-1, :], idx[1:, :], h)]
    if shear:
        parts += [(idx[:-1, :-1], idx[1:, 1:], h * math.sqrt(2)),
                  (idx[:-1, 1:], idx[1:, :-1], h * math.sqrt(2))]
    edges = np.concatenate([np.stack([a.ravel(), b.ravel()], axis=1) for a, b, _ in parts])
    l0 = np.concatenate([np.full(a.size, length) for a, _, length in parts])
    return x, m, fixed, edges, l0


def cloth(g: int = 20, size: float = 4.0, *, shear: bool = True, pinned: bool = True,
          integrator: str = "linearized-implicit-euler", dt: float = 0.01,
          k: float = 500.0, b: float = 0.5) -> Scene:
    """A g x g cloth of structural (and shear) springs, pinned at its top corners."""
    x, m, fixed, edges, l0 = cloth_arrays(g, size, shear=shear, pinned=pinned)
    h = size / (g - 1)
    X = x.reshape(-1, 2)
    ps = [Particle(m=float(m[p]), px=float(X[p, 0]), py=float(X[p, 1]), fixed=bool(fixed[p]),
                   radius=0.3 * h) for p in range(g * g)]
    es = [Edge(i=int(i), j=int(j), radius=0.05 * h) for i, j in edges]
    forces = [ForceSpec(type="springforce", edge=e, k=k, l0=float(length), b=b)
              for e, length in enumerate(l0)]
    forces.append(ForceSpec(type="simplegravity", fx=0.0, fy=-9.81))
    return Scene(
        description=f"A {g}x{g} cloth of springs pinned at two corners.",
        duration=10.0, integrator=Integrator(type=integrator, dt=dt),
        viewport=Viewport(cx=0.0, cy=-size / 2, size=size * 0.8), particles=ps, edges=es,
        forces=forces,
    )


def orbit() -> Scene:
    """A light planet on an elliptical orbit around a heavy fixed sun."""
    return Scene(
        description="A planet on an elliptical orbit around a fixed sun (symplectic Euler keeps it closed).",
        duration=60.0, integrator=Integrator(type="symplectic-euler", dt=0.005),
        viewport=Viewport(cx=0.0, cy=0.0, size=3.0),
        particles=[Particle(m=1000.0, px=0, py=0, fixed=True, radius=0.25),
                   Particle(m=1.0, px=2.0, py=0, vx=0, vy=1.8, radius=0.08)],
        forces=[ForceSpec(type="gravitationalforce", i=0, j=1, G=0.01)],
        particlecolors=[IndexedColor(i=0, r=0.95, g=0.7, b=0.1),
                        IndexedColor(i=1, r=0.1, g=0.4, b=0.9)],
        particlepaths=[ParticlePath(i=1, duration=40.0, r=0.1, g=0.4, b=0.9)],
    )


def vortex() -> Scene:
    """Light particles swirling around two heavy vortex centres."""
    ps = [Particle(m=1e9, px=0, py=0, radius=0.12), Particle(m=1e9, px=0, py=5, radius=0.12)]
    forces = []
    colors = [IndexedColor(i=0, r=0.9, g=0.1, b=0.1), IndexedColor(i=1, r=0.9, g=0.1, b=0.1)]
    paths = []
    for k in range(8):
        a = 2 * math.pi * k / 8
        ps.append(Particle(m=1.0, px=2.5 + 1.2 * math.cos(a), py=2.5 + 1.2 * math.sin(a),
                           radius=0.08))
        for c in (0, 1):
            forces.append(ForceSpec(type="vortexforce", i=c, j=k + 2, kbs=0.8, kvc=1000.0))
        paths.append(ParticlePath(i=k + 2, duration=5.0, r=0.1, g=0.2, b=0.9))
    return Scene(description="Particles carried around two vortices.", duration=60.0,
                 integrator=Integrator(type="symplectic-euler", dt=0.005),
                 viewport=Viewport(cx=0.0, cy=2.5, size=5.0), particles=ps, forces=forces,
                 particlecolors=colors, particlepaths=paths)


def elastic_sheet() -> Scene:
    """A cantilevered elastic sheet (constant strain triangles) sagging under gravity."""
    from fosssim import mesh  # late: mesh builds on scene validation

    return mesh.rectangle(
        (2.0, 0.4), (20, 4), fixed="left",
        material=mesh.Material(youngsmodulus=1000.0, poissonratio=0.3, density=1.0),
        setup=mesh.Setup(integrator="implicit-euler", dt=0.01, duration=10.0, gravity=9.81),
        description="An elastic sheet clamped on its left side, bending under its own weight "
                    "(colours: stretched above, compressed below).")


def collision_box(n: int = 120, seed: int = 3) -> Scene:
    """A gas of balls in a box of four halfplanes: simple elastic impulse collisions.

    No gravity: the simple method changes velocities only, so under gravity a resting
    pile slowly sinks into the floor (as in the original); a gas shows it at its best.
    """
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(n)))
    ps = []
    for k in range(n):
        r, c = divmod(k, side)
        ps.append(Particle(m=1.0, px=-3.5 + 7.0 * (c + 0.5) / side, py=-3.5 + 7.0 * (r + 0.5) / side,
                           vx=float(rng.normal(0, 1.5)), vy=float(rng.normal(0, 1.5)), radius=0.15))
    walls = [Halfplane(px=0, py=-4, nx=0, ny=1), Halfplane(px=0, py=4, nx=0, ny=-1),
             Halfplane(px=-4, py=0, nx=1, ny=0), Halfplane(px=4, py=0, nx=-1, ny=0)]
    colors = [IndexedColor(i=k, r=0.15 + 0.7 * k / n, g=0.35, b=0.85 - 0.6 * k / n)
              for k in range(n)]
    return Scene(
        description="A gas of balls in a box: elastic impulse collisions between balls and walls.",
        duration=30.0, integrator=Integrator(type="symplectic-euler", dt=0.005),
        viewport=Viewport(cx=0.0, cy=0.0, size=4.5), particles=ps, halfplanes=walls,
        collision=Collision(type="simple", COR=1.0), collisiondetection="contest",
        particlecolors=colors,
    )


DEMOS: dict[str, Callable[[], Scene]] = {
    "spring": two_particle_spring,
    "pendulum-chain": pendulum_chain,
    "cloth": cloth,
    "orbit": orbit,
    "vortex": vortex,
    "elastic-sheet": elastic_sheet,
    "collision-box": collision_box,
}


def demo_names() -> list[str]:
    return list(DEMOS)


def load_demo(name: str) -> Scene:
    """The demo scene called ``name`` (validated). KeyError if there is none."""
    return validate(DEMOS[name]())
