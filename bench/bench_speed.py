"""Speed of the built-in particle simulator against hand-written compiled kernels.

    python bench/bench_speed.py            # every row (the 1000x1000 cloth: ~1M particles)
    python bench/bench_speed.py --quick    # the smaller sizes only

Each row runs fosssim's step and a baseline in the same process, alternately (paired
runs), and prints medians of several pairs: the machine is shared, so single figures
vary; the ratio of each pair is steadier. Before timing, each row checks that fosssim's
compiled path gives the same bits as its plain numpy path (FOSSSIM_KERNELS=numpy) and
that the baseline computes the same state to round-off.

Rows (the targets of the speed work):
- symplectic cloth GxG (structural + shear springs, gravity, two pinned corners):
  baseline a fused hand-written numba kernel (one loop over the springs scattering into
  a force array, one loop integrating in place); target ratio >= 1.0, and >= 40 % of
  the bandwidth bound = (bytes a step must move) / (measured STREAM triad bandwidth).
- all-pairs gravitation, N particles: baseline a hand-written numba kernel using the
  pair symmetry (each pair computed once, added to both ends); target >= 1.0.
The figures with one thread: ``NUMBA_NUM_THREADS=1 python bench/bench_speed.py``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fosssim.demos import cloth_arrays
from fosssim.forces import GravitationalForce, SimpleGravity, SpringForce
from fosssim.integrators import implicit_euler, linearized_implicit_euler, symplectic_euler
from fosssim.integrators.implicit_euler import TOLERANCE
from fosssim.kernels.tuning import ThreadTuner
from fosssim.kernels.stream import triad_bandwidth

from bench_core import fresh_matrix  # the baseline's fresh assembly, shared with bench_core
from fosssim.system import System

K, G_ACC, DT = 500.0, -9.81, 1e-3


# ----------------------------------------------------------------------------- timing
def rate(step: Callable[[], object], seconds: float) -> float:
    """Steps per second of ``step`` over at least ``seconds`` (and 2 steps)."""
    n, start = 0, time.perf_counter()
    while n < (2 if seconds > 0 else 1) or time.perf_counter() - start < seconds:
        step()
        n += 1
    return n / (time.perf_counter() - start)


def paired(ours: Callable[[], object], base: Callable[[], object], pairs: int = 5,
           seconds: float = 0.4, warm: int = 1) -> tuple[float, float, float]:
    """Median steps/s of ours and of the baseline, and the median of the pairs' ratios
    (after ``warm`` warm-up steps of ours and one of the baseline)."""
    for _ in range(warm):
        ours()
    base()
    a, b = [], []
    for _ in range(pairs):
        a.append(rate(ours, seconds))
        b.append(rate(base, seconds))
    return (statistics.median(a), statistics.median(b),
            statistics.median(x / y for x, y in zip(a, b)))


def same_bits(system: System, step: Callable[[System, np.ndarray, np.ndarray, float], tuple],
              x: np.ndarray, v: np.ndarray, dt: float) -> bool:
    """Whether the compiled path and the plain numpy path give the same bits for one step."""
    a = step(system, x, v, dt)
    old = os.environ.get("FOSSSIM_KERNELS")
    os.environ["FOSSSIM_KERNELS"] = "numpy"
    try:
        b = step(system, x, v, dt)
    finally:
        if old is None:
            del os.environ["FOSSSIM_KERNELS"]
        else:
            os.environ["FOSSSIM_KERNELS"] = old
    return bool(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]))


# ----------------------------------------------------------------------------- baselines
@numba.njit(cache=True, nogil=True)
def hand_cloth_step(x, v, m, fixed, i, j, k, l0, gy, dt):  # type: ignore[no-untyped-def]
    """The fused hand-written step: springs scattered into f, then integrated in place."""
    f = np.zeros(x.size)
    for s in range(i.size):
        a, c = i[s], j[s]
        dx = x[2 * c] - x[2 * a]
        dy = x[2 * c + 1] - x[2 * a + 1]
        length = np.sqrt(dx * dx + dy * dy)
        t = k[s] * (length - l0[s]) / length
        f[2 * a] += t * dx
        f[2 * a + 1] += t * dy
        f[2 * c] -= t * dx
        f[2 * c + 1] -= t * dy
    for p in range(fixed.size):
        if not fixed[p]:
            v[2 * p] += dt * (f[2 * p] / m[2 * p])
            v[2 * p + 1] += dt * (f[2 * p + 1] / m[2 * p + 1] + gy)
        x[2 * p] += dt * v[2 * p]
        x[2 * p + 1] += dt * v[2 * p + 1]


@numba.njit(cache=True, nogil=True)
def hand_gravity_step(x, v, m, G, dt):  # type: ignore[no-untyped-def]
    """All-pairs gravitation with the pair symmetry (each pair once), integrated in place."""
    n = m.size // 2
    f = np.zeros(x.size)
    for a in range(n):
        fx = 0.0
        fy = 0.0
        for c in range(a + 1, n):
            dx = x[2 * c] - x[2 * a]
            dy = x[2 * c + 1] - x[2 * a + 1]
            r2 = dx * dx + dy * dy
            s = G * m[2 * a] * m[2 * c] / (r2 * np.sqrt(r2))
            fx += s * dx
            fy += s * dy
            f[2 * c] -= s * dx
            f[2 * c + 1] -= s * dy
        f[2 * a] += fx
        f[2 * a + 1] += fy
    for q in range(x.size):
        v[q] += dt * (f[q] / m[q])
        x[q] += dt * v[q]


def fresh_gradient(x: np.ndarray, m2: np.ndarray, i: np.ndarray, j: np.ndarray, k: float,
                   l0: np.ndarray) -> np.ndarray:
    X = x.reshape(-1, 2)
    d = X[j] - X[i]
    length = np.linalg.norm(d, axis=1)
    g = (k * (length - l0) / length)[:, None] * d
    grad = np.zeros_like(X)
    np.add.at(grad, i, -g)
    np.add.at(grad, j, g)
    grad = grad.ravel()
    grad[1::2] -= m2[1::2] * G_ACC
    return grad


def spsolve_lie(x, v, m2, fixed2, i, j, k, l0, dt):  # type: ignore[no-untyped-def]
    """Linearized implicit Euler: fresh assembly and scipy's spsolve every step."""
    xp = x + dt * v
    rhs = -dt * fresh_gradient(xp, m2, i, j, k, l0)
    rhs[fixed2] = 0.0
    v = v + spla.spsolve(fresh_matrix(xp, m2, fixed2, i, j, k, l0, dt), rhs)
    return x + dt * v, v


