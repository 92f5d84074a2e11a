"""Collision handling (Theme 2): what a scene's <collision> element adds to a System.

- :func:`forces_for`: forces that join the force loop (the penalty force).
- :func:`handler_for`: the response applied after each integrator step, or None.

A handler has ``handle(x_old, v_old, x_new, v_new, dt) -> list[Impulse]`` and
changes ``x_new``/``v_new`` in place.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from fosssim.impulse import Impulse
from fosssim.scene import Problem, SceneError

if TYPE_CHECKING:
    from fosssim.forces.base import Force
    from fosssim.system import System

FloatArray = NDArray[np.float64]


class CollisionHandler(Protocol):
    def handle(self, x_old: FloatArray, v_old: FloatArray, x_new: FloatArray,
               v_new: FloatArray, dt: float) -> list[Impulse]: ...


def _unsupported(system: System) -> SceneError:
    t = system.scene.collision_type
    return SceneError(Problem("collision", None, "type",
                              f"collision handling '{t}' is not supported yet"))


def forces_for(system: System) -> list[Force]:
    """Forces the collision type adds to the force loop: the penalty force, or none."""
    c = system.scene.collision
    if c is None or c.type in ("none", "simple", "continuous-time"):
        return []
    if c.type in ("penalty", "hybrid"):
        from fosssim.collisions.penalty import PenaltyForce
        return [PenaltyForce(system, c.k, c.thickness)]
    raise _unsupported(system)


def handler_for(system: System) -> CollisionHandler | None:
    """The response after each integrator step, or None (no collisions, or penalty only)."""
    t = system.scene.collision_type
    if t in ("none", "penalty"):
        return None
    if t == "simple":
        from fosssim.collisions.simple import SimpleCollisions
        return SimpleCollisions(system)
    if t == "continuous-time":
        from fosssim.collisions.ccd import ContinuousTimeCollisions
        return ContinuousTimeCollisions(system)
    if t == "hybrid":
        from fosssim.collisions.hybrid import HybridCollisions
        return HybridCollisions(system)
    raise _unsupported(system)
