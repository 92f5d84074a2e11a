"""A correct solution of t2-simple-penalty."""

import numpy as np

import fosssim


@fosssim.register_collision_hook("particle-particle-response")
def particle_particle(m1, m2, v1, v2, n, cor):
    num = (1 + cor) * np.dot(v2 - v1, n)
    return num / (1 + m1 / m2) * n, -num / (m2 / m1 + 1) * n


@fosssim.register_collision_hook("particle-edge-response")
def particle_edge(m1, m2, m3, v1, v2, v3, alpha, n, cor):
    ve = v2 + alpha * (v3 - v2)
    num = (1 + cor) * np.dot(ve - v1, n)
    b = 1 - alpha
    d1 = 1 + b * b * m1 / m2 + alpha * alpha * m1 / m3
    d2 = m2 / m1 + b * b + alpha * alpha * m2 / m3
    d3 = m3 / m1 + b * b * m3 / m2 + alpha * alpha
    return num / d1 * n, -b * num / d2 * n, -alpha * num / d3 * n


@fosssim.register_collision_hook("particle-halfplane-response")
def particle_halfplane(m1, v1, n, cor):
    return -(1 + cor) * np.dot(v1, n) * n


@fosssim.register_collision_hook("penalty-particle-particle")
def penalty_particle_particle(x1, x2, r1, r2, k, h):
    n = x2 - x1
    l = np.linalg.norm(n)
    g = k * (l - r1 - r2 - h) * n / l
    return [-g, g]


@fosssim.register_collision_hook("penalty-particle-edge")
def penalty_particle_edge(x1, x2, x3, r1, r_edge, k, h):
    e = x3 - x2
    alpha = min(1.0, max(0.0, np.dot(x1 - x2, e) / np.dot(e, e)))
    n = x2 + alpha * e - x1
    l = np.linalg.norm(n)
    g = k * (l - r1 - r_edge - h) * n / l
    return [-g, (1 - alpha) * g, alpha * g]


@fosssim.register_collision_hook("penalty-particle-halfplane")
def penalty_particle_halfplane(x1, p, nh, r1, k, h):
    n = np.dot(p - x1, nh) / np.dot(nh, nh) * nh
    l = np.linalg.norm(n)
    g = k * (l - r1 - h) * n / l
    return [-g]
