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
    if system.scene.collision_type not in ("none",):
        raise _unsupported(system)
    return []


def handler_for(system: System) -> CollisionHandler | None:
    if system.scene.collision_type not in ("none",):
        raise _unsupported(system)
    return None
