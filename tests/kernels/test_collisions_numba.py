"""The compiled collision kernels (``fosssim.kernels.collisions_numba``) against the plain numpy
path (``FOSSSIM_KERNELS=numpy``): same impulses, same states, on the course's collision scenes
and on random gases; and a scene with collision hooks runs the plain path."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

from fosssim.collisions import broadphase  # noqa: E402
from fosssim.exercises import SHIPPED  # noqa: E402
from fosssim.io import load_scene  # noqa: E402
from fosssim.kernels import collisions_numba as K  # noqa: E402
from fosssim.scene import Scene  # noqa: E402
from fosssim.simulation import Simulation  # noqa: E402
from fosssim.usercode import load_user_code  # noqa: E402

sys.path.insert(0, str(Path(__file__).parents[1] / "collisions"))
from collision_scenes import gas  # noqa: E402
from oracle import oracle_cases, oracle_path, oracle_reference  # noqa: E402

SOLUTIONS = Path(__file__).parents[1] / "exercises" / "solutions"
COMPILED = ("continuous-time", "hybrid", "penalty")  # the handlers with a compiled path
MAX_STEPS = 150  # per oracle scene and path: enough contacts, a quick test
KERNELS = ("ccd_sequential", "ccd_detect_all", "ccd_respond_all", "penalty_gradient",
           "grid_pairs")

Record = list[tuple[tuple[int, int, int], float, tuple[float, float]]]


@pytest.fixture
def calls(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """How often each compiled collision kernel ran (the kernels are wrapped)."""
    counts = {name: 0 for name in KERNELS}
    for name in KERNELS:
        kernel = getattr(K, name)

        def counted(*args: object, _k: Callable[..., object] = kernel, _n: str = name) -> object:
            counts[_n] += 1
            return _k(*args)

        monkeypatch.setattr(K, name, counted)
    return counts


def run(scene: Scene, steps: int, plain: bool, monkeypatch: pytest.MonkeyPatch,
        catalogue: object = None) -> Iterator[tuple[np.ndarray, np.ndarray, Record]]:
    """(x, v, impulses) after each of ``steps`` steps, on the plain path or the compiled one."""
    with monkeypatch.context() as m:
        if plain:
            m.setenv("FOSSSIM_KERNELS", "numpy")
        else:
            m.delenv("FOSSSIM_KERNELS", raising=False)
        sim = Simulation(scene, catalogue) if catalogue is not None else Simulation(scene)
        out = []
        for _ in range(steps):
            sim.step()
            out.append((sim.x.copy(), sim.v.copy(),
                        [(i.key, i.time, tuple(i.n)) for i in sim.impulses]))
    return iter(out)


def compare(scene: Scene, steps: int, monkeypatch: pytest.MonkeyPatch, *, exact: bool,
            tol: float = 1e-11) -> int:
    """Runs both paths; asserts the same impulses (kind, particles, in the same order; times
    and normals to ``tol``) and the same states (bits where ``exact``, else to ``tol`` of the
    scene's size). Returns the number of impulses."""
    plain = list(run(scene, steps, True, monkeypatch))
    fast = list(run(scene, steps, False, monkeypatch))
    scale = max(1.0, max(float(np.abs(x).max()) + float(np.abs(v).max()) for x, v, _ in plain))
    count = 0
    for k, ((x0, v0, i0), (x1, v1, i1)) in enumerate(zip(plain, fast)):
        assert [r[0] for r in i0] == [r[0] for r in i1], f"impulses differ at step {k}"
        for (_, t0, n0), (_, t1, n1) in zip(i0, i1):
            assert abs(t0 - t1) <= tol and np.allclose(n0, n1, rtol=0, atol=tol * scale), k
        count += len(i0)
        if exact:
            assert np.array_equal(x0, x1) and np.array_equal(v0, v1), f"step {k}"
        else:
            assert np.abs(x0 - x1).max() <= tol * scale, f"step {k}"
            assert np.abs(v0 - v1).max() <= tol * scale / scene.integrator.dt, f"step {k}"
    return count


def _oracle_collision_scenes() -> list:
    """The Theme 2 course scenes whose collision type has a compiled path (all but simple),
    without the 15,000-particle timing scene."""
    out = []
    for case in oracle_cases("t2m1", "t2m2", "t2m3"):
        rel = case.values[0]
        if rel is None or rel.startswith("<missing"):
            out.append(case)  # skipped or failing, as every oracle test
        elif "TimingScenes/test00" not in rel and \
                load_scene(oracle_path(rel)).collision_type in COMPILED:
            out.append(case)
    return out


@pytest.mark.oracle
@pytest.mark.parametrize("rel", _oracle_collision_scenes())
def test_oracle_scenes_compiled_as_plain(rel: str, monkeypatch: pytest.MonkeyPatch,
                                         calls: dict[str, int]) -> None:
    scene, _ = oracle_reference(rel)
    steps = min(scene.num_steps, MAX_STEPS if len(scene.particles) < 1000 else 5)
    # Particle-edge contact times are roots of a quartic found as eigenvalues (LAPACK's
    # complex solver compiled, its real one in numpy): they agree to round-off, not bits.
    compare(scene, steps, monkeypatch, exact=not scene.edges, tol=1e-11)
    assert sum(calls.values()) > 0  # the compiled kernels did run


@pytest.mark.parametrize("ctype", COMPILED)
@pytest.mark.parametrize("edges, detection", [(0, "contest"), (20, "contest"),
                                              (20, "allpairs")])
def test_random_gas_compiled_as_plain(ctype: str, edges: int, detection: str,
                                      monkeypatch: pytest.MonkeyPatch,
                                      calls: dict[str, int]) -> None:
    """A dense gas with gravity, walls, capsule edges and COR 0.5: many contacts a step
    (with edges, fewer particles and steps: the plain path's impact zones are slow)."""
    n, steps = (150, 30) if edges == 0 else (80, 12)
    scene = gas(n, 3, ctype, edges=edges, detection=detection, gravity=True, radius=0.06,
                cor=0.5)
    count = compare(scene, steps, monkeypatch, exact=edges == 0, tol=1e-10)
    if ctype == "continuous-time":
        assert count > 10 * steps and calls["ccd_sequential"] == steps
    elif ctype == "hybrid":
        assert calls["ccd_detect_all"] > steps and calls["ccd_respond_all"] > 0
    assert (calls["penalty_gradient"] > 0) == (ctype != "continuous-time")


def test_grid_pairs_are_the_numpy_grids_pairs() -> None:
    """The compiled grid finds exactly the numpy grid's pairs, also with boxes too big for
    the grid and edges whose particle is an end."""
    rng = np.random.default_rng(7)
    for n, ne in ((1, 0), (50, 0), (400, 60), (300, 5)):
        X = rng.uniform(-3, 3, (n, 2))
        size = rng.uniform(0.01, 0.3, (n, 1)) * np.where(rng.random((n, 1)) < 0.02, 100, 1)
        lo, hi = X - size, X + size
        edges = rng.integers(0, n, (ne, 2)).astype(np.int64)
        ea, eb = X[edges[:, 0]], X[edges[:, 1]]
        elo, ehi = np.minimum(ea, eb) - 0.05, np.maximum(ea, eb) + 0.05
        got = K.grid_pairs(lo, hi, elo.reshape(-1, 2), ehi.reshape(-1, 2), edges)
        want = broadphase.grid_numpy(lo, hi, elo, ehi, edges)
        assert np.array_equal(got[0], want.pp) and np.array_equal(got[1], want.pe)
        assert np.array_equal(got[0], broadphase.allpairs(lo, hi, elo, ehi, edges).pp)


@pytest.mark.parametrize("detection", ["allpairs", "contest"])
@pytest.mark.parametrize("exercise, scene", [("t2-continuous-hybrid", "03-moving-edge.xml"),
                                             ("t2-continuous-hybrid", "04-hybrid.xml")])
def test_a_scene_with_collision_hooks_runs_the_plain_path(
        exercise: str, scene: str, detection: str, monkeypatch: pytest.MonkeyPatch,
        calls: dict[str, int]) -> None:
    code = load_user_code((SOLUTIONS / f"{exercise}.py").read_text())
    path = SHIPPED / exercise / "scenes" / scene
    monkeypatch.delenv("FOSSSIM_KERNELS", raising=False)
    with_hooks = load_scene(path, None, code.catalogue).model_copy(
        update={"collisiondetection": detection})
    steps = min(with_hooks.num_steps, 100)
    hooked = list(run(with_hooks, steps, False, monkeypatch, code.catalogue))
    assert sum(calls.values()) == 0  # the users' functions answered every contact
    builtin = list(run(load_scene(path).model_copy(update={"collisiondetection": detection}),
                       steps, False, monkeypatch))
    assert sum(calls.values()) > 0  # without hooks, the same scene runs compiled
    if detection == "contest":
        assert calls["grid_pairs"] > 0
    for (x0, _, i0), (x1, _, i1) in zip(hooked, builtin):
        assert [r[0] for r in i0] == [r[0] for r in i1]
        assert np.abs(x0 - x1).max() < 1e-12
    assert np.abs(hooked[-1][0] - hooked[0][0]).max() > 1e-3  # the scene moved


CACHE_PROBE = r"""
import numba
from fosssim import kernels
kernels.warm()
from fosssim.kernels import collisions_numba as K
ds = [d for d in vars(K).values() if isinstance(d, numba.core.registry.CPUDispatcher)]
print(sum(sum(d.stats.cache_hits.values()) for d in ds),
      sum(sum(d.stats.cache_misses.values()) for d in ds))
"""


def test_collision_kernels_load_from_the_disk_cache() -> None:
    """After a warm-up, a fresh process loads every collision kernel and compiles none."""
    import os
    import subprocess

    from fosssim import kernels

    kernels.warm()  # fills the cache where this checkout's sources changed
    env = {k: v for k, v in os.environ.items() if k != "FOSSSIM_KERNELS"}
    out = subprocess.run([sys.executable, "-c", CACHE_PROBE], capture_output=True, text=True,
                         env=env, timeout=300, check=True)
    hits, misses = (int(w) for w in out.stdout.split()[-2:])
    assert misses == 0 and hits >= 7  # the 7 kernels warm() runs
