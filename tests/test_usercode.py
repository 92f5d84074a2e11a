"""A user's module into a catalogue: what it defines is described from its declarations, and
its plug-ins' results are checked with messages that name them."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.simulation import Simulation
from fosssim.usercode import UserCodeError, load_user_code, problem_of

ODD = '''
import fosssim

@fosssim.register_force
class Odd(fosssim.Force):
    xml_name = "odd"
    description = property(lambda self: 1 / 0)
    has_energy = "yes"

    @classmethod
    def describe(cls):
        return {"type": 3, "junk": object()}

    def add_gradient(self, x, v, grad):
        pass
'''


def test_what_a_module_defines_is_described_from_its_declarations() -> None:
    summary = load_user_code(ODD, "odd.py").summary()
    json.dumps(summary)  # whatever the class put in describe() or description
    assert summary["forces"] == [{"type": "odd", "description": "", "params": [],
                                  "has_energy": True, "has_hess_x": True, "has_hess_v": False}]


def scene(integrator: str, forces: list[ForceSpec] | None = None) -> Scene:
    return Scene(particles=[Particle(px=0.0), Particle(px=1.0)], edges=[Edge(i=0, j=1)],
                 forces=forces or [], integrator=Integrator(type=integrator, dt=0.1))


@pytest.mark.parametrize("body, says", [
    ("return x", "returned ndarray; expected a pair (x_new, v_new)"),
    ("return x[:2], v", "returned x_new of shape (2,); expected (4,) (2 entries per particle, "
                        "2 particles)"),
    ("return x, v * float('nan')", "returned v_new in which 4 entries are NaN or infinite"),
    ("return 'x', v", "returned x_new of type str; expected a float array of shape (4,)"),
])
def test_an_integrators_result_is_checked(body: str, says: str) -> None:
    code = load_user_code("import fosssim\n\n@fosssim.register_integrator('mine')\n"
                          f"def mine(system, x, v, dt):\n    {body}\n", "mine.py")
    sim = Simulation(scene("mine"), code.catalogue)
    with pytest.raises(UserCodeError, match="integrator 'mine' \\(mine\\) ") as info:
        sim.step()
    assert says in str(info.value)
    assert says in problem_of(info.value, "mine.py", "step 1")["message"]


def test_a_vectorized_forces_nan_names_the_force() -> None:
    code = load_user_code("import fosssim\n\n@fosssim.register_force\n"
                          "class Bad(fosssim.Force):\n    xml_name = 'bad'\n"
                          "    def add_gradient(self, x, v, grad):\n"
                          "        grad[1] = float('nan')\n", "bad.py")
    sim = Simulation(scene("explicit-euler", [ForceSpec(type="bad")]), code.catalogue)
    with pytest.raises(UserCodeError, match=r"force <bad> \(Bad\): after add_gradient 1 "
                                            r"entries are NaN or infinite \(at 1\)"):
        sim.step()
    assert np.isfinite(sim.x).all()  # the state was not replaced
