"""A correct solution of t2-continuous-hybrid: the polynomials, with numpy's poly functions."""

import numpy as np

import fosssim


def moving(x, dx):
    """A point moving from x by dx over the step: its two coordinates as polynomials in t."""
    return [np.array([dx[0], x[0]]), np.array([dx[1], x[1]])]


def vsub(a, b):
    return [np.polysub(a[0], b[0]), np.polysub(a[1], b[1])]


def vdot(a, b):
    return np.polyadd(np.polymul(a[0], b[0]), np.polymul(a[1], b[1]))


def vscale(p, a):
    return [np.polymul(p, a[0]), np.polymul(p, a[1])]


@fosssim.register_collision_hook("ccd-particle-particle")
def ccd_particle_particle(x1, x2, dx1, dx2, r):
    d = x2 - x1
    u = dx2 - dx1
    return [[-u @ u, -2 * (u @ d), r * r - d @ d], [-u @ u, -(u @ d)]]


@fosssim.register_collision_hook("ccd-particle-halfplane")
def ccd_particle_halfplane(x1, dx1, p, nh, r):
    s = (p - x1) @ nh
    w = dx1 @ nh
    return [[-w * w, 2 * s * w, r * r * (nh @ nh) - s * s], [-w * w, s * w]]


@fosssim.register_collision_hook("ccd-particle-edge")
def ccd_particle_edge(x1, x2, x3, dx1, dx2, dx3, r):
    p1, p2, p3 = moving(x1, dx1), moving(x2, dx2), moving(x3, dx3)
    e32 = vsub(p3, p2)
    e21 = vsub(p2, p1)
    A = vdot(vsub(p1, p2), e32)
    G = vdot(e32, e32)
    D = vdot(e21, e21)
    overlap = np.polyadd(np.polysub(np.polymul(A, A), np.polymul(D, G)), r * r * G)
    inside = vdot(vsub(p1, p3), vsub(p2, p3))
    u = [np.array([dx1[0] - dx2[0]]), np.array([dx1[1] - dx2[1]])]
    w = [np.array([dx3[0] - dx2[0]]), np.array([dx3[1] - dx2[1]])]
    rel = vsub(vscale(G, u), vscale(A, w))
    normal = [np.polyadd(a, b) for a, b in zip(vscale(G, e21), vscale(A, e32))]
    return [overlap, A, inside, vdot(rel, normal)]
