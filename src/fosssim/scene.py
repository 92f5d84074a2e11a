"""The scene: what a FOSSSim scene file describes, as plain validated data.

A :class:`Scene` is the same whether it came from the course's XML or from the
JSON form the web app edits (``fosssim.io.xml`` and ``fosssim.io.json`` read and
write both, losslessly). It knows nothing of arrays or stepping: ``System``
compiles it for the integrators, ``Simulation`` steps it.

Every default of the original program is filled in when a scene is read, so a
Scene is always complete. :func:`check` states every rule a scene must meet and
returns the problems with their location (element kind, index, attribute);
readers translate locations into file lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

if TYPE_CHECKING:
    from fosssim.catalogue import Catalogue

__all__ = [
    "Particle",
    "Edge",
    "Halfplane",
    "ForceSpec",
    "Integrator",
    "Collision",
    "Viewport",
    "Color",
    "IndexedColor",
    "ParticlePath",
    "Scene",
    "Problem",
    "SceneError",
    "check",
    "COLLISION_TYPES",
    "SCENE_ELEMENTS",
    "DETECTION_TYPES",
    "DEFAULT_PARTICLE_COLOR",
    "DEFAULT_EDGE_COLOR",
    "DEFAULT_HALFPLANE_COLOR",
    "DEFAULT_BACKGROUND_COLOR",
]

DEFAULT_PARTICLE_COLOR = (0.651, 0.294, 0.0)
DEFAULT_EDGE_COLOR = (0.0, 0.388, 0.388)
DEFAULT_HALFPLANE_COLOR = (0.0, 0.0, 0.0)
DEFAULT_BACKGROUND_COLOR = (1.0, 1.0, 1.0)

# Elements of a scene file that are not forces: a force type cannot take one of these names.
SCENE_ELEMENTS = frozenset({
    "scene", "particle", "edge", "halfplane", "integrator", "duration", "maxsimfreq",
    "description", "viewport", "backgroundcolor", "collision", "collisiondetection", "simtype",
    "particlecolor", "edgecolor", "halfplanecolor", "particlepath", "scenetag"})

COLLISION_TYPES = ("none", "simple", "continuous-time", "hybrid", "penalty")
DETECTION_TYPES = ("allpairs", "contest")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=False)


class Particle(_Model):
    """One point mass. Position/velocity in scene units, mass > 0."""

    m: float = 1.0
    px: float = 0.0
    py: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    fixed: bool = False
    radius: float = 0.1


class Edge(_Model):
    """A segment between particles ``i`` and ``j``, drawn (and collided) as a capsule."""

    i: int
    j: int
    radius: float = 0.015


class Halfplane(_Model):
    """The solid side of the line through (px, py) opposite to the normal (nx, ny)."""

    px: float
    py: float
    nx: float
    ny: float


class ForceSpec(BaseModel):
    """One force instance: ``type`` is its XML element name; its parameters follow.

    The parameters (``edge``, ``k``, ``l0``...) are those the catalogue
    declares for the type; they are validated by :func:`check`, not here, so
    that forces registered at run time need no schema change.
    """

    model_config = ConfigDict(extra="allow")
    type: str

    @property
    def params(self) -> dict[str, Any]:
        return dict(self.model_extra or {})


class Integrator(_Model):
    type: str = "explicit-euler"
    dt: float = 0.01


class Collision(_Model):
    """Collision handling. Defaults depend on the type (see ``Collision.defaults``)."""

    type: str = "none"
    COR: float = 1.0
    k: float = 100.0
    thickness: float = 0.01
    maxiters: int = 10

    @staticmethod
    def defaults(type_: str) -> dict[str, float | int]:
        """The original's defaults for the attributes a collision type reads."""
        if type_ == "hybrid":
            return {"COR": 1.0, "k": 10.0, "thickness": 0.1, "maxiters": 10}
        return {"COR": 1.0, "k": 100.0, "thickness": 0.01, "maxiters": 10}

    @model_validator(mode="before")
    @classmethod
    def _type_defaults(cls, data: Any) -> Any:
        """Attributes left out take the defaults of the given type (hybrid's differ)."""
        if isinstance(data, dict):
            return {**cls.defaults(str(data.get("type", "none"))), **data}
        return data


