"""Simple collisions and the penalty force: fill in the six hooks below.

Each is called for one contact. Vectors are numpy arrays of shape (2,); masses are floats,
inf for a fixed particle; n is the unit normal from particle 1 to the other body.
"""

import numpy as np

import fosssim


@fosssim.register_collision_hook("particle-particle-response")
def particle_particle(m1, m2, v1, v2, n, cor):
    """The velocity changes (dv1, dv2) of two colliding particles."""
    raise NotImplementedError("fill in particle_particle")


@fosssim.register_collision_hook("particle-edge-response")
def particle_edge(m1, m2, m3, v1, v2, v3, alpha, n, cor):
    """The velocity changes (dv1, dv2, dv3) of particle 1 and the edge's ends 2 and 3."""
    raise NotImplementedError("fill in particle_edge")


@fosssim.register_collision_hook("particle-halfplane-response")
def particle_halfplane(m1, v1, n, cor):
    """The velocity change dv1 of a particle bouncing off a halfplane."""
    raise NotImplementedError("fill in particle_halfplane")


@fosssim.register_collision_hook("penalty-particle-particle")
def penalty_particle_particle(x1, x2, r1, r2, k, h):
    """dU/dx of the two particles, [row 1, row 2]."""
    raise NotImplementedError("fill in penalty_particle_particle")


@fosssim.register_collision_hook("penalty-particle-edge")
def penalty_particle_edge(x1, x2, x3, r1, r_edge, k, h):
    """dU/dx of the particle and the edge's two ends, [row 1, row 2, row 3]."""
    raise NotImplementedError("fill in penalty_particle_edge")


@fosssim.register_collision_hook("penalty-particle-halfplane")
def penalty_particle_halfplane(x1, p, nh, r1, k, h):
    """dU/dx of the particle, [row 1]; p is a point of the halfplane, nh its normal."""
    raise NotImplementedError("fill in penalty_particle_halfplane")