def spsolve_newton(x, v, m2, fixed2, i, j, k, l0, dt):  # type: ignore[no-untyped-def]
    """Implicit Euler by Newton's method, fresh assembly and spsolve every iteration."""
    dv = np.zeros_like(v)
    for _ in range(100):
        xk = x + dt * (v + dv)
        rhs = -dt * fresh_gradient(xk, m2, i, j, k, l0) - m2 * dv
        rhs[fixed2] = 0.0
        ddv = spla.spsolve(fresh_matrix(xk, m2, fixed2, i, j, k, l0, dt), rhs)
        dv = dv + ddv
        if np.linalg.norm(ddv) < TOLERANCE:
            break
    return x + dt * (v + dv), v + dv


# ----------------------------------------------------------------------------- rows
def cloth_bytes(n: int, k: int) -> int:
    """Bytes a symplectic cloth step must move: read x, v, m (2N float64 each) and the
    fixed flags (N bytes), write x', v' (2N float64 each), read each spring's i, j (int64)
    and k, l0 (float64)."""
    return n * (2 * 8 * 3 + 1 + 2 * 8 * 2) + k * (8 + 8 + 8 + 8)


def header() -> None:
    print(f"{'row':<30} {'size':>12} {'ours/s':>9} {'base/s':>9} {'ratio':>7} "
          f"{'target':>7} {'met':>4}  note")


