"""The elastic forces under all four integrators: momentum and energy behave as each should."""

import numpy as np
import pytest

from fosssim import mesh
from fosssim.scene import Integrator, Scene
from fosssim.simulation import Simulation

FREE = mesh.Setup(gravity=0.0)


def stretched_sheet() -> Scene:
    """A free 1x1 sheet of CST forces, released stretched by 10 % in x (rest shape unchanged)."""
    sc = mesh.rectangle((1.0, 1.0), (3, 3), fixed=None, setup=FREE,
                        material=mesh.Material(youngsmodulus=10.0, poissonratio=0.3))
    return sc.model_copy(update={"particles": [p.model_copy(update={"px": 1.1 * p.px})
                                               for p in sc.particles]})


def bent_rod() -> Scene:
    """A free rod of springs and hinges with a straight rest shape, released bent."""
    return mesh.rod([(-0.5, 0.0), (-0.2, 0.1), (0.1, 0.15), (0.4, 0.1)], straight=True,
                    stretch=5.0, bend=0.05, setup=FREE)


@pytest.mark.parametrize("body", [stretched_sheet, bent_rod])
@pytest.mark.parametrize("integrator", ["explicit-euler", "symplectic-euler",
                                        "linearized-implicit-euler", "implicit-euler"])
def test_integrators(integrator: str, body) -> None:
    scene = body()
    sim = Simulation(scene.model_copy(update={"integrator": Integrator(type=integrator,
                                                                       dt=0.002)}))
    e0 = sim.kinetic_energy() + sim.potential_energy()
    assert e0 > 0
    energies = []
    for _ in range(400):
        sim.step()
        # internal forces only: total momentum stays zero
        np.testing.assert_allclose(sim.momentum(), 0.0, atol=1e-10)
        energies.append(sim.kinetic_energy() + sim.potential_energy())
    e = np.array(energies)
    assert np.max(np.abs(sim.x - sim.system.x0)) > 1e-3  # it really moved
    if integrator == "explicit-euler":
        assert e[-1] > e0  # gains energy
    elif integrator == "symplectic-euler":
        assert np.max(np.abs(e - e0)) < 0.05 * e0  # bounded error, O((omega dt)^2)
    else:
        assert e[-1] < e0  # numerical damping


@pytest.mark.parametrize("body", [stretched_sheet, bent_rod])
def test_system_matrix_is_exactly_symmetric(body) -> None:
    # The implicit integrators solve symmetric systems by LDL^T only when A == A^T bit for bit.
    from fosssim.integrators.common import system_matrix

    sim = Simulation(body())
    sim.step()
    A = system_matrix(sim.system, sim.x, sim.v, 0.01)
    assert sim.system.assembler.is_symmetric(A)
