"""Scene builders for the collision tests."""

from __future__ import annotations

import numpy as np

from fosssim.scene import Collision, Edge, ForceSpec, Halfplane, Integrator, Particle, Scene


def gas(n: int, seed: int, ctype: str, *, size: float = 2.0, radius: float = 0.05,
        speed: float = 2.0, cor: float = 1.0, walls: bool = True, edges: int = 0,
        detection: str = "allpairs", integrator: str = "symplectic-euler", dt: float = 0.01,
        gravity: bool = False, **collision: float) -> Scene:
    """n discs at random in a square of side ``size`` (walls: four halfplanes around it)."""
    rng = np.random.default_rng(seed)
    ps = [Particle(m=float(rng.uniform(0.5, 2.0)), px=float(x), py=float(y), vx=float(vx),
                   vy=float(vy), radius=float(r))
          for (x, y), (vx, vy), r in zip(rng.uniform(-size / 2, size / 2, (n, 2)),
                                         rng.normal(0, speed, (n, 2)),
                                         radius * rng.uniform(0.5, 1.5, n))]
    es = [Edge(i=int(i), j=int(j), radius=0.02)
          for i, j in (rng.choice(n, 2, replace=False) for _ in range(edges))]
    hs = []
    if walls:
        h = size / 2 + 0.2
        hs = [Halfplane(px=-h, py=0, nx=1, ny=0), Halfplane(px=h, py=0, nx=-1, ny=0),
              Halfplane(px=0, py=-h, nx=0, ny=1), Halfplane(px=0, py=h, nx=0, ny=-2)]
    forces = [ForceSpec(type="simplegravity", fx=0.0, fy=-9.8)] if gravity else []
    return Scene(duration=1.0, integrator=Integrator(type=integrator, dt=dt), particles=ps,
                 edges=es, halfplanes=hs, forces=forces,
                 collision=Collision(type=ctype, COR=cor, **collision),
                 collisiondetection=detection)


def line(xs: list[float], vs: list[float], ctype: str, *, radius: float = 0.05,
         wall: float = 5.0, dt: float = 0.01, **collision: float) -> Scene:
    """Discs on the x axis between walls at -wall and +wall (halfplanes)."""
    ps = [Particle(m=1.0 + 0.1 * k, px=x, py=0.0, vx=v, vy=0.0, radius=radius)
          for k, (x, v) in enumerate(zip(xs, vs))]
    hs = [Halfplane(px=-wall, py=0, nx=1, ny=0), Halfplane(px=wall, py=0, nx=-1, ny=0)]
    return Scene(duration=1.0, integrator=Integrator(type="symplectic-euler", dt=dt),
                 particles=ps, halfplanes=hs, collision=Collision(type=ctype, **collision))
