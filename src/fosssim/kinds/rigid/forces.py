"""Forces on rigid bodies: gravity, springs and wind (spec, "Rigid bodies").

Each force is an object with two methods over flat arrays: ``energy(model,
state)`` (J; 0 for forces that have none, as wind) and ``accumulate(model,
state, F, tau)``, which adds its forces F (N, 2) (N) and torques tau (N,) (N·m,
tau = (p - X) × f for a force f at the world point p). The arithmetic is in
module-level pure functions (``gravity_forces``, ``spring_forces``,
``wind_forces``...) that the classes call.

:data:`BUILTIN_RIGID_FORCES` maps each XML element name to its class; the
classes build themselves from the scene's part (``from_scene``). A step
applies the forces in the catalogue's order, the original's: gravity, springs,
wind. Another force joins by adding a class with the same three members to a
:class:`fosssim.kinds.rigid.catalogue.RigidCatalogue`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.kernels import cross, perp, world_points

if TYPE_CHECKING:
    from fosssim.kinds.rigid.model import RigidModel
    from fosssim.kinds.rigid.scene import RigidScene
    from fosssim.kinds.rigid.state import RigidState

__all__ = ["RigidForce", "GravityForce", "SpringForce", "WindForce", "BUILTIN_RIGID_FORCES",
           "gravity_forces", "gravity_energy", "spring_ends", "spring_forces", "spring_energy",
           "wind_forces"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class RigidForce(ABC):
    """One force of a rigid-body scene. ``xml_name``: its element in scene files."""

    xml_name: ClassVar[str]

    @classmethod
    @abstractmethod
    def from_scene(cls, scene: RigidScene) -> list[RigidForce]:
        """Every instance of this force the scene holds, in file order."""

    def energy(self, model: RigidModel, state: RigidState) -> float:
        """Potential energy (J); 0 for a force that has none."""
        return 0.0

    @abstractmethod
    def accumulate(self, model: RigidModel, state: RigidState, F: FloatArray,
                   tau: FloatArray) -> None:
        """Add this force's F (N, 2) and torques tau (N,), in place."""


# --- gravity -----------------------------------------------------------------------------


def gravity_forces(M: FloatArray, g: FloatArray) -> FloatArray:
    """M g per body: M (N,), g (2,) (m/s²) -> (N, 2) (N)."""
    return M[:, None] * g[None, :]


def gravity_energy(M: FloatArray, X: FloatArray, g: FloatArray) -> float:
    """U = -sum M g·X (J); fixed bodies count too."""
    u = 0.0
    for b in range(M.shape[0]):  # summed body by body, as the original does
        u -= M[b] * (g[0] * X[b, 0] + g[1] * X[b, 1])
    return float(u)


class GravityForce(RigidForce):
    xml_name = "rigidbodygravityforce"

    def __init__(self, fx: float, fy: float):
        self.g = np.array([fx, fy], dtype=np.float64)

    @classmethod
    def from_scene(cls, scene: RigidScene) -> list[RigidForce]:
        return [cls(g.fx, g.fy) for g in scene.gravity]

    def energy(self, model: RigidModel, state: RigidState) -> float:
        return gravity_energy(model.M, state.X, self.g)

    def accumulate(self, model: RigidModel, state: RigidState, F: FloatArray,
                   tau: FloatArray) -> None:
        F += gravity_forces(model.M, self.g)


# --- springs -----------------------------------------------------------------------------


