"""RigidSimulation: a rigid-body scene's model, its state and the step loop; read-outs.

The stateful shell over the pure ``step_with_contacts(model, state)``, for the
command line, the grader's callers and the web app. No I/O, no drawing.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.catalogue import RigidCatalogue
from fosssim.kinds.rigid.contacts import Contacts, no_contacts
from fosssim.kinds.rigid.model import RigidModel, compile_model, initial_state
from fosssim.kinds.rigid.readouts import energies, momentum, world_vertices
from fosssim.kinds.rigid.scene import RigidScene, check_rigid_scene
from fosssim.kinds.rigid.state import RigidState
from fosssim.kinds.rigid.step import step_with_contacts
from fosssim.kinds.stepping import SteppedSimulation
from fosssim.scene import SceneError

__all__ = ["RigidSimulation"]

FloatArray = NDArray[np.float64]


class RigidSimulation(SteppedSimulation[RigidState]):
    """Steps a rigid-body scene. ``state`` is the current :class:`RigidState`, ``contacts``
    those found in the last step (none before the first)."""

    def __init__(self, scene: RigidScene, catalogue: RigidCatalogue | None = None):
        known = catalogue if catalogue is not None else RigidCatalogue.builtin()
        problems = check_rigid_scene(scene, tuple(known.integrators))
        if problems:
            raise SceneError(problems)
        self.scene = scene
        self.model: RigidModel = compile_model(scene, known)
        self.state: RigidState = initial_state(self.model)
        self.contacts: Contacts = no_contacts()

    @property
    def steps(self) -> int:
        """Steps of the whole run: ceil(duration / dt)."""
        return self.num_steps

    def reset(self) -> None:
        self.state = initial_state(self.model)
        self.contacts = no_contacts()

    def step(self) -> None:
        """One step; raises ContactResponseError when the response cannot be computed."""
        self.state, self.contacts = step_with_contacts(self.model, self.state)

    # --- read-outs ----------------------------------------------------------------
    def world_vertices(self) -> list[FloatArray]:
        """Each body's vertices in the world, (n_b, 2) arrays."""
        return world_vertices(self.model, self.state)

    def energies(self) -> dict[str, float]:
        """translational, rotational, potential (J)."""
        return energies(self.model, self.state)

    def momentum(self) -> tuple[FloatArray, float]:
        """(P (2,), L about the origin) of all bodies."""
        return momentum(self.model, self.state)
