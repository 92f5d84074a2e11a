"""Speed of the simulation core, each row beside a baseline run in the same process.

    python bench/bench_core.py            # all rows (the 1000x1000 cloth needs ~3 GB, ~1 min)
    python bench/bench_core.py --quick    # skip the largest sizes

Rows:
- GxG cloth (structural + shear springs, gravity, two pinned corners), symplectic Euler:
  fosssim's SpringForce (np.bincount scatter) vs plain numpy with np.add.at.
- All-pairs gravitational force, N particles, symplectic Euler: same comparison.
- Linearized implicit Euler on a GxG cloth: fosssim (cached sparse pattern, LDL^T with the
  symbolic factorization kept) vs scipy spsolve with a fresh COO -> CSR assembly per step.
Each row checks that both sides compute the same state before timing them.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fosssim.demos import cloth_arrays
from fosssim.forces import GravitationalForce, SimpleGravity, SpringForce
from fosssim.integrators import linearized_implicit_euler, symplectic_euler
from fosssim.system import System

K, G_ACC, DT = 500.0, -9.81, 1e-3


def timed(step: Callable[[], object], min_seconds: float = 1.0, min_steps: int = 3) -> float:
    """Steps per second: run ``step`` until both minimums are met (after one warm-up)."""
    step()
    n, start = 0, time.perf_counter()
    while n < min_steps or time.perf_counter() - start < min_seconds:
        step()
        n += 1
    return n / (time.perf_counter() - start)


# ----------------------------------------------------------------------------- baselines
def baseline_spring_gradient(x: np.ndarray, i: np.ndarray, j: np.ndarray, k: float,
                             l0: np.ndarray) -> np.ndarray:
    X = x.reshape(-1, 2)
    d = X[j] - X[i]
    length = np.linalg.norm(d, axis=1)
    g = (k * (length - l0) / length)[:, None] * d
    grad = np.zeros_like(X)
    np.add.at(grad, i, -g)
    np.add.at(grad, j, g)
    return grad.ravel()


def baseline_symplectic(x: np.ndarray, v: np.ndarray, m2: np.ndarray, fixed2: np.ndarray,
                        grad: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    F = -grad(x)
    F[fixed2] = 0.0
    v = v + DT * F / m2
    return x + DT * v, v


def fresh_matrix(x: np.ndarray, m2: np.ndarray, fixed2: np.ndarray, i: np.ndarray,
                 j: np.ndarray, k: float, l0: np.ndarray, dt: float) -> sp.csr_matrix:
    """A = M + dt^2 Hx of the springs, assembled afresh (COO -> CSR), fixed rows/cols = I."""
    X = x.reshape(-1, 2)
    d = X[j] - X[i]
    length = np.linalg.norm(d, axis=1)
    nh = d / length[:, None]
    nn = nh[:, :, None] * nh[:, None, :]
    B = k * (nn + ((length - l0) / length)[:, None, None] * (np.eye(2) - nn))
    dofs = np.stack([2 * i, 2 * i + 1, 2 * j, 2 * j + 1], axis=1)
    blocks = np.block([[B, -B], [-B, B]])
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    n2 = x.size
    A = sp.coo_matrix((dt * dt * blocks.ravel(), (rows, cols)), shape=(n2, n2)).tocsr()
    A = A + sp.diags(m2)
    keep = sp.diags((~fixed2).astype(float))
    return (keep @ A @ keep + sp.diags(fixed2.astype(float))).tocsr()


def baseline_lie(x: np.ndarray, v: np.ndarray, m2: np.ndarray, fixed2: np.ndarray,
                 i: np.ndarray, j: np.ndarray, l0: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Linearized implicit Euler with a fresh COO -> CSR assembly and spsolve every step."""
    xp = x + dt * v
    A = fresh_matrix(xp, m2, fixed2, i, j, K, l0, dt)
    grad = baseline_spring_gradient(xp, i, j, K, l0)
    grad[0::2] -= 0.0
    grad[1::2] -= m2[1::2] * G_ACC
    rhs = -dt * grad
    rhs[fixed2] = 0.0
    dv = spla.spsolve(A, rhs)
    v = v + dv
    return x + dt * v, v


# ----------------------------------------------------------------------------- rows
def cloth_system(g: int) -> tuple[System, np.ndarray, np.ndarray, np.ndarray]:
    x, m, fixed, edges, l0 = cloth_arrays(g)
    sys = System.from_arrays(x, np.zeros_like(x), m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(len(edges)), "k": np.full(len(edges), K), "l0": l0,
                       "b": np.zeros(len(edges))}),
        (SimpleGravity, {"fx": [0.0], "fy": [G_ACC]}),
    ])
    return sys, edges[:, 0].copy(), edges[:, 1].copy(), l0


