"""Simulation.run: a run's frames as arrays, the same states as stepping by hand."""

from __future__ import annotations

import builtins
import math

import numpy as np
import pytest

from fosssim.demos import load_demo
from fosssim.simulation import Simulation


def test_run_returns_the_states_of_stepping_by_hand() -> None:
    scene = load_demo("spring")
    traj = Simulation(scene).run(steps=50)
    sim = Simulation(scene)
    assert traj.t.shape == (51,) and traj.x.shape == (51, 2, 2) and traj.v.shape == (51, 2, 2)
    for k in range(51):
        if k:
            sim.step()
        np.testing.assert_array_equal(traj.x[k], sim.x.reshape(2, 2))
        np.testing.assert_array_equal(traj.v[k], sim.v.reshape(2, 2))
        assert traj.t[k] == sim.t
        assert traj.kinetic[k] == sim.kinetic_energy()
        assert traj.potential[k] == sim.potential_energy()
        np.testing.assert_array_equal(traj.momentum[k], sim.momentum())
    np.testing.assert_array_equal(traj.total, traj.kinetic + traj.potential)
    assert traj.dt == scene.integrator.dt and traj.diverged_at is None


def test_run_by_duration_and_by_default_and_from_the_current_state() -> None:
    scene = load_demo("spring")
    assert Simulation(scene).run(duration=0.5).t.shape == (51,)
    assert Simulation(scene).run().t.shape == (scene.num_steps + 1,)
    sim = Simulation(scene)
    sim.run(steps=10)
    more = sim.run(steps=5)
    assert more.t[0] == pytest.approx(0.1) and more.t[-1] == pytest.approx(0.15)
    # symplectic Euler keeps the spring's energy bounded near its start
    total = Simulation(scene).run().total
    assert np.ptp(total) < 0.05 * abs(total[0])


def test_run_refuses_bad_arguments() -> None:
    sim = Simulation(load_demo("spring"))
    with pytest.raises(ValueError, match="steps or duration, not both"):
        sim.run(steps=1, duration=1.0)
    with pytest.raises(ValueError, match="steps must be a whole number"):
        sim.run(steps=-1)
    with pytest.raises(ValueError, match="duration must be a number"):
        sim.run(duration=math.nan)


def test_to_dataframe(monkeypatch: pytest.MonkeyPatch) -> None:
    pd = pytest.importorskip("pandas")
    traj = Simulation(load_demo("spring")).run(steps=3)
    frames = traj.to_dataframe()
    assert list(frames.columns) == ["t", "kinetic", "potential", "total", "momentum_x", "momentum_y"]
    assert len(frames) == 4 and frames["total"].iloc[2] == traj.total[2]
    particles = traj.to_dataframe("particle")
    assert len(particles) == 8 and list(particles.columns) == ["step", "t", "particle", "x", "y", "vx", "vy"]
    row = particles[(particles.step == 2) & (particles.particle == 1)].iloc[0]
    assert (row.x, row.y) == tuple(traj.x[2, 1])
    assert isinstance(frames, pd.DataFrame)
    real_import = builtins.__import__

    def no_pandas(name: str, *args, **kwargs):  # type: ignore[no-untyped-def]
        if name == "pandas":
            raise ImportError("no pandas")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match="needs pandas, which is not installed"):
        traj.to_dataframe()


def test_momentum_is_the_sum_of_m_v_per_axis() -> None:
    from fosssim.system import System

    rng = np.random.default_rng(2)
    x, v, m = rng.normal(size=2000), rng.normal(size=2000), rng.uniform(1, 2, 1000)
    p = System.from_arrays(x, v, m).momentum(v)
    assert p.shape == (2,)
    np.testing.assert_allclose(p, [np.sum(m * v[0::2]), np.sum(m * v[1::2])], rtol=1e-13)
