"""The step loop's bookkeeping every kind's simulation shares: t, step index, steps.

A kind's simulation keeps a ``model`` with a step ``dt`` (s) and a ``state`` that
counts its ``step``; :class:`SteppedSimulation` derives the time and the step
index from them and runs the loop; the kind says what one step is.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

from fosssim.scene import steps_for  # the one rule, re-exported for the kinds

__all__ = ["steps_for", "SteppedSimulation"]

S = TypeVar("S")


class SteppedSimulation(Generic[S]):
    """The shell of a kind's simulation: ``scene`` (with ``num_steps``), ``model`` (with
    ``dt``), ``state`` (with ``step``); subclasses define :meth:`step`, which advances
    ``state`` by one step."""

    scene: Any
    model: Any
    state: S

    @property
    def dt(self) -> float:
        return float(self.model.dt)

    @property
    def t(self) -> float:
        """Time of the current state (s): its step index times dt."""
        return self.state.step * self.model.dt  # type: ignore[attr-defined, no-any-return]

    @property
    def step_index(self) -> int:
        return int(self.state.step)  # type: ignore[attr-defined]

    @property
    def num_steps(self) -> int:
        """Steps of the whole run: ceil(duration / dt)."""
        return int(self.scene.num_steps)

    def step(self) -> object:
        raise NotImplementedError

    def states(self, steps: int | None = None,
               progress: Callable[[int], None] | None = None) -> Iterator[S]:
        """The current state, then one per step, ``steps`` (default: the scene's) in all;
        ``progress(k)`` after step k."""
        steps = self.num_steps if steps is None else steps
        yield self.state
        for k in range(steps):
            self.step()
            yield self.state
            if progress is not None:
                progress(k + 1)