def row(name: str, count: int, unit: str, ours: float, base: float) -> None:
    print(f"{name:<34} {count:>10,} {unit:<8} {ours:>10.1f} {1e9 / (ours * count):>9.1f} "
          f"{base:>10.1f} {1e9 / (base * count):>9.1f} {ours / base:>7.1f}x")


def bench_cloth(g: int) -> None:
    sys, i, j, l0 = cloth_system(g)
    state = [sys.x0.copy(), sys.v0.copy()]
    bstate = [sys.x0.copy(), sys.v0.copy()]

    def grad(x: np.ndarray) -> np.ndarray:
        gr = baseline_spring_gradient(x, i, j, K, l0)
        gr[1::2] -= sys.m[1::2] * G_ACC
        return gr

    a = symplectic_euler(sys, state[0], state[1], DT)
    b = baseline_symplectic(bstate[0], bstate[1], sys.m, sys.fixed_dofs, grad)
    assert np.allclose(a[0], b[0], atol=1e-12) and np.allclose(a[1], b[1], atol=1e-9)

    def ours() -> None:
        state[:] = symplectic_euler(sys, state[0], state[1], DT)

    def base() -> None:
        bstate[:] = baseline_symplectic(bstate[0], bstate[1], sys.m, sys.fixed_dofs, grad)

    row(f"cloth {g}x{g} symplectic", len(i), "springs", timed(ours), timed(base))


def bench_gravity(n: int) -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-10, 10, size=2 * n)
    m = rng.uniform(1, 2, size=n)
    i, j = np.triu_indices(n, 1)
    sys = System.from_arrays(x, np.zeros_like(x), m, forces=[
        (GravitationalForce, {"i": i, "j": j, "G": np.full(i.size, 1e-3)})])
    Gmm = 1e-3 * m[i] * m[j]

    def grad(x: np.ndarray) -> np.ndarray:
        X = x.reshape(-1, 2)
        d = X[j] - X[i]
        length = np.linalg.norm(d, axis=1)
        g = (Gmm / length**3)[:, None] * d
        out = np.zeros_like(X)
        np.add.at(out, i, -g)
        np.add.at(out, j, g)
        return out.ravel()

    assert np.allclose(sys.gradient(x, x * 0), grad(x), rtol=1e-10, atol=1e-14)
    state = [x.copy(), np.zeros_like(x)]
    bstate = [x.copy(), np.zeros_like(x)]

    def ours() -> None:
        state[:] = symplectic_euler(sys, state[0], state[1], DT)

    def base() -> None:
        bstate[:] = baseline_symplectic(bstate[0], bstate[1], sys.m, sys.fixed_dofs, grad)

    row(f"all-pairs gravity N={n}", i.size, "pairs", timed(ours), timed(base))


def bench_lie(g: int) -> None:
    sys, i, j, l0 = cloth_system(g)
    dt = 0.01
    x0 = sys.x0 + 1e-3 * np.random.default_rng(1).normal(size=sys.x0.size)  # off equilibrium
    state = [x0.copy(), np.zeros_like(x0)]
    bstate = [x0.copy(), np.zeros_like(x0)]
    a = linearized_implicit_euler(sys, state[0], state[1], dt)
    b = baseline_lie(bstate[0], bstate[1], sys.m, sys.fixed_dofs, i, j, l0, dt)
    assert np.allclose(a[0], b[0], atol=1e-10) and np.allclose(a[1], b[1], atol=1e-8)

    def ours() -> None:
        state[:] = linearized_implicit_euler(sys, state[0], state[1], dt)

    def base() -> None:
        bstate[:] = baseline_lie(bstate[0], bstate[1], sys.m, sys.fixed_dofs, i, j, l0, dt)

    row(f"cloth {g}x{g} linearized implicit", len(i), "springs", timed(ours, 2.0),
        timed(base, 2.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="skip the largest sizes")
    args = ap.parse_args()
    print(f"{'row':<34} {'size':>10} {'':<8} {'steps/s':>10} {'ns/inst':>9} "
          f"{'base st/s':>10} {'ns/inst':>9} {'ratio':>8}")
    for g in (32, 100, 316) + (() if args.quick else (1000,)):
        bench_cloth(g)
    for n in (500,) + (() if args.quick else (2000,)):
        bench_gravity(n)
    for g in (32, 100):
        bench_lie(g)


if __name__ == "__main__":
    main()
