"""The scene part of stable fluids: what a ``<simtype type="stable-fluids">`` file describes.

The course's settings are the velocity pattern, the diffusion and viscosity
coefficients, the advect and project switches and the duration; the original
fixes the grid (N = 64), the step (dt = 0.01) and the Gauss-Seidel sweeps (20).
Beyond the course, a scene may change those three, add dye (marker density)
blobs, dye and velocity sources, and vorticity confinement; every extra is off
(or at the original's value) by default, so a course scene runs exactly as there.

Coordinates of blobs and sources are fractions of the box: ``x`` from the left
wall (0) to the right (1), ``y`` from the top wall (0) down to the bottom (1),
the grid's row axis.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from fosssim.kinds.stepping import steps_for
from fosssim.scene import Problem

__all__ = ["FluidScene", "DyeBlob", "FluidSource", "check_fluid_scene",
           "COURSE_N", "COURSE_DT", "COURSE_ITERATIONS", "MAX_N"]

COURSE_N = 64
COURSE_DT = 0.01
COURSE_ITERATIONS = 20
MAX_N = 1024


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class DyeBlob(_Model):
    """Dye present at t = 0: ``amount`` (density units) in a disc of ``radius`` (box fractions)."""

    x: float
    y: float
    radius: float = 0.05
    amount: float = 1.0


class FluidSource(_Model):
    """A source acting at every step in a disc of ``radius`` (box fractions) around (x, y).

    ``dye``: density added per second to each cell in the disc; ``u``, ``v``:
    velocity added per second (an acceleration, in the units of the velocity
    field) to the faces in the disc, u rightwards and v downwards.
    """

    x: float
    y: float
    radius: float = 0.05
    dye: float = 0.0
    u: float = 0.0
    v: float = 0.0


class FluidScene(_Model):
    """A stable-fluids scene with every default filled in."""

    simtype: Literal["stable-fluids"] = "stable-fluids"
    description: str = ""
    duration: float = 0.3
    pattern: int = Field(0, description="<velocityfieldpattern code=...>")
    diff: float = Field(0.0, description="<diffusion diff=...>: of the dye only")
    visc: float = Field(0.0, description="<viscosity visc=...>: of the velocity")
    advect: bool = True
    project: bool = True
    # beyond the course
    n: int = Field(COURSE_N, description="cells per side")
    dt: float = COURSE_DT
    iterations: int = Field(COURSE_ITERATIONS, description="Gauss-Seidel sweeps per solve")
    vorticity: float = Field(0.0, description="vorticity confinement strength; 0 = off")
    dye: list[DyeBlob] = Field(default_factory=list)
    sources: list[FluidSource] = Field(default_factory=list)

    @property
    def num_steps(self) -> int:
        """Steps the original takes: ceil(duration / dt) in float64 (0.3 s: 30 steps)."""
        return steps_for(self.duration, self.dt)

    @property
    def is_course_scene(self) -> bool:
        """True when no extra is in use: the original would run this scene the same."""
        return (self.n == COURSE_N and self.dt == COURSE_DT
                and self.iterations == COURSE_ITERATIONS and self.vorticity == 0
                and not self.dye and not self.sources)


def check_fluid_scene(scene: FluidScene) -> list[Problem]:
    """Every rule a fluid scene must meet; located by element (XML name) and attribute."""
    out: list[Problem] = []

    def bad(kind: str, index: int | None, attr: str, msg: str) -> None:
        out.append(Problem(kind, index, attr, msg))

    def finite_nonneg(kind: str, index: int | None, attr: str, value: float, what: str) -> None:
        if not (math.isfinite(value) and value >= 0):
            bad(kind, index, attr, f"{what} must be a number >= 0, got {value!r}")

    finite_nonneg("duration", None, "time", scene.duration, "duration")
    finite_nonneg("diffusion", None, "diff", scene.diff, "the diffusion coefficient")
    finite_nonneg("viscosity", None, "visc", scene.visc, "the viscosity")
    finite_nonneg("vorticityconfinement", None, "epsilon", scene.vorticity,
                  "the vorticity confinement strength")
    if not 2 <= scene.n <= MAX_N:
        bad("fluidgrid", None, "n", f"the grid needs 2..{MAX_N} cells per side, got {scene.n}")
    if not (math.isfinite(scene.dt) and scene.dt > 0):
        bad("fluidgrid", None, "dt", f"dt must be a positive number, got {scene.dt!r}")
    if not 0 <= scene.iterations <= 10000:
        bad("fluidgrid", None, "iterations", f"expected 0..10000 sweeps, got {scene.iterations}")
    for kind, items in (("fluiddye", scene.dye), ("fluidsource", scene.sources)):
        for k, item in enumerate(items):
            for attr in ("x", "y"):
                value = getattr(item, attr)
                if not (math.isfinite(value) and 0 <= value <= 1):
                    bad(kind, k, attr, f"must be in [0, 1] (a fraction of the box), got {value!r}")
            if not (math.isfinite(item.radius) and item.radius > 0):
                bad(kind, k, "radius", f"radius must be > 0, got {item.radius!r}")
            for attr in ("amount",) if kind == "fluiddye" else ("dye", "u", "v"):
                value = getattr(item, attr)
                if not math.isfinite(value):
                    bad(kind, k, attr, f"must be a finite number, got {value!r}")
    return out