def spring_ends(X: FloatArray, theta: FloatArray, i: int, pi: FloatArray, j: int,
                pj: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World positions (2,) of a spring's two ends; body -1 means ``p`` is a world point."""
    def end(b: int, p: FloatArray) -> FloatArray:
        if b < 0:
            return p
        return world_points(X, theta, np.array([b]), p[None, :])[0]
    return end(i, pi), end(j, pj)


def spring_forces(X: FloatArray, theta: FloatArray, i: int, pi: FloatArray, j: int,
                  pj: FloatArray, k: float, l0: float, F: FloatArray, tau: FloatArray) -> None:
    """Add a spring's force: f = k (l - l0) d / l on i at p_i, -f on j at p_j, d = p_j - p_i;
    nothing when l = 0 (the direction is undefined)."""
    a, b = spring_ends(X, theta, i, pi, j, pj)
    d = b - a
    length = float(np.sqrt(d[0] * d[0] + d[1] * d[1]))
    if length == 0.0:
        return
    f = k * (length - l0) * d / length
    if i >= 0:
        F[i] += f
        tau[i] += (a[0] - X[i, 0]) * f[1] - (a[1] - X[i, 1]) * f[0]
    if j >= 0:
        F[j] -= f
        tau[j] -= (b[0] - X[j, 0]) * f[1] - (b[1] - X[j, 1]) * f[0]


def spring_energy(X: FloatArray, theta: FloatArray, i: int, pi: FloatArray, j: int,
                  pj: FloatArray, k: float, l0: float) -> float:
    """U = k/2 (l - l0)² (J)."""
    a, b = spring_ends(X, theta, i, pi, j, pj)
    d = b - a
    length = float(np.sqrt(d[0] * d[0] + d[1] * d[1]))
    return 0.5 * k * (length - l0) ** 2


class SpringForce(RigidForce):
    xml_name = "rigidbodyspringforce"

    def __init__(self, i: int, pi: tuple[float, float], j: int, pj: tuple[float, float],
                 k: float, l0: float):
        self.i, self.j, self.k, self.l0 = i, j, k, l0
        self.pi = np.array(pi, dtype=np.float64)
        self.pj = np.array(pj, dtype=np.float64)

    @classmethod
    def from_scene(cls, scene: RigidScene) -> list[RigidForce]:
        return [cls(s.i, (s.pix, s.piy), s.j, (s.pjx, s.pjy), s.k, s.l0) for s in scene.springs]

    def energy(self, model: RigidModel, state: RigidState) -> float:
        return spring_energy(state.X, state.theta, self.i, self.pi, self.j, self.pj, self.k,
                             self.l0)

    def accumulate(self, model: RigidModel, state: RigidState, F: FloatArray,
                   tau: FloatArray) -> None:
        spring_forces(state.X, state.theta, self.i, self.pi, self.j, self.pj, self.k, self.l0,
                      F, tau)


# --- wind --------------------------------------------------------------------------------


def wind_forces(X: FloatArray, theta: FloatArray, V: FloatArray, omega: FloatArray,
                body_vertices: FloatArray, owner: IntArray, following: IntArray, beta: float,
                w: FloatArray, points: int, F: FloatArray, tau: FloatArray) -> None:
    """Add the wind's force on every edge, sampled at ``points`` points per edge.

    Edge e = x_{i+1} - x_i of length l, outward normal n = (-e.y, e.x) / l (vertices
    clockwise); samples p = x_i + ((j + 0.5) / P) e; the body's velocity there
    v = V + omega perp(p - X); force beta (l / P) ((w - v)·n) n at p. Zero-length edges
    push nothing.
    """
    if body_vertices.shape[0] == 0:
        return
    world = world_points(X, theta, owner, body_vertices)
    e = world[following] - world
    length = np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1])
    keep = length > 0
    e, length, start, body = e[keep], length[keep], world[keep], owner[keep]
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / length[:, None]
    frac = (np.arange(points, dtype=np.float64) + 0.5) / points           # (P,)
    p = start[:, None, :] + frac[None, :, None] * e[:, None, :]           # (E, P, 2)
    arm = p - X[body][:, None, :]
    v = V[body][:, None, :] + omega[body][:, None, None] * perp(arm)
    rel = ((w[None, None, :] - v) * n[:, None, :]).sum(axis=2)            # (E, P)
    f = (beta * (length / points))[:, None, None] * rel[:, :, None] * n[:, None, :]
    # summed edge by edge, sample by sample, as the original loops
    rows = np.repeat(body, points)
    np.add.at(F, rows, f.reshape(-1, 2))
    np.add.at(tau, rows, cross(arm, f).reshape(-1))


class WindForce(RigidForce):
    xml_name = "rigidbodywindforce"

    def __init__(self, beta: float, fx: float, fy: float, points: int):
        self.beta, self.points = beta, points
        self.w = np.array([fx, fy], dtype=np.float64)

    @classmethod
    def from_scene(cls, scene: RigidScene) -> list[RigidForce]:
        return [cls(w.beta, w.fx, w.fy, w.pointsperedge) for w in scene.winds]

    def accumulate(self, model: RigidModel, state: RigidState, F: FloatArray,
                   tau: FloatArray) -> None:
        wind_forces(state.X, state.theta, state.V, state.omega, model.body_vertices,
                    model.owner, model.following, self.beta, self.w, self.points, F, tau)


BUILTIN_RIGID_FORCES: dict[str, type[RigidForce]] = {
    cls.xml_name: cls for cls in (GravityForce, SpringForce, WindForce)}
"""The built-in forces by XML name, in the order a step applies them."""
