"""Forces and integrators are found by name; user code can add or replace them."""

from __future__ import annotations

import numpy as np
import pytest

import fosssim
from fosssim import registry
from fosssim.forces.base import Param
from fosssim.io.xml import parse_scene


@pytest.fixture
def clean_registry():  # type: ignore[no-untyped-def]
    saved = registry.snapshot()
    yield
    registry.restore(saved)


def test_builtins_are_registered_by_xml_name() -> None:
    assert {"springforce", "simplegravity", "gravitationalforce", "constantforce", "dragdamping",
            "vortexforce"} <= set(registry.force_names())
    assert {"explicit-euler", "symplectic-euler", "forward-backward-euler",
            "linearized-implicit-euler", "implicit-euler"} <= set(registry.integrator_names())
    assert registry.integrator("forward-backward-euler") is registry.integrator("symplectic-euler")


def test_a_registered_force_is_read_from_xml_and_simulated(clean_registry) -> None:  # type: ignore[no-untyped-def]
    @fosssim.register_force
    class Wind(fosssim.Force):
        """A force to the right on every particle."""
        xml_name = "wind"
        params = (Param("strength", rule="nonnegative"),)
        has_hess_x = False

        def __init__(self, instances, system):  # type: ignore[no-untyped-def]
            super().__init__(instances, system)
            self.s = self.column(instances, "strength")

        def add_gradient(self, x, v, grad):  # type: ignore[no-untyped-def]
            grad[0::2] -= self.s.sum()

    scene = parse_scene('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.5"/>'
                        '<particle m="2" px="0" py="0" vx="0" vy="0" fixed="0"/>'
                        '<wind strength="4"/></scene>')
    sim = fosssim.Simulation(scene)
    sim.step()
    sim.step()
    np.testing.assert_allclose(sim.v, [2.0, 0.0])  # a = 4/2, for 1 s
    with pytest.raises(fosssim.SceneError, match="must be >= 0"):
        parse_scene('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.5"/>'
                    '<wind strength="-1"/></scene>')


def test_a_registered_integrator_replaces_the_builtin(clean_registry) -> None:  # type: ignore[no-untyped-def]
    calls = []

    @fosssim.register_integrator("explicit-euler")
    def frozen(system, x, v, dt):  # type: ignore[no-untyped-def]
        calls.append(dt)
        return x.copy(), v.copy()

    sim = fosssim.Simulation(parse_scene(
        '<scene><duration time="1"/><integrator type="explicit-euler" dt="0.5"/>'
        '<particle m="1" px="0" py="0" vx="1" vy="0" fixed="0"/></scene>'))
    sim.step()
    assert calls == [0.5] and sim.x[0] == 0.0


def test_describe_lists_parameters_for_forms() -> None:
    d = registry.force_class("springforce").describe()  # type: ignore[union-attr]
    assert d["type"] == "springforce"
    assert [p["name"] for p in d["params"]] == ["edge", "k", "l0", "b"]
    assert d["params"][0]["kind"] == "edge" and d["params"][3]["default"] == 0.0
