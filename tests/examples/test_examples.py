"""The worked examples of users' modules (``fosssim/examples``, shown in the README) run and
do what they say: each plug-in kind checked against physics or the built-in it replaces."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from fosssim import examples
from fosssim.derivatives import check_derivatives
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.simulation import Simulation
from fosssim.usercode import load_user_code, stub

README = Path(__file__).resolve().parents[2] / "README.md"


def example(name: str):  # type: ignore[no-untyped-def]
    return load_user_code(examples.source(name), name)


def two_particles(forces: list[ForceSpec], integrator: str = "explicit-euler",
                  dt: float = 0.01) -> Scene:
    return Scene(particles=[Particle(m=2.0, px=0.0, py=0.0, vx=0.3, vy=-1.0),
                            Particle(m=0.5, px=1.2, py=0.3, vx=-0.5, vy=0.2)],
                 edges=[Edge(i=0, j=1)], forces=forces,
                 integrator=Integrator(type=integrator, dt=dt), duration=1.0)


def test_the_vectorized_wind_force_accelerates_as_f_over_m() -> None:
    code = example("wind.py")
    assert code.forces == ["wind"] and code.replaced == []
    scene = two_particles([ForceSpec(type="wind", strength=1.5),
                           ForceSpec(type="wind", strength=0.5)])
    sim = Simulation(scene, code.catalogue)
    v0 = sim.v.copy()
    for _ in range(100):
        sim.step()
    # 2 N to the right on each particle for 1 s: dv = F t / m
    np.testing.assert_allclose(sim.v - v0, [1.0, 0.0, 4.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("integrator", ["explicit-euler", "symplectic-euler",
                                        "linearized-implicit-euler", "implicit-euler"])
def test_the_per_instance_spring_matches_the_builtin_one(integrator: str) -> None:
    code = example("spring.py")
    assert code.replaced == ["springforce"]
    scene = two_particles([ForceSpec(type="springforce", edge=0, k=3.0, l0=1.0, b=0.7)],
                          integrator)
    mine, ref = Simulation(scene, code.catalogue), Simulation(scene)
    assert check_derivatives(mine.system, mine.x, mine.v).ok
    for _ in range(100):
        mine.step()
        ref.step()
    np.testing.assert_allclose(mine.x, ref.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mine.v, ref.v, rtol=0, atol=1e-12)


def test_the_integrator_example_replaces_the_builtin_bit_for_bit() -> None:
    code = example("explicit_euler.py")
    assert code.replaced == ["explicit-euler"]
    scene = two_particles([ForceSpec(type="springforce", edge=0, k=3.0, l0=1.0, b=0.1)])
    mine, ref = Simulation(scene, code.catalogue), Simulation(scene)
    assert mine.integrate is not ref.integrate
    for _ in range(50):
        mine.step()
        ref.step()
    np.testing.assert_array_equal(mine.x, ref.x)
    np.testing.assert_array_equal(mine.v, ref.v)


def test_the_editor_stub_runs_and_its_derivatives_are_right() -> None:
    code = load_user_code(stub(), "stub.py")
    assert code.forces == ["myspring"] and code.integrators == ["my-euler"]
    assert code.replaced == []
    scene = two_particles([ForceSpec(type="myspring", edge=0, k=3.0, l0=1.0)], "my-euler")
    sim = Simulation(scene, code.catalogue)
    assert check_derivatives(sim.system, sim.x, sim.v).ok
    ref = Simulation(two_particles([ForceSpec(type="springforce", edge=0, k=3.0, l0=1.0, b=0.0)]))
    for _ in range(50):
        sim.step()
        ref.step()
    np.testing.assert_allclose(sim.x, ref.x, rtol=0, atol=1e-12)


def test_every_module_in_the_readme_loads() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    modules = [b for b in blocks if "@fosssim.register_" in b]
    assert len(modules) >= 3
    for source in modules:
        code = load_user_code(source, "README.py")
        assert code.forces or code.integrators
