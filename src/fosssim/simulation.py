"""Simulation: a System, its state and the step loop. No I/O, no drawing.

Drive it step by step (``step``), set its state from outside (``set_state``:
the grader does, and so can a process that owns the scene and sends states),
and read energies and momentum for plots.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fosssim import collisions
from fosssim.catalogue import Catalogue
from fosssim.impulse import Impulse
from fosssim.scene import Scene
from fosssim.system import System

__all__ = ["Simulation", "Frame", "Trajectory"]

FloatArray = NDArray[np.float64]


@dataclass
class Frame:
    """The state after ``step`` steps (step 0 is the initial state)."""

    step: int
    t: float
    x: FloatArray
    v: FloatArray
    impulses: list[Impulse] = field(default_factory=list)


@dataclass
class Trajectory:
    """The frames of :meth:`Simulation.run` as arrays, frame 0 first (S steps: S+1 frames).

    ``t`` (S+1,) s; ``x``, ``v`` (S+1, N, 2), particle i in row i; ``kinetic``,
    ``potential``, ``total`` (S+1,) energies; ``momentum`` (S+1, 2); ``dt`` s;
    ``diverged_at``: the first step whose state was not finite, or None. (The
    course's file layout, flat (F, 2N), is :class:`fosssim.io.trajectory.Trajectory`.)
    """

    t: FloatArray
    x: FloatArray
    v: FloatArray
    kinetic: FloatArray
    potential: FloatArray
    total: FloatArray
    momentum: FloatArray
    dt: float
    diverged_at: int | None = None

    def to_dataframe(self, per: str = "frame"):  # type: ignore[no-untyped-def]
        """A pandas DataFrame: ``per="frame"`` one row a frame (t, energies, momentum);
        ``per="particle"`` one row per frame and particle (step, t, particle, x, y, vx, vy)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Trajectory.to_dataframe needs pandas, which is not installed: "
                              "pip install pandas (the arrays t, x, v, ... need nothing)") from None
        if per == "frame":
            return pd.DataFrame({"t": self.t, "kinetic": self.kinetic, "potential": self.potential,
                                 "total": self.total, "momentum_x": self.momentum[:, 0],
                                 "momentum_y": self.momentum[:, 1]})
        if per == "particle":
            frames, n = self.x.shape[0], self.x.shape[1]
            return pd.DataFrame({
                "step": np.repeat(np.arange(frames), n), "t": np.repeat(self.t, n),
                "particle": np.tile(np.arange(n), frames),
                "x": self.x[:, :, 0].ravel(), "y": self.x[:, :, 1].ravel(),
                "vx": self.v[:, :, 0].ravel(), "vy": self.v[:, :, 1].ravel()})
        raise ValueError(f"per must be 'frame' or 'particle', got {per!r}")


