"""Built-in forces; ``BUILTIN_FORCES`` is the list ``Catalogue.builtin()`` is made of."""

from fosssim.forces.base import Force, Param
from fosssim.forces.constant import ConstantForce
from fosssim.forces.drag import DragDamping
from fosssim.forces.elastic_bending import ElasticBodyBendingForce
from fosssim.forces.elastic_cst import ElasticBodyCSTForce
from fosssim.forces.elastic_spring import ElasticBodySpringForce
from fosssim.forces.gravitational import GravitationalForce
from fosssim.forces.simple_gravity import SimpleGravity
from fosssim.forces.spring import SpringForce
from fosssim.forces.vortex import VortexForce

BUILTIN_FORCES: tuple[type[Force], ...] = (
    SpringForce, SimpleGravity, GravitationalForce, ConstantForce, DragDamping, VortexForce,
    ElasticBodySpringForce, ElasticBodyBendingForce, ElasticBodyCSTForce,
)

__all__ = [
    "BUILTIN_FORCES",
    "Force",
    "Param",
    "SpringForce",
    "SimpleGravity",
    "GravitationalForce",
    "ConstantForce",
    "DragDamping",
    "VortexForce",
    "ElasticBodySpringForce",
    "ElasticBodyBendingForce",
    "ElasticBodyCSTForce",
]
