"""Rigid-body scenes written for the tests (not the oracle's)."""

from __future__ import annotations

from fosssim.kinds.rigid import (RigidBody, RigidCollision, RigidGravity, RigidScene,
                                 RigidSpring, RigidVertex, RigidWind)


def polygon(points: list[tuple[float, float]], masses: list[float] | None = None) -> list[RigidVertex]:
    masses = masses or [1.0] * len(points)
    return [RigidVertex(x=x, y=y, m=m) for (x, y), m in zip(points, masses)]


def box(cx: float, cy: float, w: float, h: float) -> list[tuple[float, float]]:
    """A box's corners, clockwise from the top left."""
    return [(cx - w / 2, cy + h / 2), (cx + w / 2, cy + h / 2), (cx + w / 2, cy - h / 2),
            (cx - w / 2, cy - h / 2)]


def box_on_slab(response: str | None, vx: float = 0.4, vy: float = -2.0, omega: float = 1.5,
                gravity: float = -9.81, duration: float = 0.6,
                masses: list[float] | None = None) -> RigidScene:
    """A tilted-spinning box (body 0) dropped on a long fixed slab (body 1)."""
    verts = polygon(box(0.1, 0.9, 0.8, 0.5), masses) + polygon(box(0.0, -0.5, 8.0, 1.0))
    return RigidScene(
        duration=duration, integrator="symplectic-euler", dt=0.01, vertices=verts,
        bodies=[RigidBody(vertices=[0, 1, 2, 3], vx=vx, vy=vy, omega=omega, r=0.05),
                RigidBody(vertices=[4, 5, 6, 7], r=0.05, fixed=True)],
        gravity=[RigidGravity(fx=0.0, fy=gravity)] if gravity else [],
        collision=RigidCollision(response=response) if response else None)


def two_free_bodies(response: str, duration: float = 0.8) -> RigidScene:
    """A box and a triangle thrown at each other off-centre, nothing else (no gravity)."""
    verts = (polygon(box(-1.5, 0.0, 0.8, 0.6), [1.0, 2.0, 1.0, 1.5])
             + polygon([(1.0, 0.6), (1.6, -0.4), (0.6, -0.3)], [1.0, 1.0, 3.0]))
    return RigidScene(
        duration=duration, integrator="symplectic-euler", dt=0.005, vertices=verts,
        bodies=[RigidBody(vertices=[0, 1, 2, 3], vx=2.0, vy=0.1, omega=0.7, r=0.05),
                RigidBody(vertices=[4, 5, 6], vx=-1.5, vy=0.2, omega=-1.2, r=0.05)],
        collision=RigidCollision(response=response))


def sprung_pair() -> RigidScene:
    """Two bodies with a body-body and a body-world spring, gravity and wind (no contacts)."""
    verts = polygon(box(-1.0, 0.5, 1.0, 0.6), [1.0, 2.0, 0.5, 1.0]) + polygon(
        [(1.0, 1.0), (2.0, 0.0), (0.5, -0.5)], [1.0, 3.0, 1.0])
    return RigidScene(
        duration=0.5, integrator="explicit-euler", dt=0.01, vertices=verts,
        bodies=[RigidBody(vertices=[0, 1, 2, 3], vx=0.3, vy=-0.2, omega=0.8, r=0.1),
                RigidBody(vertices=[4, 5, 6], vx=-0.1, vy=0.5, omega=-0.4, r=0.1)],
        gravity=[RigidGravity(fx=0.5, fy=-9.81)],
        springs=[RigidSpring(i=0, pix=0.3, piy=0.2, j=1, pjx=-0.2, pjy=0.1, k=12.0, l0=1.5),
                 RigidSpring(i=-1, pix=-1.0, piy=3.0, j=0, pjx=-0.4, pjy=0.25, k=20.0, l0=1.0)],
        winds=[RigidWind(beta=0.7, fx=2.0, fy=-1.0, pointsperedge=4)])


def resting_box(response: str, vy: float) -> RigidScene:
    """A box whose bottom is 0.05 above a fixed slab (inside the radii's 0.1), moving at vy."""
    verts = polygon(box(0.0, 0.3, 0.8, 0.5)) + polygon(box(0.0, -0.5, 8.0, 1.0))
    return RigidScene(
        duration=0.05, integrator="symplectic-euler", dt=0.01, vertices=verts,
        bodies=[RigidBody(vertices=[0, 1, 2, 3], vy=vy, r=0.05),
                RigidBody(vertices=[4, 5, 6, 7], r=0.05, fixed=True)],
        collision=RigidCollision(response=response))
