"""Forces and integrators are found by name in a catalogue; users' code adds or replaces them."""

from __future__ import annotations

import importlib
import threading
from collections.abc import Iterator

import numpy as np
import pytest

import fosssim
from fosssim import catalogue as cat
from fosssim.catalogue import Catalogue
from fosssim.forces.base import Param
from fosssim.io.json import scene_from_dict
from fosssim.io.xml import parse_scene

ONE_PARTICLE = ('<scene><duration time="1"/><integrator type="explicit-euler" dt="0.5"/>'
                '<particle m="2" px="0" py="0" vx="1" vy="0" fixed="0"/>{extra}</scene>')

WIND = '''
import fosssim

@fosssim.register_force
class Wind(fosssim.Force):
    """A force to the right on every particle."""
    xml_name = "wind"
    params = (fosssim.Param("strength", rule="nonnegative"),)
    has_hess_x = False

    def __init__(self, instances, system):
        super().__init__(instances, system)
        self.s = self.column(instances, "strength")

    def add_gradient(self, x, v, grad):
        grad[0::2] -= self.s.sum()
'''

FROZEN = '''
import fosssim

@fosssim.register_integrator("explicit-euler")
def frozen(system, x, v, dt):
    return x.copy(), v.copy()
'''


@pytest.fixture
def clean_user_layer() -> Iterator[None]:
    layer = cat.user_layer()
    saved = layer.copy()
    yield
    layer.forces, layer.integrators = saved.forces, saved.integrators


def test_builtins_are_listed_by_xml_name() -> None:
    c = Catalogue.builtin()
    assert {"springforce", "simplegravity", "gravitationalforce", "constantforce", "dragdamping",
            "vortexforce", "elasticbodyspringforce", "elasticbodybendingforce",
            "elasticbodycstforce"} == set(c.force_names())
    assert {"explicit-euler", "symplectic-euler", "forward-backward-euler",
            "linearized-implicit-euler", "implicit-euler"} == set(c.integrator_names())
    assert c.integrator("forward-backward-euler") is c.integrator("symplectic-euler")


def test_a_loaded_module_registers_into_its_own_catalogue_only() -> None:
    mine = Catalogue.builtin()
    mine.load_module(WIND + FROZEN)
    assert "wind" in mine.force_names()
    # Neither the built-ins, a second catalogue, nor the process default saw it.
    assert "wind" not in Catalogue.builtin().force_names()
    assert "wind" not in cat.default().force_names()
    scene = parse_scene(ONE_PARTICLE.format(extra='<wind strength="4"/>'), catalogue=mine)
    sim = fosssim.Simulation(scene, mine)
    sim.step()
    np.testing.assert_array_equal(sim.x, [0.0, 0.0])  # the frozen integrator took the step
    # The same file under the built-ins: <wind> is unknown there (ignored with a warning).
    warnings: list[str] = []
    plain = parse_scene(ONE_PARTICLE.format(extra='<wind strength="4"/>'), warn=warnings.append)
    assert plain.forces == [] and "unknown element <wind>" in warnings[0]
    sim = fosssim.Simulation(plain)
    sim.step()
    np.testing.assert_array_equal(sim.x, [0.5, 0.0])  # the built-in explicit Euler


def test_a_registered_force_is_read_from_xml_and_json_and_checked() -> None:
    mine = Catalogue.builtin()
    mine.load_module(WIND)
    scene = parse_scene(ONE_PARTICLE.format(extra='<wind strength="4"/>'), catalogue=mine)
    sim = fosssim.Simulation(scene, mine)
    sim.step()
    sim.step()
    np.testing.assert_allclose(sim.v, [3.0, 0.0])  # 1 + 4/2 for 1 s
    again = scene_from_dict(scene.model_dump(mode="json"), catalogue=mine)
    assert again == scene
    with pytest.raises(fosssim.SceneError, match="must be >= 0"):
        parse_scene(ONE_PARTICLE.format(extra='<wind strength="-1"/>'), catalogue=mine)