def show(name: str, size: str, ours: float, base: float, ratio: float, target: float,
         note: str = "") -> None:
    met = "yes" if ratio >= target else "no"
    print(f"{name:<30} {size:>12} {ours:>9.1f} {base:>9.1f} {ratio:>6.2f}x {target:>6.1f}x "
          f"{met:>4}  {note}", flush=True)


def bench_cloth(g: int, triad: float, pairs: int) -> None:
    x, m, fixed, edges, l0 = cloth_arrays(g)
    k = np.full(len(edges), K)
    sys = System.from_arrays(x, np.zeros_like(x), m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(len(edges)), "k": k, "l0": l0,
                       "b": np.zeros(len(edges))}),
        (SimpleGravity, {"fx": [0.0], "fy": [G_ACC]}),
    ])
    x0 = sys.x0 + 1e-3 * np.random.default_rng(1).normal(size=sys.x0.size)
    v0 = np.zeros_like(x0)
    assert same_bits(sys, symplectic_euler, x0, v0, DT), "compiled path differs from numpy"
    i, j = sys.forces[0].i, sys.forces[0].j
    state = [x0.copy(), v0.copy()]
    bx, bv = x0.copy(), v0.copy()
    a = symplectic_euler(sys, x0, v0, DT)
    hand_cloth_step(bx, bv, sys.m, sys.fixed, i, j, k, l0, G_ACC, DT)
    assert np.allclose(a[0], bx, atol=1e-12) and np.allclose(a[1], bv, atol=1e-9)

    def ours() -> None:
        state[:] = symplectic_euler(sys, state[0], state[1], DT)

    def base() -> None:
        hand_cloth_step(bx, bv, sys.m, sys.fixed, i, j, k, l0, G_ACC, DT)

    tuner = sys.forces[0].blocks.tuner
    o, b, r = paired(ours, base, pairs)
    bound = triad / cloth_bytes(sys.n, len(i))  # steps/s if the step only moved its bytes
    calls = sum(tuner.used.values())
    on_most = f"; {tuner.most} threads on {100 * tuner.used.get(tuner.most, 0) / calls:.0f}% " \
        "of the steps" if tuner.most > 1 and calls else "; one block"
    show(f"cloth {g}x{g} symplectic", f"{len(i):,} spr", o, b, r, 1.0,
         f"{1e9 / (o * len(i)):.1f} ns/spring; bandwidth bound {bound:.1f} steps/s, "
         f"ours at {100 * o / bound:.0f}% (target 40%){on_most}")


def bench_gravity(n: int, pairs: int, check_bits: bool) -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-10, 10, size=2 * n)
    m = rng.uniform(1, 2, size=n)
    i, j = np.triu_indices(n, 1)
    sys = System.from_arrays(x, np.zeros_like(x), m, forces=[
        (GravitationalForce, {"i": i, "j": j, "G": np.full(i.size, 1e-3)})])
    del i, j
    v0 = np.zeros_like(x)
    if check_bits:  # (the numpy path of 32M pairs needs ~4 GB: checked at the smaller size)
        assert same_bits(sys, symplectic_euler, x, v0, DT), "compiled path differs from numpy"
    state = [x.copy(), v0.copy()]
    bx, bv = x.copy(), v0.copy()
    a = symplectic_euler(sys, x, v0, DT)
    hand_gravity_step(bx, bv, sys.m, 1e-3, DT)
    assert np.allclose(a[1], bv, rtol=1e-9, atol=1e-15)

    def ours() -> None:
        state[:] = symplectic_euler(sys, state[0], state[1], DT)

    def base() -> None:
        hand_gravity_step(bx, bv, sys.m, 1e-3, DT)

    o, b, r = paired(ours, base, pairs)
    npairs = n * (n - 1) // 2
    show(f"all-pairs gravity N={n}", f"{npairs:,} prs", o, b, r, 1.0,
         f"{1e9 / (o * npairs):.2f} ns/pair")


