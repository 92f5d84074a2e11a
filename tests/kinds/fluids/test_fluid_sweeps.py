"""The compiled sweeps (numba) and the numpy ones give the same bits; both are Gauss-Seidel."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.kinds.fluids import FluidScene, FluidSimulation, sweeps_numpy

numba_sweeps = pytest.importorskip("fosssim.kinds.fluids.sweeps_numba")


def _gauss_seidel_reference(x0: np.ndarray, a: float, iterations: int, rows: range,
                            cols: range) -> np.ndarray:
    """The spec's diffusion loops, in plain Python."""
    x = x0.copy()
    nr, nc = x.shape
    for _ in range(iterations):
        for i in rows:
            for j in cols:
                terms = [x[i, j - 1] if j > 0 else None, x[i, j + 1] if j < nc - 1 else None,
                         x[i + 1, j] if i < nr - 1 else None, x[i - 1, j] if i > 0 else None]
                present = [t for t in terms if t is not None]
                s = present[0]
                for t in present[1:]:
                    s = s + t
                x[i, j] = (x0[i, j] + a * s) / (1 + len(present) * a)
    return x


@pytest.mark.parametrize("n", [2, 3, 7, 16])
def test_numpy_sweeps_are_the_sequential_loops(n: int) -> None:
    rng = np.random.default_rng(n)
    u0 = rng.standard_normal((n + 2, n + 1))
    v0 = rng.standard_normal((n + 1, n + 2))
    assert np.array_equal(sweeps_numpy.diffuse_u(u0, 0.7, 3),
                          _gauss_seidel_reference(u0, 0.7, 3, range(1, n + 1), range(0, n + 1)))
    assert np.array_equal(sweeps_numpy.diffuse_v(v0, 0.7, 3),
                          _gauss_seidel_reference(v0, 0.7, 3, range(0, n + 1), range(1, n + 1)))


@pytest.mark.parametrize("n,iterations", [(2, 1), (5, 3), (16, 20), (64, 20), (33, 0), (40, 57)])
def test_compiled_and_numpy_sweeps_agree_bit_for_bit(n: int, iterations: int) -> None:
    rng = np.random.default_rng(1000 + n)
    u0 = rng.standard_normal((n + 2, n + 1))
    v0 = rng.standard_normal((n + 1, n + 2))
    d0 = rng.standard_normal((n + 2, n + 2))
    # -0.0 where the fields are zero: a sum started from +0.0 instead would lose the sign
    u0[rng.random(u0.shape) < 0.2] = -0.0
    for a in (1e-4, 0.37, 250.0):
        for name, x0 in (("diffuse_u", u0), ("diffuse_v", v0), ("diffuse_cells", d0)):
            mine = getattr(sweeps_numpy, name)(x0, a, iterations)
            theirs = getattr(numba_sweeps, name)(x0, a, iterations)
            assert mine.tobytes() == theirs.tobytes(), (name, a)
    div = np.zeros((n + 2, n + 2))
    div[1:-1, 1:-1] = rng.standard_normal((n, n))
    assert (sweeps_numpy.pressure(div, iterations).tobytes()
            == numba_sweeps.pressure(div, iterations).tobytes())


def test_whole_runs_agree_bit_for_bit_with_every_extra() -> None:
    from fosssim.kinds.fluids import DyeBlob, FluidSource
    scene = FluidScene(pattern=3, n=48, diff=1e-3, visc=1e-4, vorticity=0.5, duration=0.05,
                       dye=[DyeBlob(x=0.4, y=0.5, radius=0.2)],
                       sources=[FluidSource(x=0.5, y=0.8, radius=0.1, dye=2.0, v=-3.0)])
    a = FluidSimulation(scene, sweeps="numpy")
    b = FluidSimulation(scene, sweeps="numba")
    for sa, sb in zip(a.states(), b.states()):
        for f in ("u", "v", "d", "u_diff", "v_adv", "pressure"):
            assert getattr(sa, f).tobytes() == getattr(sb, f).tobytes(), f


def test_compiled_and_numpy_advection_agree_bit_for_bit_where_traces_leave_the_box() -> None:
    from fosssim.kinds.fluids import advection
    rng = np.random.default_rng(7)
    for n in (3, 20, 64):
        u = 30 * rng.standard_normal((n + 2, n + 1))  # traces far outside: every clamp is hit
        v = 30 * rng.standard_normal((n + 1, n + 2))
        d = rng.random((n + 2, n + 2))
        for dt0 in (0.64, 0.01 * n):
            assert (advection.advect_u(u, v, dt0).tobytes()
                    == numba_sweeps.advect_u(u, v, dt0).tobytes())
            assert (advection.advect_v(u, v, dt0).tobytes()
                    == numba_sweeps.advect_v(u, v, dt0).tobytes())
            assert (advection.advect_cells(d, u, v, dt0).tobytes()
                    == numba_sweeps.advect_cells(d, u, v, dt0).tobytes())
