"""Benchmark: a 100x100-cell elastic sheet (20,000 constant strain triangles,
10,201 particles) clamped on one side, under implicit Euler, dt = 0.01; and a larger
sheet under symplectic Euler.

Measures steps per second of fosssim (vectorized forces, cached sparse pattern,
the implicit integrators' own solver: LDL^T with a reused symbolic factorization
for these symmetric systems) next to a baseline run in the same process: the same Newton iteration
with a per-triangle Python loop for gradient and Hessian (as a straight port of
the course's C++ would do), a fresh COO assembly each iteration and
scipy.sparse.linalg.spsolve. Both start from the same state; the script checks
that they end in the same state before printing the ratio. The same steps on the numpy
path (``FOSSSIM_KERNELS=numpy``: the triangles' gradient and Hessians without their
compiled twins) are timed too.

The symplectic part times two bodies: a sheet (``--explicit-cells``, default 300: 90,000
triangles) and a rod, a hair of elastic springs and bending hinges (``--rod-segments``,
default 100,000). fosssim's step (the compiled forces, then the general symplectic Euler's
compiled update) runs against a fused hand-written numba kernel that does the whole step
in one pass (each element's gradient scattered straight into the forces, gravity, the
update of v and x), and against the numpy path; the states after the steps must agree to
round-off.

    python bench/bench_elastic.py [--cells 100] [--steps 3] [--baseline-steps 1]
                                  [--explicit-cells 300] [--rod-segments 100000]
                                  [--explicit-steps 200]
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fosssim import mesh
from fosssim.forces.elastic_bending import ElasticBodyBendingForce
from fosssim.forces.elastic_cst import ElasticBodyCSTForce
from fosssim.forces.elastic_spring import ElasticBodySpringForce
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


@numba.njit(cache=True, fastmath=False)
def fused_cst_step(x, v, m, free, i1, i2, i3, G, beta, k, nu, g, dt):  # type: ignore[no-untyped-def]
    """One symplectic Euler step of CST triangles and gravity g (m/s^2, down), in place."""
    F = np.zeros(x.size)
    for t in range(i1.size):
        a, b, c = i1[t], i2[t], i3[t]
        x1, y1 = x[2 * a], x[2 * a + 1]
        e1x, e1y, e2x, e2y = x[2 * b] - x1, x[2 * b + 1] - y1, x[2 * c] - x1, x[2 * c + 1] - y1
        f00 = e1x * G[t, 0, 0] + e2x * G[t, 1, 0]
        f10 = e1y * G[t, 0, 0] + e2y * G[t, 1, 0]
        f01 = e1x * G[t, 0, 1] + e2x * G[t, 1, 1]
        f11 = e1y * G[t, 0, 1] + e2y * G[t, 1, 1]
        exx = f00 * f00 + f10 * f10 - 1.0
        eyy = f01 * f01 + f11 * f11 - 1.0
        exy = f00 * f01 + f10 * f11
        p00, p11, p01 = 2.0 * (exx + nu[t] * eyy), 2.0 * (eyy + nu[t] * exx), 2.0 * (1.0 - nu[t]) * exy
        s = 2.0 * k[t]
        m00, m01 = s * (f00 * p00 + f01 * p01), s * (f00 * p01 + f01 * p11)
        m10, m11 = s * (f10 * p00 + f11 * p01), s * (f10 * p01 + f11 * p11)
        for n, q in ((0, a), (1, b), (2, c)):
            F[2 * q] -= m00 * beta[t, 0, n] + m01 * beta[t, 1, n]
            F[2 * q + 1] -= m10 * beta[t, 0, n] + m11 * beta[t, 1, n]
    for d in range(x.size):
        if free[d]:
            f = F[d] - m[d] * g if d % 2 == 1 else F[d]
            v[d] += dt * (f / m[d])
        x[d] += dt * v[d]


@numba.njit(cache=True, fastmath=False)
def fused_rod_step(x, v, m, free, si, sj, k, l0, h1, h2, h3, c, theta0, g, dt):  # type: ignore[no-untyped-def]
    """One symplectic Euler step of a rod (springs k (l - l0), hinges c (theta - theta0))
    and gravity g (m/s^2, down), in place."""
    F = np.zeros(x.size)
    for s in range(si.size):
        a, b = si[s], sj[s]
        dx, dy = x[2 * b] - x[2 * a], x[2 * b + 1] - x[2 * a + 1]
        l = np.sqrt(dx * dx + dy * dy)
        f = k[s] * (l - l0[s]) / l
        F[2 * a] += f * dx
        F[2 * a + 1] += f * dy
        F[2 * b] -= f * dx
        F[2 * b + 1] -= f * dy
    for t in range(h1.size):
        a, b, q = h1[t], h2[t], h3[t]
        e1x, e1y = x[2 * b] - x[2 * a], x[2 * b + 1] - x[2 * a + 1]
        e2x, e2y = x[2 * q] - x[2 * b], x[2 * q + 1] - x[2 * b + 1]
        theta = np.arctan2(e1x * e2y - e1y * e2x, e1x * e2x + e1y * e2y)
        s = c[t] * (theta - theta0[t])
        ee1, ee2 = e1x * e1x + e1y * e1y, e2x * e2x + e2y * e2y
        g1x, g1y, g3x, g3y = -e1y / ee1, e1x / ee1, -e2y / ee2, e2x / ee2
        F[2 * a] -= s * g1x
        F[2 * a + 1] -= s * g1y
        F[2 * b] += s * (g1x + g3x)
        F[2 * b + 1] += s * (g1y + g3y)
        F[2 * q] -= s * g3x
        F[2 * q + 1] -= s * g3y
    for d in range(x.size):
        if free[d]:
            f = F[d] - m[d] * g if d % 2 == 1 else F[d]
            v[d] += dt * (f / m[d])
        x[d] += dt * v[d]


def sheet_case(cells: int):  # type: ignore[no-untyped-def]
    scene = mesh.rectangle((2.0, 1.0), (cells, cells // 2), fixed="left",
                           material=mesh.Material(youngsmodulus=1000.0, poissonratio=0.3),
                           setup=mesh.Setup(integrator="symplectic-euler", dt=1e-5,
                                            gravity=9.81))
    sim = Simulation(scene)
    cst = next(f for f in sim.system.forces if isinstance(f, ElasticBodyCSTForce))
    name = (f"elastic sheet {cells}x{cells // 2} cells: {sim.system.n} particles, "
            f"{cst.count} CST triangles, symplectic Euler")
    return sim, name, fused_cst_step, (cst.i1, cst.i2, cst.i3, cst.G, cst.beta, cst.k, cst.nu)


def rod_case(segments: int):  # type: ignore[no-untyped-def]
    # segments of 1 mm (stable at dt = 1e-5 s with these stiffnesses)
    scene = mesh.rod([(0.0, 0.0), (segments / 1000.0, 0.0)], segments=segments,
                     stretch=1000.0, bend=1e-5, fixed=[0], max_particles=segments + 1,
                     setup=mesh.Setup(integrator="symplectic-euler", dt=1e-5, gravity=9.81))
    sim = Simulation(scene)
    sp_ = next(f for f in sim.system.forces if isinstance(f, ElasticBodySpringForce))
    bd = next(f for f in sim.system.forces if isinstance(f, ElasticBodyBendingForce))
    name = (f"rod (hair) of {segments} segments: {sim.system.n} particles, elastic springs and "
            f"{bd.count} bending hinges, symplectic Euler")
    return sim, name, fused_rod_step, (sp_.i, sp_.j, sp_.k, sp_.l0, bd.i1, bd.i2, bd.i3, bd.c,
                                       bd.theta0)


def explicit(body: str, size: int, steps: int) -> None:
    """A symplectic body: fosssim's step against the fused kernel and the numpy path."""
    sim, name, fused, params = sheet_case(size) if body == "sheet" else rod_case(size)
    free = ~sim.system.fixed_dofs
    for _ in range(20):  # bent a little, and past the thread tuner's first rounds
        sim.step()
    x0, v0 = sim.x.copy(), sim.v.copy()
    args = (sim.system.m, free, *params, 9.81, sim.dt)
    fused(x0.copy(), v0.copy(), *args)  # compile

    def ours(n: int) -> float:
        sim.set_state(x0, v0)
        start = time.perf_counter()
        for _ in range(n):
            sim.step()
        return n / (time.perf_counter() - start)

    def theirs(n: int) -> tuple[float, np.ndarray, np.ndarray]:
        x, v = x0.copy(), v0.copy()
        start = time.perf_counter()
        for _ in range(n):
            fused(x, v, *args)
        return n / (time.perf_counter() - start), x, v

    pairs = [(ours(steps), theirs(steps)[0]) for _ in range(5)]
    ratios = sorted(a / b for a, b in pairs)
    _, xb, vb = theirs(steps)
    ours(steps)
    diff = max(float(np.abs(sim.x - xb).max()), float(np.abs(sim.v - vb).max() * sim.dt))
    assert diff < 1e-9, f"the fused kernel and fosssim disagree by {diff:.3g}"
    os.environ["FOSSSIM_KERNELS"] = "numpy"
    plain = ours(max(1, steps // 10))
    del os.environ["FOSSSIM_KERNELS"]
    fast = sorted(a for a, _ in pairs)[2]
    base = sorted(b for _, b in pairs)[2]
    print(name)
    print(f"  fosssim  (compiled forces, compiled update)     {fast:8.1f} steps/s")
    print(f"  baseline (fused hand-written numba step)        {base:8.1f} steps/s")
    print(f"  numpy path (FOSSSIM_KERNELS=numpy)              {plain:8.1f} steps/s")
    print(f"  ratio to the baseline {ratios[2]:.2f}x (median of 5 paired runs, "
          f"{ratios[0]:.2f}-{ratios[-1]:.2f}x), to the numpy path {fast / plain:.1f}x "
          f"(states agree to {diff:.1e})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", type=int, default=100)
    ap.add_argument("--steps", type=int, default=3, help="fosssim steps to time")
    ap.add_argument("--baseline-steps", type=int, default=1, help="baseline steps to time")
    ap.add_argument("--explicit-cells", type=int, default=300,
                    help="cells across the symplectic sheet (0: skip that part)")
    ap.add_argument("--rod-segments", type=int, default=100_000,
                    help="segments of the symplectic rod (0: skip that part)")
    ap.add_argument("--explicit-steps", type=int, default=200)
    args = ap.parse_args()
    if args.explicit_cells:
        explicit("sheet", args.explicit_cells, args.explicit_steps)
    if args.rod_segments:
        explicit("rod", args.rod_segments, args.explicit_steps)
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

    os.environ["FOSSSIM_KERNELS"] = "numpy"
    sim.set_state(x0, v0)
    start = time.perf_counter()
    for _ in range(args.steps):
        sim.step()
    plain = args.steps / (time.perf_counter() - start)
    del os.environ["FOSSSIM_KERNELS"]

    sim.set_state(x0, v0)
    for _ in range(args.baseline_steps):
        sim.step()
    diff = max(float(np.abs(sim.x - x).max()), float(np.abs(sim.v - v).max()))
    assert diff < 1e-8, f"baseline and fosssim disagree by {diff:.3g}"

    print(f"elastic sheet {args.cells}x{args.cells} cells: {sim.system.n} particles, "
          f"{n_tri} CST triangles, implicit Euler dt {sim.dt:g}")
    print(f"  fosssim  (compiled CST terms, cached pattern)    {fast:8.3f} steps/s")
    print(f"  numpy path (FOSSSIM_KERNELS=numpy)               {plain:8.3f} steps/s")
    print(f"  baseline (per-triangle loop, fresh COO, spsolve) {slow:8.3f} steps/s")
    print(f"  ratio {fast / slow:.1f}x, to the numpy path {fast / plain:.2f}x   "
          f"(states agree to {diff:.1e})")


if __name__ == "__main__":
    main()
