"""The scene part of rigid bodies: what a ``<simtype type="rigid-body">`` file describes.

A rigid-body scene (the course's Theme 3) is a pool of mass points
(``<rigidbodyvertex x y m/>``, indexed in file order), bodies that each take
at least two of them as their polygon (clockwise), a step rule (explicit or
symplectic Euler with a dt), forces (gravity, springs, wind), and optionally
contact handling between the bodies (all-pairs detection and one of four
responses). Units: metres, kilograms, seconds, radians.

Every default of the original is filled in when a scene is read, so a
RigidScene is complete; :func:`check_rigid_scene` states every rule it must
meet, located by XML element name, index and attribute.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from fosssim.kinds.stepping import steps_for
from fosssim.scene import Problem, Viewport

__all__ = ["RigidScene", "RigidVertex", "RigidBody", "RigidGravity", "RigidSpring",
           "RigidWind", "RigidCollision", "check_rigid_scene", "RIGID_INTEGRATORS",
           "RESPONSES", "DETECTIONS", "MAX_VERTICES", "MAX_WIND_POINTS"]

RIGID_INTEGRATORS = ("explicit-euler", "symplectic-euler")
RESPONSES = ("lcp", "velocity-projection", "gr-lcp", "gr-velocity-projection")
DETECTIONS = ("all-pairs",)
# Bounds that keep a run's memory and a step's time finite for any file: a scene of more
# vertices or wind samples than these is refused with its reason, not left to run out of memory.
MAX_VERTICES = 100_000
MAX_WIND_POINTS = 10_000


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class RigidVertex(_Model):
    """One mass point of the pool: position (m) at t = 0 and mass (kg, > 0)."""

    x: float
    y: float
    m: float


class RigidBody(_Model):
    """A body: the indices of its vertices (>= 2, clockwise), velocity of its centre of mass
    (m/s), angular velocity (rad/s), collision radius ``r`` (m, > 0) and whether it is fixed
    (never integrated; it keeps its file velocity)."""

    vertices: list[int]
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0
    r: float = 0.1
    fixed: bool = False


class RigidGravity(_Model):
    """A uniform acceleration (m/s²): force M·g on every body."""

    fx: float
    fy: float


class RigidSpring(_Model):
    """A zero-mass spring between two points. ``i`` / ``j``: a body index, or -1 for a point
    fixed in the world at (pix, piy) / (pjx, pjy); for a body, the point is a body-space
    offset from its centre of mass at theta = 0. ``k`` in N/m, ``l0`` rest length in m."""

    i: int
    pix: float
    piy: float
    j: int
    pjx: float
    pjy: float
    k: float
    l0: float


class RigidWind(_Model):
    """Wind of velocity (fx, fy) (m/s) pushing on every edge in proportion ``beta`` (kg/(m·s))
    to the normal relative speed, sampled at ``pointsperedge`` points per edge."""

    beta: float
    fx: float
    fy: float
    pointsperedge: int


class RigidCollision(_Model):
    """Contact handling: detection (only "all-pairs") and the response to the contacts."""

    detection: str = "all-pairs"
    response: str = "lcp"


class RigidScene(_Model):
    """A rigid-body scene with every default filled in."""

    simtype: Literal["rigid-body"] = "rigid-body"
    description: str = ""
    duration: float = 1.0
    integrator: str = Field("symplectic-euler", description="<rigidbodyintegrator type=...>")
    dt: float = Field(0.01, description="<rigidbodyintegrator dt=...> (s)")
    maxsimfreq: float = 100.0
    viewport: Viewport | None = None
    vertices: list[RigidVertex] = Field(default_factory=list)
    bodies: list[RigidBody] = Field(default_factory=list)
    gravity: list[RigidGravity] = Field(default_factory=list)
    springs: list[RigidSpring] = Field(default_factory=list)
    winds: list[RigidWind] = Field(default_factory=list)
    collision: RigidCollision | None = None

    @property
    def num_steps(self) -> int:
        """Steps the original takes: ceil(duration / dt) in float64."""
        return steps_for(self.duration, self.dt)


def check_rigid_scene(scene: RigidScene,
                      integrators: Collection[str] = RIGID_INTEGRATORS) -> list[Problem]:
    """Every rule a rigid-body scene must meet; empty when it is fine.

    ``integrators``: the names a run knows (a catalogue's; default the course's two).
    Problems are located by XML element name (``rigidbody``, ``rigidbodyvertex``...),
    index among elements of that name, and attribute.
    """
    out: list[Problem] = []

    def bad(kind: str, index: int | None, attr: str | None, msg: str) -> None:
        out.append(Problem(kind, index, attr, msg))

    def finite(kind: str, index: int | None, attrs: tuple[str, ...], item: object) -> None:
        for a in attrs:
            value = getattr(item, a)
            if not math.isfinite(value):
                bad(kind, index, a, f"must be a finite number, got {value!r}")

    if not (math.isfinite(scene.duration) and scene.duration >= 0):
        bad("duration", None, "time", f"duration must be a number >= 0, got {scene.duration!r}")
    if scene.integrator not in integrators:
        bad("rigidbodyintegrator", None, "type", f"unknown integrator '{scene.integrator}'; "
            f"expected one of {', '.join(integrators)}")
    if not (math.isfinite(scene.dt) and scene.dt > 0):
        bad("rigidbodyintegrator", None, "dt", f"dt must be a positive number, got {scene.dt!r}")
    if not (math.isfinite(scene.maxsimfreq) and scene.maxsimfreq > 0):
        bad("maxsimfreq", None, "max", f"must be a positive number, got {scene.maxsimfreq!r}")
    if scene.viewport is not None:
        finite("viewport", None, ("cx", "cy", "size"), scene.viewport)

    nv = len(scene.vertices)
    if nv > MAX_VERTICES:
        bad("rigidbodyvertex", None, None,
            f"the scene has {nv:,} vertices; at most {MAX_VERTICES:,} are simulated")
    for k, v in enumerate(scene.vertices):
        finite("rigidbodyvertex", k, ("x", "y"), v)
        if not (math.isfinite(v.m) and v.m > 0):
            bad("rigidbodyvertex", k, "m", f"mass must be > 0, got {v.m!r}")

    nb = len(scene.bodies)
    for k, b in enumerate(scene.bodies):
        if len(b.vertices) < 2:
            bad("rigidbody", k, "p", f"a body needs at least 2 vertices (repeated p=\"index\"), "
                f"got {len(b.vertices)}")
        wrong = [i for i in b.vertices if not 0 <= i < nv]
        if wrong:
            bad("rigidbody", k, "p", f"vertex index {wrong[0]} is out of range; the scene has "
                f"{nv} <rigidbodyvertex> (indices 0..{nv - 1})")
        elif len(b.vertices) >= 2:
            pts = {(scene.vertices[i].x, scene.vertices[i].y) for i in b.vertices}
            if len(pts) < 2:
                bad("rigidbody", k, "p", "the body's vertices all lie at one point "
                    "(its moment of inertia would be 0)")
        finite("rigidbody", k, ("vx", "vy", "omega"), b)
        if not (math.isfinite(b.r) and b.r > 0):
            bad("rigidbody", k, "r", f"the radius must be > 0, got {b.r!r}")

    for k, g in enumerate(scene.gravity):
        finite("rigidbodygravityforce", k, ("fx", "fy"), g)
    for k, s in enumerate(scene.springs):
        for attr in ("i", "j"):
            value = getattr(s, attr)
            if not -1 <= value < nb:
                bad("rigidbodyspringforce", k, attr, f"body index {value} is out of range; "
                    f"expected -1 (a point of the world) or 0..{nb - 1}")
        if s.i == -1 and s.j == -1:
            bad("rigidbodyspringforce", k, "j", "both ends are points of the world (-1); "
                "a spring needs a body at one end at least")
        finite("rigidbodyspringforce", k, ("pix", "piy", "pjx", "pjy", "k"), s)
        if not (math.isfinite(s.l0) and s.l0 >= 0):
            bad("rigidbodyspringforce", k, "l0", f"the rest length must be >= 0, got {s.l0!r}")
    for k, w in enumerate(scene.winds):
        finite("rigidbodywindforce", k, ("fx", "fy"), w)
        if not (math.isfinite(w.beta) and w.beta >= 0):
            bad("rigidbodywindforce", k, "beta", f"beta must be >= 0, got {w.beta!r}")
        if not 2 <= w.pointsperedge <= MAX_WIND_POINTS:
            bad("rigidbodywindforce", k, "pointsperedge",
                f"expected 2..{MAX_WIND_POINTS:,} points per edge, got {w.pointsperedge}")
    c = scene.collision
    if c is not None:
        if c.detection not in DETECTIONS:
            bad("rigidbodycollisionhandling", None, "detection", f"unknown detection "
                f"'{c.detection}'; expected {', '.join(DETECTIONS)}")
        if c.response not in RESPONSES:
            bad("rigidbodycollisionhandling", None, "response", f"unknown response "
                f"'{c.response}'; expected one of {', '.join(RESPONSES)}")
    return out