def bench_implicit(g: int, k: float, newton: bool, pairs: int) -> None:
    x, m, fixed, edges, l0 = cloth_arrays(g)
    sys = System.from_arrays(x, np.zeros_like(x), m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(len(edges)), "k": np.full(len(edges), k), "l0": l0,
                       "b": np.zeros(len(edges))}),
        (SimpleGravity, {"fx": [0.0], "fy": [G_ACC]}),
    ])
    dt = 0.01
    x0 = sys.x0 + 1e-3 * np.random.default_rng(1).normal(size=sys.x0.size)  # off equilibrium
    v0 = np.zeros_like(x0)
    step = implicit_euler if newton else linearized_implicit_euler
    base_step = spsolve_newton if newton else spsolve_lie
    i, j = sys.forces[0].i, sys.forces[0].j
    args = (sys.m, sys.fixed_dofs, i, j, k, l0, dt)
    a = step(sys, x0, v0, dt)
    b = base_step(x0, v0, *args)
    scale = max(1.0, float(np.abs(b[1]).max()))
    err = max(float(np.abs(a[0] - b[0]).max()), float(np.abs(a[1] - b[1]).max()) / scale)
    assert err < 1e-10, f"differs from the baseline by {err:.2g}"
    state = [x0.copy(), v0.copy()]
    bstate = [x0.copy(), v0.copy()]

    def ours() -> None:
        state[:] = step(sys, state[0], state[1], dt)

    def base() -> None:
        bstate[:] = base_step(bstate[0], bstate[1], *args)

    # the 316x316 baseline takes tens of seconds a step: one step each then. Ours warms up
    # over its solver's first choice of thread count (PARDISO's analyses, one for each
    # count it tries, come then: 0.5-1 s each at 316x316), as a long run does once.
    o, bb, r = paired(ours, base, pairs, seconds=0.5 if g <= 100 else 0.0,
                      warm=2 + 2 * ThreadTuner.SAMPLES)
    name = "implicit (Newton)" if newton else "linearized implicit"
    show(f"{name} {g}x{g} k={k:.0e}", f"{2 * sys.n:,} dof", o, bb, r, 10.0,
         f"{1e3 / o:.0f} ms/step; one step differs from the baseline's by {err:.1g}")


