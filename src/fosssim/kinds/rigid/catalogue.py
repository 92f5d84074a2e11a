"""The rigid-body catalogue: forces and integrators by the names scene files use.

Like the particle systems' :class:`fosssim.catalogue.Catalogue`, it is passed
to the code that needs it (``compile_model(scene, catalogue)``), never looked
up globally. ``RigidCatalogue.builtin()`` holds the course's three forces and
two integrators; a user's module would add its own force classes (the
:class:`~fosssim.kinds.rigid.forces.RigidForce` interface) or integrators (the
``RigidIntegrator`` signature) to a copy, in the sandbox's worker, as it does
for particle systems.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fosssim.kinds.rigid.forces import RigidForce
    from fosssim.kinds.rigid.integrators import RigidIntegrator

__all__ = ["RigidCatalogue"]


class RigidCatalogue:
    """Force classes by XML name (applied in this order) and integrators by name."""

    def __init__(self, forces: Mapping[str, type[RigidForce]],
                 integrators: Mapping[str, RigidIntegrator]):
        self.forces: dict[str, type[RigidForce]] = dict(forces)
        self.integrators: dict[str, RigidIntegrator] = dict(integrators)

    @classmethod
    def builtin(cls) -> RigidCatalogue:
        from fosssim.kinds.rigid.forces import BUILTIN_RIGID_FORCES
        from fosssim.kinds.rigid.integrators import BUILTIN_RIGID_INTEGRATORS
        return cls(BUILTIN_RIGID_FORCES, BUILTIN_RIGID_INTEGRATORS)

    def with_force(self, cls_: type[RigidForce]) -> RigidCatalogue:
        """A copy with ``cls_`` added (or replacing the built-in of its name), applied last."""
        forces = {k: v for k, v in self.forces.items() if k != cls_.xml_name}
        forces[cls_.xml_name] = cls_
        return RigidCatalogue(forces, self.integrators)

    def with_integrator(self, name: str, fn: RigidIntegrator) -> RigidCatalogue:
        """A copy with the integrator ``fn`` under ``name``."""
        return RigidCatalogue(self.forces, {**self.integrators, name: fn})
