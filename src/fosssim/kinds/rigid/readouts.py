"""What is read off a rigid-body state: energies, momenta, world shapes.

All pure functions of (model, state). The trajectory file's per-step values
(spec, "Trajectory file") come from here too: per body P = M V, Lcom = M (X × V),
Lspin = I omega, Tcom = ½ M |V|², Tspin = ½ I omega², and the potential U of
gravity and springs (one value).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fosssim.kinds.rigid.kernels import world_points
from fosssim.kinds.rigid.model import RigidModel
from fosssim.kinds.rigid.state import RigidState

__all__ = ["potential_energy", "energies", "momentum", "per_body", "world_vertices"]

FloatArray = NDArray[np.float64]


def potential_energy(model: RigidModel, state: RigidState) -> float:
    """U (J) of the forces that have one (gravity, springs), in the model's order."""
    u = 0.0
    for force in model.forces:
        u += force.energy(model, state)
    return float(u)


def per_body(model: RigidModel, state: RigidState) -> dict[str, FloatArray]:
    """P (N, 2) kg·m/s; Lcom, Lspin (N,) kg·m²/s; Tcom, Tspin (N,) J."""
    M, I, X, V, w = model.M, model.I, state.X, state.V, state.omega
    return {
        "P": M[:, None] * V,
        "Lcom": M * (X[:, 0] * V[:, 1] - X[:, 1] * V[:, 0]),
        "Lspin": I * w,
        "Tcom": 0.5 * M * (V[:, 0] * V[:, 0] + V[:, 1] * V[:, 1]),
        "Tspin": 0.5 * I * w * w,
    }


def energies(model: RigidModel, state: RigidState) -> dict[str, float]:
    """translational (½ M |V|²), rotational (½ I omega²) and potential energy (J), summed
    over every body (fixed ones too)."""
    b = per_body(model, state)
    return {"translational": float(b["Tcom"].sum()), "rotational": float(b["Tspin"].sum()),
            "potential": potential_energy(model, state)}


def momentum(model: RigidModel, state: RigidState) -> tuple[FloatArray, float]:
    """(P (2,) total linear momentum, L total angular momentum about the origin:
    sum M X × V + I omega)."""
    b = per_body(model, state)
    return b["P"].sum(axis=0), float(b["Lcom"].sum() + b["Lspin"].sum())


def world_vertices(model: RigidModel, state: RigidState) -> list[FloatArray]:
    """Each body's vertices in the world, a list of (n_b, 2) arrays."""
    w = world_points(state.X, state.theta, model.owner, model.body_vertices)
    return [w[model.offsets[b]:model.offsets[b + 1]] for b in range(model.n)]
