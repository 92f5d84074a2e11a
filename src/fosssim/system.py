"""System: a Scene compiled to the arrays the integrators work on.

Layout (spec, "Data layout"): N particles; ``x``, ``v`` and ``m`` are float64
arrays of length 2N with particle i at [2i, 2i+1] (each mass repeated twice so
that ``F / m`` is elementwise). Forces are grouped by type, one batched object
per type, in the original's application order.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fosssim import catalogue as cat
from fosssim import gcpause
from fosssim.catalogue import Catalogue
from fosssim.forces.base import Force
from fosssim.scene import Scene, validate
from fosssim.sparse import Assembler, Triplets

__all__ = ["System"]

FloatArray = NDArray[np.float64]


class System:
    """Arrays of a scene and its forces; stateless (x and v are passed in).

    ``catalogue`` says which class each force type is (default:
    ``fosssim.catalogue.default()``); it is kept, for the integrator's lookup.
    """

    @gcpause.paused()  # a large scene's forces: many small objects
    def __init__(self, scene: Scene, catalogue: Catalogue | None = None, *,
                 checked: bool = False):
        self.catalogue: Catalogue = catalogue if catalogue is not None else cat.default()
        if not checked:
            validate(scene, self.catalogue)
        self.scene: Scene | None = scene
        ps = scene.particles
        self._set_arrays(
            x=np.array([c for p in ps for c in (p.px, p.py)], dtype=np.float64),
            v=np.array([c for p in ps for c in (p.vx, p.vy)], dtype=np.float64),
            m=np.array([p.m for p in ps], dtype=np.float64),
            fixed=np.array([p.fixed for p in ps], dtype=bool),
            radii=np.array([p.radius for p in ps], dtype=np.float64),
            edges=np.array([(e.i, e.j) for e in scene.edges], dtype=np.int64),
            edge_radii=np.array([e.radius for e in scene.edges], dtype=np.float64),
            halfplane_points=np.array([(h.px, h.py) for h in scene.halfplanes], dtype=np.float64),
            halfplane_normals=np.array([(h.nx, h.ny) for h in scene.halfplanes],
                                       dtype=np.float64),
        )
        self.forces: list[Force] = self._build_forces(scene)

    @classmethod
    def from_arrays(cls, x: FloatArray, v: FloatArray, m: FloatArray, *,
                    fixed: NDArray[np.bool_] | None = None,
                    edges: NDArray[np.int64] | None = None,
                    forces: Sequence[tuple[type[Force], Mapping[str, Any]]] = ()) -> System:
        """A System straight from arrays, for systems too large to describe as a Scene.

        ``x``, ``v``: (2N,); ``m``: (N,) masses; ``edges``: (E, 2); ``forces``: pairs of a
        force class and its parameters as columns (e.g. ``(SpringForce, {"edge": ...,
        "k": ..., "l0": ..., "b": ...})``). No collision handling; ``scene`` is None.
        """
        self = cls.__new__(cls)
        self.scene = None
        self.catalogue = cat.default()
        n = len(m)
        self._set_arrays(x=np.asarray(x, dtype=np.float64), v=np.asarray(v, dtype=np.float64),
                         m=np.asarray(m, dtype=np.float64),
                         fixed=np.zeros(n, bool) if fixed is None else np.asarray(fixed, bool),
                         radii=np.zeros(n), edges=np.zeros((0, 2), np.int64) if edges is None
                         else np.asarray(edges, np.int64), edge_radii=np.zeros(0),
                         halfplane_points=np.zeros((0, 2)), halfplane_normals=np.zeros((0, 2)))
        self.forces = sorted((fc(cols, self) for fc, cols in forces), key=lambda f: f.order)
        return self

    def _set_arrays(self, *, x: FloatArray, v: FloatArray, m: FloatArray,
                    fixed: NDArray[np.bool_], radii: FloatArray, edges: NDArray[np.int64],
                    edge_radii: FloatArray, halfplane_points: FloatArray,
                    halfplane_normals: FloatArray) -> None:
        self.n: int = len(m)
        self.x0: FloatArray = x
        self.v0: FloatArray = v
        self.m: FloatArray = np.repeat(m, 2)
        self.fixed: NDArray[np.bool_] = fixed
        self.fixed_dofs: NDArray[np.bool_] = np.repeat(fixed, 2)
        self.radii: FloatArray = radii
        self.edges: NDArray[np.int64] = edges.reshape(-1, 2)
        self.edge_radii: FloatArray = edge_radii
        self.halfplane_points: FloatArray = halfplane_points.reshape(-1, 2)
        self.halfplane_normals: FloatArray = halfplane_normals.reshape(-1, 2)
        self.assembler = Assembler(2 * self.n, self.fixed_dofs)
        self.diagonal = np.arange(2 * self.n, dtype=np.int64)

    def _build_forces(self, scene: Scene) -> list[Force]:
        from fosssim import collisions  # late: collisions builds on System

        groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
        for f in scene.forces:
            groups[f.type].append(f.params)
        forces: list[Force] = []
        for name, instances in groups.items():
            cls = self.catalogue.force_class(name)
            assert cls is not None  # validated
            forces.append(cls(instances, self))
        forces.extend(collisions.forces_for(self))
        forces.sort(key=lambda f: f.order)  # stable: same-order types keep file order
        return forces

    # --- what integrators ask --------------------------------------------------
    def gradient(self, x: FloatArray, v: FloatArray) -> FloatArray:
        """dU/dx of all forces, shape (2N,)."""
        grad = np.zeros(2 * self.n)
        for f in self.forces:
            f.add_gradient(x, v, grad)
        return grad

    def force(self, x: FloatArray, v: FloatArray) -> FloatArray:
        """F = -dU/dx with the rows of fixed particles zeroed, shape (2N,)."""
        F = -self.gradient(x, v)
        F[self.fixed_dofs] = 0.0
        return F

    def add_hess_x(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        for f in self.forces:
            f.add_hess_x(x, v, H)

    def add_hess_v(self, x: FloatArray, v: FloatArray, H: Triplets) -> None:
        for f in self.forces:
            f.add_hess_v(x, v, H)

    def potential_energy(self, x: FloatArray, v: FloatArray) -> float:
        return float(sum(f.energy(x, v) for f in self.forces))

    def kinetic_energy(self, v: FloatArray) -> float:
        # a plain reduction, not np.dot: a BLAS call can cost milliseconds on busy cores
        return float(0.5 * np.sum(self.m * v * v))

    def momentum(self, v: FloatArray) -> FloatArray:
        """Total linear momentum, shape (2,)."""
        mv = self.m * v
        # one strided column at a time: a sum over axis 0 of (N, 2) is ten times slower
        return np.array([mv[0::2].sum(), mv[1::2].sum()])
