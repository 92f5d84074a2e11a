"""One step of rigid bodies: forces, the integrator, then contacts and their response.

``step(model, state)`` is a pure function of its arguments (it returns a new
:class:`RigidState` and changes nothing); ``step_with_contacts`` also returns
the contacts it found. In order (spec, "Rigid bodies"):

1. F (N, 2), tau (N,) from the state at the start of the step, force by force in
   the model's order (gravity, springs, wind);
2. the integrator (explicit or symplectic Euler; fixed bodies untouched);
3. with collision handling: contacts detected at the new positions, then the
   response changes V and omega only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.contacts import Contacts, contact_matrix, detect_contacts, no_contacts
from fosssim.kinds.rigid.model import RigidModel
from fosssim.kinds.rigid.responses import MAX_GR_PASSES, respond
from fosssim.kinds.rigid.state import RigidState

__all__ = ["step", "step_with_contacts", "forces_and_torques", "contacts_of"]

FloatArray = NDArray[np.float64]


def forces_and_torques(model: RigidModel, state: RigidState) -> tuple[FloatArray, FloatArray]:
    """The total force F (N, 2) (N) and torque tau (N,) (N·m) on every body."""
    F = np.zeros((model.n, 2))
    tau = np.zeros(model.n)
    for force in model.forces:
        force.accumulate(model, state, F, tau)
    return F, tau


def contacts_of(model: RigidModel, state: RigidState) -> Contacts:
    """The contacts between the bodies at ``state``'s positions."""
    return detect_contacts(state.X, state.theta, model.body_vertices, model.offsets,
                           model.owner, model.following, model.r)


def step_with_contacts(model: RigidModel, state: RigidState,
                       max_passes: int = MAX_GR_PASSES) -> tuple[RigidState, Contacts]:
    """The state after one step of ``model.dt``, and the contacts of that step.

    Raises :class:`fosssim.kinds.rigid.responses.ContactResponseError` when the
    response cannot be computed (a generalized reflection that does not end).
    """
    assert model.integrator is not None
    F, tau = forces_and_torques(model, state)
    new = model.integrator(model, state, F, tau)
    if model.response is None:
        return new, no_contacts()
    contacts = contacts_of(model, new)
    if len(contacts) == 0:
        return new, contacts
    free = model.free
    movable = free[contacts.pairs[:, 0]] | free[contacts.pairs[:, 1]]
    N = contact_matrix(contacts.subset(movable), model.n)
    if N.shape[1] == 0:
        return new, contacts
    free3 = np.repeat(free, 3)
    qdot = respond(model.response, N, model.mass3, free3, new.qdot(), max_passes)
    return new.with_qdot(qdot), contacts


def step(model: RigidModel, state: RigidState) -> RigidState:
    """The state after one step of ``model.dt``."""
    return step_with_contacts(model, state)[0]
