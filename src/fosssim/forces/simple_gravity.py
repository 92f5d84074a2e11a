"""Uniform gravitational acceleration (spec: "simple gravity")."""

from __future__ import annotations

from typing import TYPE_CHECKING

from fosssim.forces.base import FloatArray, Param
from fosssim.forces.constant import UniformField

if TYPE_CHECKING:
    from fosssim.system import System


class SimpleGravity(UniformField):
    """Constant acceleration g on every particle: U = -sum_i m_i g . x_i."""

    xml_name = "simplegravity"
    order = 1
    params = (Param("fx", doc="acceleration, x component"),
              Param("fy", doc="acceleration, y component"))

    def weights(self, system: System) -> FloatArray:
        return system.m
