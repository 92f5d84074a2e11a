"""Elastic bodies: the elastic spring, the bending hinge and the constant strain triangle.

Fill in the parts marked below. Each force is written one instance at a time: x and v hold
the rows of the instance's particles (in the order of its particle parameters), p its
parameters; self.system.x0 holds the scene's positions (flat, particle i at [2i, 2i+1]).
"""

import numpy as np

import fosssim
from fosssim import Param
from fosssim.forces.elastic_cst import ElasticBodyCSTForce


@fosssim.register_force
class ElasticSpring(fosssim.InstanceForce):
    xml_name = "elasticbodyspringforce"
    order = 10
    params = (Param("i1", "particle"), Param("i2", "particle"),
              Param("alpha", rule="nonnegative"), Param("l0", rule="positive"))

    def energy(self, x, v, p):
        return 0.0  # optional: W, for the energy plot (not checked)

    def gradient(self, x, v, p):
        # dW/dx of the two particles, shape (2, 2)
        raise NotImplementedError("fill in ElasticSpring.gradient")

    def hess_x(self, x, v, p):
        # d2W/dx2 of the two particles, shape (4, 4): implicit Euler needs it
        raise NotImplementedError("fill in ElasticSpring.hess_x")


@fosssim.register_force
class Bending(fosssim.InstanceForce):
    xml_name = "elasticbodybendingforce"
    order = 11
    params = (Param("i1", "particle"), Param("i2", "particle"), Param("i3", "particle"),
              Param("alpha", rule="nonnegative"), Param("theta0"))

    def energy(self, x, v, p):
        return 0.0  # optional: W, for the energy plot (not checked)

    def gradient(self, x, v, p):
        # dW/dx of the three particles (x[1] is the hinge), shape (3, 2)
        raise NotImplementedError("fill in Bending.gradient")


@fosssim.register_force
class ConstantStrainTriangle(fosssim.InstanceForce):
    xml_name = "elasticbodycstforce"
    order = 12
    # i1 i2 i3 youngsmodulus poissonratio and the rest positions xb1x ... xb3y (their
    # defaults: the particles' scene positions)
    params = ElasticBodyCSTForce.params

    def energy(self, x, v, p):
        return 0.0  # optional: W, for the energy plot (not checked)

    def gradient(self, x, v, p):
        # dW/dx of the three vertices, shape (3, 2); p["xb1x"], p["xb1y"], ... the rest shape
        raise NotImplementedError("fill in ConstantStrainTriangle.gradient")
