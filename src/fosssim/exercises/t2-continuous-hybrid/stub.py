"""Continuous-time collision detection: fill in the three hooks below.

Over a step each particle moves on a straight line, x(t) = x + t dx for t in [0, 1]. Each
hook returns a list of polynomials in t (coefficient lists, highest degree first, e.g.
[a, b, c] for a t^2 + b t + c) that are all positive exactly where the pair overlaps and
approaches. Vectors are numpy arrays of shape (2,); numpy's np.polymul, np.polyadd and
np.polysub work on such coefficient lists.
"""

import numpy as np

import fosssim


@fosssim.register_collision_hook("ccd-particle-particle")
def ccd_particle_particle(x1, x2, dx1, dx2, r):
    """[overlap (degree 2), approach (degree 1)]; r = r1 + r2."""
    raise NotImplementedError("fill in ccd_particle_particle")


@fosssim.register_collision_hook("ccd-particle-halfplane")
def ccd_particle_halfplane(x1, dx1, p, nh, r):
    """[overlap, approach]; p a point of the halfplane, nh its normal (not unit), r = r1."""
    raise NotImplementedError("fill in ccd_particle_halfplane")


@fosssim.register_collision_hook("ccd-particle-edge")
def ccd_particle_edge(x1, x2, x3, dx1, dx2, dx3, r):
    """[overlap, inside at end 2, inside at end 3, approach]; the edge from 2 to 3."""
    raise NotImplementedError("fill in ccd_particle_edge")
