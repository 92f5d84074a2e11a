"""Force types known only by their description, for checking scenes where their code is not.

The server never runs users' code, but the scenes a user edits name the force
types of that code. ``described_force(Force.describe())`` makes a stand-in class
that reads and checks the declared parameters exactly as the real class would
(the rules of :class:`~fosssim.forces.base.Param`); the worker that holds the
code checks the rest and simulates.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fosssim.forces.base import Force, FloatArray, Param

__all__ = ["described_force", "DescribedForce"]


class DescribedForce(Force):
    """A force type's declarations without its code: cannot be simulated."""

    def add_gradient(self, x: FloatArray, v: FloatArray, grad: FloatArray) -> None:
        raise RuntimeError(f"<{self.xml_name}> is defined by code that runs elsewhere")


def described_force(d: Mapping[str, Any]) -> type[Force]:
    """A :class:`DescribedForce` subclass from ``Force.describe()``'s output."""
    params = tuple(Param(name=str(p["name"]), kind=p.get("kind", "float"),
                         default=None if p.get("required", True) else p.get("default", 0.0),
                         rule=p.get("rule", "any"), doc=str(p.get("doc", "")))
                   for p in d.get("params", []))
    attrs = {
        "xml_name": str(d["type"]),
        "params": params,
        "description": str(d.get("description", "")),
        "has_energy": bool(d.get("has_energy", True)),
        "has_hess_x": bool(d.get("has_hess_x", False)),
        "has_hess_v": bool(d.get("has_hess_v", False)),
    }
    return type(f"Described_{d['type']}", (DescribedForce,), attrs)