class Viewport(_Model):
    cx: float
    cy: float
    size: float


class Color(_Model):
    r: float
    g: float
    b: float


class IndexedColor(_Model):
    i: int
    r: float
    g: float
    b: float


class ParticlePath(_Model):
    i: int
    duration: float
    r: float
    g: float
    b: float


# The step count of a scene whose duration / dt overflows: "more than can be counted".
MAX_STEPS = 2**63 - 1


def steps_for(duration: float, dt: float) -> int:
    """Steps the original takes for ``duration`` (s) at ``dt`` (s): ceil(duration / dt) in
    float64; a ratio too large for a float64 counts as ``MAX_STEPS``, more than any run takes,
    so that limits on runs refuse it. Every kind of simulation counts its steps so."""
    ratio = duration / dt
    return int(math.ceil(ratio)) if math.isfinite(ratio) else MAX_STEPS


class Scene(_Model):
    """A whole scene, with every default filled in."""

    description: str = ""
    simtype: str = "particle-system"
    duration: float = 1.0
    integrator: Integrator = Field(default_factory=Integrator)
    maxsimfreq: float = 100.0
    viewport: Viewport | None = None
    backgroundcolor: Color | None = None
    particles: list[Particle] = Field(default_factory=list)
    edges: list[Edge] = Field(default_factory=list)
    halfplanes: list[Halfplane] = Field(default_factory=list)
    forces: list[ForceSpec] = Field(default_factory=list)
    collision: Collision | None = None
    collisiondetection: str = "allpairs"
    particlecolors: list[IndexedColor] = Field(default_factory=list)
    edgecolors: list[IndexedColor] = Field(default_factory=list)
    halfplanecolors: list[IndexedColor] = Field(default_factory=list)
    particlepaths: list[ParticlePath] = Field(default_factory=list)
    tags: list[str] = Field(default_factory=list, description="<scenetag tag=...> values")

    @property
    def num_steps(self) -> int:
        """Steps the original takes: ceil(duration / dt) in float64.

        A ratio too large for a float64 (1e300 s at dt 1e-10) counts as ``MAX_STEPS``,
        more than any run could take, so that limits on runs refuse it.
        """
        return steps_for(self.duration, self.integrator.dt)

    @property
    def collision_type(self) -> str:
        return self.collision.type if self.collision is not None else "none"

    @property
    def records_impulses(self) -> bool:
        """Whether trajectory frames carry impulse records (spec: trajectory file)."""
        return self.collision_type in ("simple", "continuous-time", "hybrid")