class Simulation:
    """Steps a scene with its integrator and collision handling.

    ``catalogue`` (for a Scene) says where its force types and integrator come from;
    default: ``fosssim.catalogue.default()``, the built-ins under this process's
    user registrations.
    """

    def __init__(self, scene: Scene | System, catalogue: Catalogue | None = None):
        self.system = scene if isinstance(scene, System) else System(scene, catalogue)
        if self.system.scene is None:
            raise ValueError("a Simulation needs a System built from a Scene "
                             "(System.from_arrays systems are stepped with an integrator directly)")
        self.scene: Scene = self.system.scene
        self.dt: float = self.scene.integrator.dt
        self.integrate = self.system.catalogue.integrator(self.scene.integrator.type)
        self.collisions = collisions.handler_for(self.system)
        self.x: FloatArray = self.system.x0.copy()
        self.v: FloatArray = self.system.v0.copy()
        self.step_index = 0
        self.impulses: list[Impulse] = []
        self.diverged_at: int | None = None  # first step whose state was not finite

    @property
    def t(self) -> float:
        return self.step_index * self.dt

    @property
    def num_steps(self) -> int:
        return self.scene.num_steps

    def reset(self) -> None:
        self.set_state(self.system.x0, self.system.v0, 0)
        self.diverged_at = None

    def set_state(self, x: FloatArray, v: FloatArray, step_index: int | None = None) -> None:
        """Replace the state (copied); ``step_index`` sets the clock if given."""
        self.x = np.array(x, dtype=np.float64, copy=True)
        self.v = np.array(v, dtype=np.float64, copy=True)
        if step_index is not None:
            self.step_index = step_index
        self.impulses = []

    def step(self) -> list[Impulse]:
        """Advance one step; returns (and keeps in ``impulses``) this step's impulses."""
        x_old, v_old = self.x, self.v
        # A blown-up state turns into inf/nan; that is reported once (diverged_at), not warned
        # about by numpy at every operation.
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            x_new, v_new = self.integrate(self.system, x_old, v_old, self.dt)
            impulses: list[Impulse] = []
            if self.collisions is not None:
                x_new, v_new = x_new.copy(), v_new.copy()
                impulses = self.collisions.handle(x_old, v_old, x_new, v_new, self.dt)
        self.x, self.v = x_new, v_new
        self.step_index += 1
        if self.diverged_at is None and not (np.isfinite(x_new).all() and np.isfinite(v_new).all()):
            self.diverged_at = self.step_index
        self.impulses = impulses
        return impulses

    def frame(self) -> Frame:
        return Frame(self.step_index, self.t, self.x.copy(), self.v.copy(), list(self.impulses))

    def frames(self, steps: int | None = None,
               progress: Callable[[int], None] | None = None) -> Iterator[Frame]:
        """The current frame, then one per step, ``steps`` (default: the scene's) in all."""
        steps = self.num_steps if steps is None else steps
        yield self.frame()
        for k in range(steps):
            self.step()
            if progress is not None:
                progress(k + 1)
            yield self.frame()

    def run(self, steps: int | None = None, duration: float | None = None) -> Trajectory:
        """Step on from the current state and return every frame as arrays.

        ``steps`` steps, or those of ``duration`` seconds (ceil(duration / dt), the
        original's rule), or by default the scene's whole duration from step 0 on.
        """
        if steps is not None and duration is not None:
            raise ValueError("Simulation.run takes steps or duration, not both")
        if duration is not None:
            if not (isinstance(duration, (int, float)) and np.isfinite(duration) and duration >= 0):
                raise ValueError(f"duration must be a number of seconds >= 0, got {duration!r}")
            steps = int(np.ceil(duration / self.dt))
        elif steps is None:
            steps = max(0, self.num_steps - self.step_index)
        if not isinstance(steps, (int, np.integer)) or isinstance(steps, bool) or steps < 0:
            raise ValueError(f"steps must be a whole number >= 0, got {steps!r}")
        steps = int(steps)
        n = self.system.n
        x = np.empty((steps + 1, n, 2))
        v = np.empty((steps + 1, n, 2))
        energies = np.empty((steps + 1, 2))
        momentum = np.empty((steps + 1, 2))
        t = np.empty(steps + 1)
        for k in range(steps + 1):
            if k:
                self.step()
            x[k], v[k] = self.x.reshape(n, 2), self.v.reshape(n, 2)
            energies[k] = self.kinetic_energy(), self.potential_energy()
            with np.errstate(over="ignore", invalid="ignore"):
                momentum[k] = self.momentum()
            t[k] = self.t
        return Trajectory(t=t, x=x, v=v, kinetic=energies[:, 0], potential=energies[:, 1],
                          total=energies.sum(axis=1), momentum=momentum, dt=self.dt,
                          diverged_at=self.diverged_at)

    # --- read-outs --------------------------------------------------------------
    def kinetic_energy(self) -> float:
        with np.errstate(over="ignore", invalid="ignore"):
            return self.system.kinetic_energy(self.v)

    def potential_energy(self) -> float:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return self.system.potential_energy(self.x, self.v)

    def momentum(self) -> FloatArray:
        return self.system.momentum(self.v)
