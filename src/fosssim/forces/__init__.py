"""Built-in forces. Importing this package registers each under its XML name."""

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

__all__ = [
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