# ---------------------------------------------------------------------------
# validation


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a scene.

    ``kind`` is the element name (``particle``, ``springforce``, ``integrator``),
    ``index`` its position among elements of its list (None for singletons),
    ``attribute`` the attribute at fault (None for the element as a whole).
    ``line`` is filled in by readers that know it.
    """

    kind: str
    index: int | None
    attribute: str | None
    message: str
    line: int | None = None
    file: str | None = None

    def where(self) -> str:
        loc = []
        if self.file is not None:
            loc.append(f"{self.file}:{self.line}" if self.line is not None else self.file)
        elif self.line is not None:
            loc.append(f"line {self.line}")
        elem = f"<{self.kind}>"
        if self.index is not None:
            elem += f" #{self.index}"
        loc.append(elem)
        if self.attribute is not None:
            loc.append(f"attribute '{self.attribute}'")
        return ", ".join(loc)

    def __str__(self) -> str:
        return f"{self.where()}: {self.message}"


class SceneError(ValueError):
    """A scene that cannot be simulated. ``problems`` lists every fault found."""

    def __init__(self, problems: list[Problem] | Problem | str):
        if isinstance(problems, str):
            problems = [Problem("scene", None, None, problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: list[Problem] = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


_OTHER_THEMES = {
    "rigid-body": "rigid bodies",
    "stable-fluids": "fluids",
}


def check(scene: Scene, catalogue: Catalogue | None = None) -> list[Problem]:
    """Every rule a scene must meet before it is simulated; empty when it is fine.

    Force and integrator names are looked up in ``catalogue`` (default:
    ``fosssim.catalogue.default()``, the built-ins under this process's user layer).
    """
    from fosssim import catalogue as cat  # late: the catalogue imports the force modules
    known = catalogue if catalogue is not None else cat.default()

    out: list[Problem] = []

    def bad(kind: str, index: int | None, attr: str | None, msg: str) -> None:
        out.append(Problem(kind, index, attr, msg))

    if scene.simtype == "stable-fluids":
        bad("simtype", None, "type", "a stable-fluids scene is a FluidScene "
            "(fosssim.kinds.fluids), not a particle-system Scene")
    elif scene.simtype == "rigid-body":
        bad("simtype", None, "type", "a rigid-body scene is a RigidScene "
            "(fosssim.kinds.rigid), not a particle-system Scene")
    elif scene.simtype != "particle-system":
        what = _OTHER_THEMES.get(scene.simtype)
        if what is None:
            bad("simtype", None, "type", f"unknown simulation type '{scene.simtype}'; "
                "expected particle-system")
        else:
            bad("simtype", None, "type", f"'{scene.simtype}' scenes ({what}) are not supported yet;"
                " only particle-system scenes run")

    integ = scene.integrator
    if integ.type not in known.integrator_names():
        bad("integrator", None, "type", f"unknown integrator '{integ.type}'; expected one of "
            + ", ".join(known.integrator_names()))
    if not (math.isfinite(integ.dt) and integ.dt > 0):
        bad("integrator", None, "dt", f"dt must be a positive number, got {integ.dt!r}")
    if not (math.isfinite(scene.duration) and scene.duration >= 0):
        bad("duration", None, "time", f"duration must be a number >= 0, got {scene.duration!r}")
    if not (math.isfinite(scene.maxsimfreq) and scene.maxsimfreq > 0):
        bad("maxsimfreq", None, "max", f"must be a positive number, got {scene.maxsimfreq!r}")

    n = len(scene.particles)
    for k, p in enumerate(scene.particles if not _particles_fine(scene.particles) else ()):
        for a in ("px", "py", "vx", "vy"):
            if not math.isfinite(getattr(p, a)):
                bad("particle", k, a, f"must be a finite number, got {getattr(p, a)!r}")
        if not (math.isfinite(p.m) and p.m > 0):
            bad("particle", k, "m", f"mass must be > 0, got {p.m!r}")
        if not (math.isfinite(p.radius) and p.radius >= 0):
            bad("particle", k, "radius", f"radius must be >= 0, got {p.radius!r}")

    def index_ok(kind: str, k: int, attr: str, value: int, count: int, of: str) -> bool:
        if not 0 <= value < count:
            bad(kind, k, attr, f"{of} index {value} out of range: the scene has {count} {of}s"
                + (f" (0..{count - 1})" if count else ""))
            return False
        return True

    for k, e in enumerate(scene.edges if not _edges_fine(scene.edges, n) else ()):
        ok = index_ok("edge", k, "i", e.i, n, "particle")
        ok = index_ok("edge", k, "j", e.j, n, "particle") and ok
        if ok and e.i == e.j:
            bad("edge", k, "j", f"an edge needs two different particles, both ends are {e.i}")
        if not (math.isfinite(e.radius) and e.radius >= 0):
            bad("edge", k, "radius", f"radius must be >= 0, got {e.radius!r}")

    for k, h in enumerate(scene.halfplanes):
        if h.nx == 0 and h.ny == 0:
            bad("halfplane", k, "nx", "the normal (nx, ny) must not be zero")
        for a in ("px", "py", "nx", "ny"):
            if not math.isfinite(getattr(h, a)):
                bad("halfplane", k, a, f"must be a finite number, got {getattr(h, a)!r}")

    counts = {"particle": n, "edge": len(scene.edges), "halfplane": len(scene.halfplanes)}
    per_type: dict[str, int] = {}
    for kind, run in _runs(scene.forces):  # a run of forces of one type: checked together
        k = per_type.get(kind, 0)
        per_type[kind] = k + len(run)
        cls = known.force_class(kind)
        if cls is None:
            for m in range(len(run)):
                bad(kind, k + m, None, "unknown force; expected one of "
                    + ", ".join(known.force_names()))
            continue
        out.extend(cls.check_all([f.model_extra or {} for f in run], k, counts, scene))

    c = scene.collision
    if c is not None:
        if c.type not in COLLISION_TYPES:
            bad("collision", None, "type", f"unknown collision type '{c.type}'; expected one of "
                + ", ".join(COLLISION_TYPES))
        if not (0.0 <= c.COR <= 1.0):
            bad("collision", None, "COR", f"coefficient of restitution must be in [0, 1], got {c.COR!r}")
        if not (math.isfinite(c.k) and c.k >= 0):
            bad("collision", None, "k", f"stiffness must be >= 0, got {c.k!r}")
        if not (math.isfinite(c.thickness) and c.thickness >= 0):
            bad("collision", None, "thickness", f"thickness must be >= 0, got {c.thickness!r}")
        if c.maxiters < 0:
            bad("collision", None, "maxiters", f"must be >= 0, got {c.maxiters!r}")
    if scene.collisiondetection not in DETECTION_TYPES:
        bad("collisiondetection", None, "type", f"unknown collision detection "
            f"'{scene.collisiondetection}'; expected one of " + ", ".join(DETECTION_TYPES))

    for kind, items, of in (("particlecolor", scene.particlecolors, "particle"),
                            ("edgecolor", scene.edgecolors, "edge"),
                            ("halfplanecolor", scene.halfplanecolors, "halfplane"),
                            ("particlepath", scene.particlepaths, "particle")):
        for k, item in enumerate(items):
            index_ok(kind, k, "i", item.i, counts[of], of)
    return out


# Screens of a scene's particles and edges, a column at a time (a large cloth has 100,000
# particles, checked on every load): True where the loops of `check` would find nothing.
# Their fields are float and int already (pydantic).
def _column(items: list[Any], name: str, dtype: type = float) -> np.ndarray:
    return np.fromiter((getattr(x, name) for x in items), dtype=dtype, count=len(items))


def _particles_fine(particles: list[Particle]) -> bool:
    try:
        return _particle_columns_fine(particles)
    except (OverflowError, TypeError, ValueError):  # not plain numbers: the loop says what
        return False


def _particle_columns_fine(particles: list[Particle]) -> bool:
    if not all(np.isfinite(_column(particles, a)).all() for a in ("px", "py", "vx", "vy")):
        return False
    m, radius = _column(particles, "m"), _column(particles, "radius")
    with np.errstate(invalid="ignore"):  # a NaN compares False: the loop words it
        return bool((m > 0).all() and np.isfinite(m).all()
                    and (radius >= 0).all() and np.isfinite(radius).all())


def _edges_fine(edges: list[Edge], n: int) -> bool:
    if not {type(e.i) for e in edges} | {type(e.j) for e in edges} <= {int}:
        return False  # (assigned after validation: a float would be truncated below)
    try:
        i, j = _column(edges, "i", np.int64), _column(edges, "j", np.int64)
        radius = _column(edges, "radius")
    except (OverflowError, TypeError, ValueError):  # past int64, or not numbers
        return False
    with np.errstate(invalid="ignore"):
        return bool(((i >= 0) & (i < n) & (j >= 0) & (j < n) & (i != j)).all()
                    and (radius >= 0).all() and np.isfinite(radius).all())


def _runs(forces: list[ForceSpec]) -> list[tuple[str, list[ForceSpec]]]:
    """The forces in file order, cut where the type changes: (type, its forces)."""
    out: list[tuple[str, list[ForceSpec]]] = []
    for f in forces:
        if out and out[-1][0] == f.type:
            out[-1][1].append(f)
        else:
            out.append((f.type, [f]))
    return out


def validate(scene: Scene, catalogue: Catalogue | None = None) -> Scene:
    """Return ``scene`` unchanged, or raise :class:`SceneError` with every problem."""
    problems = check(scene, catalogue)
    if problems:
        raise SceneError(problems)
    return scene
