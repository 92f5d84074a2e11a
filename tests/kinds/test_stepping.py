"""The step loop's bookkeeping shared by the kinds: steps from the duration, t and the
step index from the state, the states of a run with their progress."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from fosssim.kinds.fluids import FluidScene, FluidSimulation
from fosssim.kinds.rigid import RigidSimulation
from fosssim.kinds.rigid.demos import RIGID_DEMOS
from fosssim.kinds.stepping import SteppedSimulation, steps_for


@pytest.mark.parametrize("duration, dt, steps", [
    (0.3, 0.01, 30),      # 0.3 / 0.01 = 29.999999999999996 in float64: ceil gives 30
    (1.0, 0.3, 4),        # a last, partial step
    (0.0, 0.01, 0),
    (1e300, 1e-300, 2**63 - 1),   # the ratio overflows: more than any run takes
])
def test_steps_for(duration: float, dt: float, steps: int) -> None:
    assert steps_for(duration, dt) == steps


@dataclass(frozen=True)
class _State:
    step: int
    x: float


@dataclass(frozen=True)
class _Scene:
    num_steps: int


@dataclass(frozen=True)
class _Model:
    dt: float


class _Decay(SteppedSimulation[_State]):
    """x' = -x by explicit Euler: a kind of one number."""

    def __init__(self) -> None:
        self.scene, self.model, self.state = _Scene(5), _Model(0.25), _State(0, 1.0)

    def step(self) -> None:
        s = self.state
        self.state = _State(s.step + 1, s.x - self.model.dt * s.x)


def test_the_loop_of_a_kind() -> None:
    sim = _Decay()
    done: list[int] = []
    xs = [s.x for s in sim.states(progress=done.append)]
    assert xs == [0.75 ** k for k in range(6)]          # the state, then one per step
    assert done == [1, 2, 3, 4, 5]
    assert (sim.step_index, sim.t, sim.dt, sim.num_steps) == (5, 1.25, 0.25, 5)
    assert len(list(sim.states(2))) == 3 and sim.step_index == 7


def test_the_kinds_keep_their_clocks() -> None:
    fluid = FluidSimulation(FluidScene(pattern=1, n=8, duration=0.05), sweeps="numpy")
    rigid = RigidSimulation(RIGID_DEMOS[next(iter(RIGID_DEMOS))]())
    for sim in (fluid, rigid):
        states = list(sim.states(3))
        assert [s.step for s in states] == [0, 1, 2, 3]
        assert sim.step_index == 3 and sim.t == pytest.approx(3 * sim.dt)
    assert fluid.num_steps == 5 and rigid.steps == rigid.num_steps == rigid.scene.num_steps
