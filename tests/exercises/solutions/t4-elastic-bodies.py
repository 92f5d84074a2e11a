"""A correct solution of t4-elastic-bodies."""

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
        return p["alpha"] / (2 * p["l0"]) * (np.linalg.norm(x[1] - x[0]) - p["l0"]) ** 2

    def gradient(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = p["alpha"] / p["l0"] * (l - p["l0"]) * d / l
        return np.array([-g, g])

    def hess_x(self, x, v, p):
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        n = d / l
        nn = np.outer(n, n)
        B = p["alpha"] / p["l0"] * (nn + (l - p["l0"]) / l * (np.eye(2) - nn))
        return np.block([[B, -B], [-B, B]])


def perp(e):
    return np.array([-e[1], e[0]])


@fosssim.register_force
class Bending(fosssim.InstanceForce):
    xml_name = "elasticbodybendingforce"
    order = 11
    params = (Param("i1", "particle"), Param("i2", "particle"), Param("i3", "particle"),
              Param("alpha", rule="nonnegative"), Param("theta0"))

    def rest_length(self, p):
        x0 = self.system.x0.reshape(-1, 2)
        return (np.linalg.norm(x0[p["i2"]] - x0[p["i1"]])
                + np.linalg.norm(x0[p["i3"]] - x0[p["i2"]]))

    def theta(self, x):
        e1, e2 = x[1] - x[0], x[2] - x[1]
        return np.arctan2(e1[0] * e2[1] - e1[1] * e2[0], e1 @ e2)

    def energy(self, x, v, p):
        return p["alpha"] * (self.theta(x) - p["theta0"]) ** 2 / (2 * self.rest_length(p))

    def gradient(self, x, v, p):
        e1, e2 = x[1] - x[0], x[2] - x[1]
        d1 = perp(e1) / (e1 @ e1)
        d3 = perp(e2) / (e2 @ e2)
        c = p["alpha"] * (self.theta(x) - p["theta0"]) / self.rest_length(p)
        return c * np.array([d1, -(d1 + d3), d3])


@fosssim.register_force
class ConstantStrainTriangle(fosssim.InstanceForce):
    xml_name = "elasticbodycstforce"
    order = 12
    params = ElasticBodyCSTForce.params

    def rest(self, p):
        xb = np.array([[p["xb1x"], p["xb1y"]], [p["xb2x"], p["xb2y"]], [p["xb3x"], p["xb3y"]]])
        Dm = np.column_stack([xb[1] - xb[0], xb[2] - xb[0]])
        return Dm, 0.5 * abs(np.linalg.det(Dm))

    def parts(self, x, p):
        Dm, area = self.rest(p)
        F = np.column_stack([x[1] - x[0], x[2] - x[0]]) @ np.linalg.inv(Dm)
        (a, c), (b, d) = F
        exx, eyy, exy = a * a + b * b - 1, c * c + d * d - 1, a * c + b * d
        nu = p["poissonratio"]
        k = p["youngsmodulus"] * area / (2 * (1 - nu * nu))
        return Dm, F, k, nu, exx, eyy, exy

    def energy(self, x, v, p):
        _, _, k, nu, exx, eyy, exy = self.parts(x, p)
        return k * (exx**2 + 2 * nu * exx * eyy + eyy**2 + 2 * (1 - nu) * exy**2)

    def gradient(self, x, v, p):
        Dm, F, k, nu, exx, eyy, exy = self.parts(x, p)
        wxx = k * (2 * exx + 2 * nu * eyy)
        wyy = k * (2 * eyy + 2 * nu * exx)
        wxy = k * 4 * (1 - nu) * exy
        P = np.column_stack([2 * wxx * F[:, 0] + wxy * F[:, 1],
                             2 * wyy * F[:, 1] + wxy * F[:, 0]])
        G = P @ np.linalg.inv(Dm).T
        return np.array([-(G[:, 0] + G[:, 1]), G[:, 0], G[:, 1]])