# ----------------------------------------------------------------------------- start-up, memory
FIRST_STEP = r"""
import sys, time
t0 = time.perf_counter()
import numba  # its import (about 0.5 s) counts as start-up, not as compile time
import numpy as np
from fosssim.demos import cloth_arrays
from fosssim.forces import GravitationalForce, SimpleGravity, SpringForce
from fosssim.integrators import explicit_euler, linearized_implicit_euler, symplectic_euler
from fosssim.simulation import Simulation
from fosssim.system import System
sys.path.insert(0, sys.argv[2])  # bench/: the collision benchmark's gas
from bench_collisions import gas_in_a_box
def cloth_system(g):
    x, m, fixed, edges, l0 = cloth_arrays(g)
    k = len(edges)
    return System.from_arrays(x, 0 * x, m, fixed=fixed, edges=edges, forces=[
        (SpringForce, {"edge": np.arange(k), "k": np.full(k, 500.0), "l0": l0, "b": np.zeros(k)}),
        (SimpleGravity, {"fx": [0.0], "fy": [-9.81]})])
cloth = cloth_system(int(sys.argv[1]))
small = cloth_system(20)  # the implicit step's (800 unknowns: the sparse path), any argv[1]
i, j = np.triu_indices(300, 1)
xs = np.random.default_rng(0).normal(size=600)
nbody = System.from_arrays(xs, 0 * xs, np.ones(300), forces=[
    (GravitationalForce, {"i": i, "j": j, "G": np.full(i.size, 1e-3)})])
gases = [Simulation(gas_in_a_box(200, c, "contest", seed=1))
         for c in ("continuous-time", "hybrid")]
t1 = time.perf_counter()
def steps():
    a = symplectic_euler(cloth, cloth.x0, cloth.v0, 1e-3)  # fused
    b = explicit_euler(cloth, cloth.x0, cloth.v0, 1e-3)    # spring kernel, general path
    c = symplectic_euler(nbody, xs, 0 * xs, 1e-3)          # all-pairs kernel
    d = linearized_implicit_euler(small, small.x0, small.v0, 1e-3)  # spring Hessians
    for gas in gases:  # collision kernels: grid, continuous-time, hybrid with its penalty
        gas.step()
t = time.perf_counter(); steps(); first = time.perf_counter() - t
t = time.perf_counter(); steps(); second = time.perf_counter() - t
import resource
print(t1 - t0, first - second, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def first_step(g: int, env: dict[str, str]) -> tuple[float, float, float]:
    """(import + set-up seconds, first steps minus second steps (compile or cache load),
    peak resident MB) of a fresh process."""
    import subprocess
    import sys

    here = str(Path(__file__).resolve().parent)
    out = subprocess.run([sys.executable, "-c", FIRST_STEP, str(g), here], capture_output=True,
                         text=True, env={**os.environ, **env}, check=True)
    a, b, c = out.stdout.split()
    return float(a), float(b), float(c) / 1024


def bench_start_up() -> None:
    """Compile time of the first steps after start-up, with the disk cache warm and cold."""
    import tempfile

    first_step(20, {})  # fills the cache if it is not
    warm = sorted(first_step(20, {})[1] for _ in range(3))[1]
    with tempfile.TemporaryDirectory() as d:
        cold = first_step(20, {"NUMBA_CACHE_DIR": d})[1]
    show("first steps' compile, warm cache", "6 steps", warm, 1.0, 1.0 / max(warm, 1e-9), 1.0,
         f"{warm:.2f} s (target <= 1 s); cold cache {cold:.1f} s  [columns: seconds]")


def bench_memory(g: int) -> None:
    """Peak resident memory of a process that builds the GxG cloth and steps it."""
    _, _, mb = first_step(g, {})
    show(f"memory, cloth {g}x{g} run", f"{g * g:,} prt", mb, 2048.0, 2048.0 / mb, 1.0,
         f"peak resident {mb:.0f} MB (target < 2048 MB)  [columns: MB]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="skip the largest sizes")
    ap.add_argument("--pairs", type=int, default=5, help="paired runs per row (median)")
    ap.add_argument("--only", default="", help="run only the rows whose group is named here: "
                    "comma-separated of cloth, gravity, implicit, startup, memory")
    args = ap.parse_args()
    triad = triad_bandwidth()
    load = os.getloadavg()[0]
    print(f"numba threads: {numba.get_num_threads()}; STREAM triad: {triad / 1e9:.1f} GB/s; "
          f"load average {load:.1f} on {os.cpu_count()} cores")
    header()
    only = set(filter(None, args.only.split(",")))

    def wanted(group: str) -> bool:
        return not only or group in only

    for g in (100, 316) + (() if args.quick else (1000,)):
        if wanted("cloth"):
            bench_cloth(g, triad, args.pairs)
    for n in (2000,) + (() if args.quick else (8000,)):
        if wanted("gravity"):
            bench_gravity(n, args.pairs, check_bits=n <= 2000)
    for newton in (False, True):
        # (Newton's baseline at 316x316 takes minutes a step: 100x100 only)
        for g in (100,) + (() if args.quick or newton else (316,)):
            for k in (1e3, 1e7):
                if wanted("implicit"):
                    bench_implicit(g, k, newton, max(1, args.pairs // 2) if g <= 100 else 1)
    if wanted("startup"):
        bench_start_up()
    if wanted("memory") and not args.quick:
        bench_memory(1000)


if __name__ == "__main__":
    main()