def test_script_registrations_win_whatever_the_import_order(clean_user_layer: None) -> None:
    """The README's example: a script registers before anything looked up the built-ins."""
    calls: list[float] = []

    @fosssim.register_integrator("explicit-euler")
    def frozen(system, x, v, dt):  # type: ignore[no-untyped-def]
        calls.append(dt)
        return x.copy(), v.copy()

    importlib.import_module("fosssim.integrators")  # importing the built-ins changes nothing
    sim = fosssim.Simulation(parse_scene(ONE_PARTICLE.format(extra="")))
    sim.step()
    assert calls == [0.5] and sim.x[0] == 0.0
    assert Catalogue.builtin().integrator("explicit-euler") is not frozen


def test_two_threads_load_different_code_without_seeing_each_other() -> None:
    results: dict[str, list[str]] = {}

    def load(name: str, source: str) -> None:
        c = Catalogue.builtin()
        c.load_module(source, f"{name}.py", module_name=f"user_{name}")
        results[name] = c.force_names()

    threads = [threading.Thread(target=load, args=("a", WIND)),
               threading.Thread(target=load, args=("b", FROZEN))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert "wind" in results["a"] and "wind" not in results["b"]


def test_bad_registrations_say_what_is_expected() -> None:
    c = Catalogue()
    with pytest.raises(ValueError, match="has no xml_name"):
        with c.collecting():
            @fosssim.register_force
            class Nameless(fosssim.Force):
                pass
    with pytest.raises(TypeError, match="subclass of fosssim.Force"):
        c.add_force(int)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="needs the integrator's name"):
        fosssim.register_integrator()


def test_described_forces_check_their_parameters() -> None:
    mine = Catalogue.builtin()
    mine.load_module(WIND)
    described = Catalogue.builtin().with_described([mine.force_class("wind").describe()])  # type: ignore[union-attr]
    scene = parse_scene(ONE_PARTICLE.format(extra='<wind strength="4"/>'), catalogue=described)
    assert scene.forces[0].params == {"strength": 4.0}
    with pytest.raises(fosssim.SceneError, match="must be >= 0"):
        parse_scene(ONE_PARTICLE.format(extra='<wind strength="-1"/>'), catalogue=described)
    with pytest.raises(RuntimeError, match="code that runs elsewhere"):
        fosssim.Simulation(scene, described).step()


def test_describe_lists_parameters_for_forms() -> None:
    d = Catalogue.builtin().force_class("springforce").describe()  # type: ignore[union-attr]
    assert d["type"] == "springforce"
    assert [p["name"] for p in d["params"]] == ["edge", "k", "l0", "b"]
    assert d["params"][0]["kind"] == "edge" and d["params"][3]["default"] == 0.0
    assert Param("k").describe()["required"] is True


@pytest.mark.parametrize("params, says", [
    ("(Param('type'),)", "cannot be called 'type'"),
    ("(Param('k'), Param('k'))", "declared twice"),
    ("(Param('k', kind='vector'),)", "kind 'vector' is not one of"),
    ("(Param('k', rule='small'),)", "rule 'small' is not one of"),
    ("(Param('my k'),)", "is not a name"),
    ("(Param('k', default=float('nan')),)", "is not a finite number"),
    ("['k']", "must be a tuple of fosssim.Param"),
    ("(); xml_name = 'particle'", "not a force; choose another"),
])
def test_a_force_with_bad_declarations_is_refused_at_its_registration(params: str,
                                                                      says: str) -> None:
    source = ("import fosssim\nfrom fosssim import Param\n\n@fosssim.register_force\n"
              f"class Bad(fosssim.Force):\n    xml_name = 'bad'\n    params = {params}\n")
    with pytest.raises(ValueError, match=says) as info:
        Catalogue().load_module(source, "bad.py")
    # the user's line of the decorator is in the traceback
    import traceback
    assert any(f.filename == "bad.py" for f in traceback.extract_tb(info.tb))


def test_described_types_with_bad_declarations_are_refused() -> None:
    d = {"type": "w", "params": [{"name": "type", "kind": "float", "required": True}]}
    with pytest.raises(ValueError, match="cannot be called 'type'"):
        Catalogue.builtin().with_described([d])
