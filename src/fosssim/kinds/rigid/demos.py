"""Built-in rigid-body demo scenes, written for this project (not course files).

Each demo is a function returning a :class:`~fosssim.kinds.rigid.RigidScene`; the
rigid-body page lists them in the order of ``RIGID_DEMOS``. Lengths in metres,
masses in kilograms (per vertex), times in seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from fosssim.kinds.rigid import RigidScene

__all__ = ["RIGID_DEMOS", "load_rigid_demo", "box_stack", "box_pendulum", "windmill",
           "clockwise", "box_vertices"]

Point = tuple[float, float]


def clockwise(points: list[Point]) -> list[Point]:
    """``points`` in clockwise order (as the course's bodies need): reversed when their
    signed area (shoelace, y up) is positive, i.e. when they run counter-clockwise."""
    area = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(points, points[1:] + points[:1]))
    return list(reversed(points)) if area > 0 else list(points)


def box_vertices(cx: float, cy: float, w: float, h: float) -> list[Point]:
    """A w x h box centred at (cx, cy), clockwise from its top-left corner."""
    return [(cx - w / 2, cy + h / 2), (cx + w / 2, cy + h / 2),
            (cx + w / 2, cy - h / 2), (cx - w / 2, cy - h / 2)]


class _Builder:
    """Collects the vertex pool and the bodies of a scene as plain data."""

    def __init__(self) -> None:
        self.vertices: list[dict[str, float]] = []
        self.bodies: list[dict[str, Any]] = []

    def body(self, points: list[Point], *, m: float = 1.0, r: float = 0.05, vx: float = 0.0,
             vy: float = 0.0, omega: float = 0.0, fixed: bool = False) -> int:
        start = len(self.vertices)
        self.vertices += [{"x": x, "y": y, "m": m} for x, y in clockwise(points)]
        self.bodies.append({"vertices": list(range(start, len(self.vertices))), "vx": vx,
                            "vy": vy, "omega": omega, "r": r, "fixed": fixed})
        return len(self.bodies) - 1


def box_stack() -> RigidScene:
    """Three boxes dropped onto each other on a fixed slab; inelastic contacts (LCP)."""
    b = _Builder()
    # Contacts act on velocities only (the course's model): a body resting on another sinks
    # by g dt² a step into the margin r_a + r_b until it passes through. dt = 1 ms and the
    # slab's wide margin keep the stack standing for about 20 s, longer than the demo.
    b.body(box_vertices(0.0, -0.25, 6.0, 0.5), fixed=True, r=0.15)
    for k in range(3):
        # 0.25 m of air under each box: they fall, land and come to rest on each other
        b.body(box_vertices(0.04 * k, 0.55 + 0.85 * k, 1.0, 0.6))
    return RigidScene.model_validate({
        "simtype": "rigid-body", "description": "A stack of three boxes falling onto a fixed "
        "slab and coming to rest on each other (inelastic LCP contacts).",
        "duration": 10.0, "integrator": "symplectic-euler", "dt": 0.001,
        "viewport": {"cx": 0.0, "cy": 1.0, "size": 1.8},
        "vertices": b.vertices, "bodies": b.bodies, "gravity": [{"fx": 0.0, "fy": -9.81}],
        "springs": [], "winds": [],
        "collision": {"detection": "all-pairs", "response": "lcp"},
    })


def box_pendulum(links: int = 3) -> RigidScene:
    """Boxes hung one below the other by springs, the first from a world point, released
    sideways: a swinging, tumbling chain."""
    b = _Builder()
    springs: list[dict[str, float]] = []
    anchor = (0.0, 3.0)
    h, w, l0 = 0.4, 0.7, 0.3
    for k in range(links):
        # laid out to the right of the anchor, so that the chain falls and swings
        cx = anchor[0] + 0.6 + (w + l0) * k + w / 2
        b.body(box_vertices(cx, anchor[1], w, h), r=0.03)
        if k == 0:
            springs.append({"i": -1, "pix": anchor[0], "piy": anchor[1], "j": 0,
                            "pjx": -w / 2, "pjy": 0.0, "k": 400.0, "l0": 0.6})
        else:
            springs.append({"i": k - 1, "pix": w / 2, "piy": 0.0, "j": k, "pjx": -w / 2,
                            "pjy": 0.0, "k": 400.0, "l0": l0})
    return RigidScene.model_validate({
        "simtype": "rigid-body", "description": f"A pendulum of {links} boxes linked by "
        "springs, the first hung from a point of the world, released sideways.",
        "duration": 20.0, "integrator": "symplectic-euler", "dt": 0.002,
        "viewport": {"cx": 0.8, "cy": 0.9, "size": 3.7},  # the whole swing
        "vertices": b.vertices, "bodies": b.bodies, "gravity": [{"fx": 0.0, "fy": -9.81}],
        "springs": springs, "winds": [], "collision": None,
    })


def windmill() -> RigidScene:
    """A vane on a fixed mast's hub, held at its centre of mass by a stiff spring, in a
    steady wind: the wind turns it until it lies along the wind."""
    b = _Builder()
    hub = (0.0, 0.0)
    b.body([(-0.15, -0.15), (-0.15, -3.0), (0.15, -3.0), (0.15, -0.15)], fixed=True, r=0.02)
    # The vane: an arrow, heavy at the tip (2 kg there, 1 kg elsewhere) so that its centre
    # of mass sits ahead of the middle of its tail; it starts across the wind.
    tip, tail = 1.2, -1.6
    pts = [(0.0, tip), (0.5, tail - 0.3), (0.0, tail), (-0.5, tail - 0.3)]
    masses = [2.0, 1.0, 1.0, 1.0]
    # vertices placed so that the centre of mass is at the hub
    M = sum(masses)
    cx = sum(m * x for m, (x, _) in zip(masses, pts)) / M
    cy = sum(m * y for m, (_, y) in zip(masses, pts)) / M
    angle = math.radians(60.0)  # start tilted, neither with nor across the wind
    c, s = math.cos(angle), math.sin(angle)
    placed = [(hub[0] + c * (x - cx) - s * (y - cy), hub[1] + s * (x - cx) + c * (y - cy))
              for x, y in pts]
    order = clockwise(placed)
    start = len(b.vertices)
    by_point = {p: m for p, m in zip(placed, masses)}
    b.vertices += [{"x": x, "y": y, "m": by_point[(x, y)]} for x, y in order]
    b.bodies.append({"vertices": list(range(start, len(b.vertices))), "vx": 0.0, "vy": 0.0,
                     "omega": 0.0, "r": 0.02, "fixed": False})
    # the pin: a stiff spring of rest length 0 from the hub (a world point) to the vane's
    # centre of mass (offset 0 in body space)
    springs = [{"i": -1, "pix": hub[0], "piy": hub[1], "j": 1, "pjx": 0.0, "pjy": 0.0,
                "k": 3000.0, "l0": 0.0}]
    return RigidScene.model_validate({
        "simtype": "rigid-body", "description": "A wind vane on a fixed mast, pinned at its "
        "centre of mass by a stiff spring: a steady wind turns it, it swings past and settles "
        "along the wind.",
        "duration": 20.0, "integrator": "symplectic-euler", "dt": 0.002,
        "viewport": {"cx": 0.0, "cy": -0.5, "size": 2.7},
        "vertices": b.vertices, "bodies": b.bodies, "gravity": [],
        "springs": springs, "winds": [{"beta": 1.0, "fx": 6.0, "fy": 0.0, "pointsperedge": 4}],
        "collision": None,
    })


RIGID_DEMOS: dict[str, Callable[[], RigidScene]] = {
    "rigid-box-stack": box_stack,
    "rigid-box-pendulum": box_pendulum,
    "rigid-windmill": windmill,
}


def load_rigid_demo(name: str) -> RigidScene:
    """The demo called ``name``; KeyError naming the demos there are."""
    try:
        return RIGID_DEMOS[name]()
    except KeyError:
        raise KeyError(f"no rigid-body demo named '{name}'; the demos are "
                       + ", ".join(RIGID_DEMOS)) from None
