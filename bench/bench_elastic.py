"""Benchmark: a 100x100-cell elastic sheet (20,000 constant strain triangles,
10,201 particles) clamped on one side, under implicit Euler, dt = 0.01.

Measures steps per second of fosssim (vectorized forces, cached sparse pattern,
the implicit integrators' own solver: LDL^T with a reused symbolic factorization
for these symmetric systems) next to a baseline run in the same process: the same Newton iteration
with a per-triangle Python loop for gradient and Hessian (as a straight port of
the course's C++ would do), a fresh COO assembly each iteration and
scipy.sparse.linalg.spsolve. Both start from the same state; the script checks
that they end in the same state before printing the ratio.

    python bench/bench_elastic.py [--cells 100] [--steps 3] [--baseline-steps 1]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fosssim import mesh
from fosssim.forces.elastic_cst import ElasticBodyCSTForce
from fosssim.integrators.implicit_euler import TOLERANCE
from fosssim.simulation import Simulation
from fosssim.system import System


def sheet(cells: int):
    return mesh.rectangle((2.0, 2.0), (cells, cells), fixed="left",
                          material=mesh.Material(youngsmodulus=1000.0, poissonratio=0.3),
                          setup=mesh.Setup(integrator="implicit-euler", dt=0.01, gravity=9.81))


class LoopBaseline:
    """Implicit Euler with one Python iteration per triangle and a fresh sparse matrix."""

    def __init__(self, system: System):
        cst = next(f for f in system.forces if isinstance(f, ElasticBodyCSTForce))
        self.tris = cst.triples().tolist()
        self.G = list(cst.G)
        self.k = cst.k.tolist()
        self.nu = cst.nu.tolist()
        self.m = system.m
        self.fixed = system.fixed_dofs
        self.g = np.zeros(2 * system.n)  # gravity's gradient: -m g
        self.g[1::2] = system.m[1::2] * 9.81

    def local(self, X: np.ndarray, t: int) -> tuple[np.ndarray, np.ndarray]:
        i1, i2, i3 = self.tris[t]
        G, k, nu = self.G[t], self.k[t], self.nu[t]
        F = np.column_stack([X[i2] - X[i1], X[i3] - X[i1]]) @ G
        a, b, c, d = F[0, 0], F[1, 0], F[0, 1], F[1, 1]
        exx, eyy, exy = a * a + b * b - 1, c * c + d * d - 1, a * c + b * d
        P = np.array([[2 * (exx + nu * eyy), 2 * (1 - nu) * exy],
                      [2 * (1 - nu) * exy, 2 * (eyy + nu * exx)]])
        beta = np.column_stack([-(G[0] + G[1]), G[0], G[1]])
        grad = (2 * k * (F @ P @ beta)).T.ravel()
        J = np.zeros((3, 6))
        for n in range(3):
            J[0, 2 * n:2 * n + 2] = 2 * beta[0, n] * F[:, 0]
            J[1, 2 * n:2 * n + 2] = 2 * beta[1, n] * F[:, 1]
            J[2, 2 * n:2 * n + 2] = beta[0, n] * F[:, 1] + beta[1, n] * F[:, 0]
        Q = np.array([[1, nu, 0], [nu, 1, 0], [0, 0, 2 * (1 - nu)]])
        hess = 2 * k * (J.T @ Q @ J + np.kron(beta.T @ P @ beta, np.eye(2)))
        return grad, hess

    def gradient_and_matrix(self, x: np.ndarray, dt: float) -> tuple[np.ndarray, sp.csc_matrix]:
        X = x.reshape(-1, 2)
        grad = self.g.copy()
        rows, cols, vals = [], [], []
        for t, (i1, i2, i3) in enumerate(self.tris):
            g, h = self.local(X, t)
            dofs = [2 * i1, 2 * i1 + 1, 2 * i2, 2 * i2 + 1, 2 * i3, 2 * i3 + 1]
            for a in range(6):
                grad[dofs[a]] += g[a]
            rows.extend(np.repeat(dofs, 6))
            cols.extend(np.tile(dofs, 6))
            vals.extend((dt * dt * h).ravel())
        n = len(x)
        A = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
        A = A + sp.diags(self.m)
        keep = sp.diags((~self.fixed).astype(float))
        A = keep @ A @ keep + sp.diags(self.fixed.astype(float))
        return grad, A.tocsc()

    def step(self, x: np.ndarray, v: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        dx, dv = dt * v, np.zeros_like(v)
        while True:
            grad, A = self.gradient_and_matrix(x + dx, dt)
            rhs = -dt * grad - self.m * dv
            rhs[self.fixed] = 0.0
            ddv = spla.spsolve(A, rhs)
            dv = dv + ddv
            dx = dt * (v + dv)
            if np.linalg.norm(ddv) < TOLERANCE:
                return x + dx, v + dv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", type=int, default=100)
    ap.add_argument("--steps", type=int, default=3, help="fosssim steps to time")
    ap.add_argument("--baseline-steps", type=int, default=1, help="baseline steps to time")
    args = ap.parse_args()
    sim = Simulation(sheet(args.cells))
    n_tri = sum(isinstance(f, ElasticBodyCSTForce) and f.count for f in sim.system.forces)
    sim.step()  # warm up: builds the cached sparse pattern
    x0, v0 = sim.x.copy(), sim.v.copy()

    start = time.perf_counter()
    for _ in range(args.steps):
        sim.step()
    fast = args.steps / (time.perf_counter() - start)

    base = LoopBaseline(sim.system)
    x, v = x0, v0
    start = time.perf_counter()
    for _ in range(args.baseline_steps):
        x, v = base.step(x, v, sim.dt)
    slow = args.baseline_steps / (time.perf_counter() - start)

    sim.set_state(x0, v0)
    for _ in range(args.baseline_steps):
        sim.step()
    diff = max(float(np.abs(sim.x - x).max()), float(np.abs(sim.v - v).max()))
    assert diff < 1e-8, f"baseline and fosssim disagree by {diff:.3g}"

    print(f"elastic sheet {args.cells}x{args.cells} cells: {sim.system.n} particles, "
          f"{n_tri} CST triangles, implicit Euler dt {sim.dt:g}")
    print(f"  fosssim  (vectorized, cached pattern, LDL^T)     {fast:8.3f} steps/s")
    print(f"  baseline (per-triangle loop, fresh COO, spsolve) {slow:8.3f} steps/s")
    print(f"  ratio {fast / slow:.1f}x   (states agree to {diff:.1e})")


if __name__ == "__main__":
    main()
