"""Small builders shared by the tests."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.io.xml import parse_scene
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene, SceneError


def random_scene(rng: np.random.Generator, n: int, forces: list[ForceSpec],
                 edges: list[tuple[int, int]] = (), integrator: str = "explicit-euler",
                 dt: float = 0.01, fixed: tuple[int, ...] = ()) -> Scene:
    """n particles at random positions/velocities/masses with the given forces."""
    ps = [Particle(m=float(rng.uniform(0.5, 2.0)), px=float(rng.normal()), py=float(rng.normal()),
                   vx=float(rng.normal()), vy=float(rng.normal()), fixed=k in fixed)
          for k in range(n)]
    return Scene(duration=1.0, integrator=Integrator(type=integrator, dt=dt), particles=ps,
                 edges=[Edge(i=i, j=j) for i, j in edges], forces=forces)


def spring_pair(k: float = 10.0, l0: float = 1.0, b: float = 0.0, stretch: float = 0.3,
                integrator: str = "explicit-euler", dt: float = 0.01, duration: float = 1.0,
                m: float = 1.0) -> Scene:
    """Two particles on the x axis joined by one spring, released at rest, stretched."""
    x = (l0 + stretch) / 2
    return Scene(duration=duration, integrator=Integrator(type=integrator, dt=dt),
                 particles=[Particle(m=m, px=-x), Particle(m=m, px=x)],
                 edges=[Edge(i=0, j=1)],
                 forces=[ForceSpec(type="springforce", edge=0, k=k, l0=l0, b=b)])


def error_of(text: str) -> SceneError:
    """The SceneError that reading ``text`` as the file "bad.xml" raises."""
    with pytest.raises(SceneError) as info:
        parse_scene(text, "bad.xml")
    return info.value


def line_of(text: str, needle: str) -> int:
    """The 1-based number of the first line of ``text`` containing ``needle``."""
    return next(k for k, line in enumerate(text.splitlines(), 1) if needle in line)


def spring_cloth(g: int, k: float, stretch: float):  # type: ignore[no-untyped-def]
    """A g x g cloth of undamped springs of stiffness k, rest lengths ``stretch`` times their
    lengths, under gravity, as a System (for the implicit integrators' solves)."""
    from fosssim.demos import cloth_arrays
    from fosssim.forces import SimpleGravity, SpringForce
    from fosssim.system import System

    x, m, fixed, edges, l0 = cloth_arrays(g)
    n = len(edges)
    return System.from_arrays(x, 0 * x, m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(n), "k": np.full(n, k), "l0": l0 * stretch,
                       "b": np.zeros(n)}),
        (SimpleGravity, {"fx": [0.0], "fy": [-9.81]})])


# A parallel numba kernel, as source for a probe run in a fresh interpreter (numba's threads
# and OpenMP's settings are fixed when they start, so they are tested in a process of their own).
PARALLEL_SUM = """
import numba, numpy as np

@numba.njit(parallel=True)
def total(a):
    s = 0.0
    for i in numba.prange(a.size):
        s += a[i]
    return s
"""
