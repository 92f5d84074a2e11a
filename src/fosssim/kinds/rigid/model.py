"""What a rigid-body scene compiles to: the bodies' constants, their shapes, the forces.

Per body b (spec, "Rigid bodies"), from its vertices x_i of masses m_i:
M = sum m_i (kg); X = (sum m_i x_i)·(1/M) (m); body-space vertices
b_i = x_i - X; I = sum m_i |b_i|² (kg·m²); theta0 = 0. The sums run in the
body's vertex order, as the original's loops do, so the constants have its bits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.catalogue import RigidCatalogue
from fosssim.kinds.rigid.forces import RigidForce
from fosssim.kinds.rigid.integrators import RigidIntegrator
from fosssim.kinds.rigid.kernels import next_vertex
from fosssim.kinds.rigid.scene import RigidScene
from fosssim.kinds.rigid.state import RigidState

__all__ = ["RigidModel", "compile_model", "body_constants", "initial_state"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class RigidModel:
    """What a step needs, fixed for a run (arrays are not to be written).

    ``M`` (N,) kg, ``I`` (N,) kg·m², ``X0`` (N, 2) initial centres of mass, ``V0`` (N, 2)
    and ``omega0`` (N,) initial velocities, ``r`` (N,) collision radii (m), ``fixed`` (N,).
    ``body_vertices`` (Vt, 2): every body's vertices in body space (m), body after body;
    ``offsets`` (N + 1,): body b's rows are ``offsets[b]:offsets[b+1]``; ``owner`` (Vt,):
    the body of each row; ``following`` (Vt,): the row of the next vertex of the same body
    (edge i runs from vertex i to i+1 mod n). ``forces`` in the order they apply.
    """

    M: FloatArray
    I: FloatArray  # noqa: E741 - the course's name for the moment of inertia
    X0: FloatArray
    V0: FloatArray
    omega0: FloatArray
    r: FloatArray
    fixed: BoolArray
    body_vertices: FloatArray = field(repr=False)
    offsets: IntArray = field(repr=False)
    owner: IntArray = field(repr=False)
    following: IntArray = field(repr=False)
    dt: float = 0.01
    integrator_name: str = "symplectic-euler"
    integrator: RigidIntegrator | None = field(default=None, repr=False)
    response: str | None = None
    forces: tuple[RigidForce, ...] = ()

    @property
    def n(self) -> int:
        """The number of bodies."""
        return int(self.M.shape[0])

    @property
    def free(self) -> BoolArray:
        return ~self.fixed

    def body(self, b: int) -> FloatArray:
        """Body ``b``'s vertices in body space, (n_b, 2)."""
        return self.body_vertices[self.offsets[b]:self.offsets[b + 1]]

    @property
    def mass3(self) -> FloatArray:
        """The generalized mass (3N,): (M, M, I) per body, the diagonal of the mass matrix."""
        return np.column_stack([self.M, self.M, self.I]).reshape(-1)


def body_constants(x: FloatArray, m: FloatArray) -> tuple[float, FloatArray, FloatArray, float]:
    """(M, X (2,), body-space vertices (n, 2), I) of vertices ``x`` (n, 2) of masses ``m`` (n,)."""
    total = 0.0
    sx = sy = 0.0
    for k in range(len(m)):  # in vertex order, as the original sums
        total += m[k]
        sx += m[k] * x[k, 0]
        sy += m[k] * x[k, 1]
    inv = 1.0 / total
    X = np.array([sx * inv, sy * inv])
    b = x - X
    inertia = 0.0
    for k in range(len(m)):
        inertia += m[k] * (b[k, 0] * b[k, 0] + b[k, 1] * b[k, 1])
    return total, X, b, inertia


def compile_model(scene: RigidScene, catalogue: RigidCatalogue | None = None) -> RigidModel:
    """The scene's bodies and forces; the scene is assumed checked (``check_rigid_scene``)."""
    known = catalogue if catalogue is not None else RigidCatalogue.builtin()
    pool = np.array([[v.x, v.y] for v in scene.vertices], dtype=np.float64).reshape(-1, 2)
    masses = np.array([v.m for v in scene.vertices], dtype=np.float64)
    n = len(scene.bodies)
    M, inertia = np.zeros(n), np.zeros(n)
    X0 = np.zeros((n, 2))
    shapes: list[FloatArray] = []
    for k, body in enumerate(scene.bodies):
        idx = np.array(body.vertices, dtype=np.int64)
        M[k], X0[k], local, inertia[k] = body_constants(pool[idx], masses[idx])
        shapes.append(local)
    counts = np.array([len(s) for s in shapes], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    body_vertices = np.concatenate(shapes) if shapes else np.zeros((0, 2))
    forces: list[RigidForce] = []
    for cls in known.forces.values():
        forces.extend(cls.from_scene(scene))
    integrator = known.integrators.get(scene.integrator)
    if integrator is None:
        raise ValueError(f"unknown rigid-body integrator '{scene.integrator}'; expected one of "
                         + ", ".join(known.integrators))
    return RigidModel(
        M=M, I=inertia, X0=X0,
        V0=np.array([[b.vx, b.vy] for b in scene.bodies], dtype=np.float64).reshape(-1, 2),
        omega0=np.array([b.omega for b in scene.bodies], dtype=np.float64),
        r=np.array([b.r for b in scene.bodies], dtype=np.float64),
        fixed=np.array([b.fixed for b in scene.bodies], dtype=bool),
        body_vertices=body_vertices, offsets=offsets,
        owner=np.repeat(np.arange(n, dtype=np.int64), counts),
        following=next_vertex(offsets), dt=scene.dt, integrator_name=scene.integrator,
        integrator=integrator,
        response=scene.collision.response if scene.collision is not None else None,
        forces=tuple(forces))


def initial_state(model: RigidModel) -> RigidState:
    """Frame 0: the bodies where the scene puts them, theta = 0, the file's velocities."""
    return RigidState(model.X0.copy(), np.zeros(model.n), model.V0.copy(), model.omega0.copy(), 0)
