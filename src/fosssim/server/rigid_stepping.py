"""RigidStepper: a rigid-body scene behind the session's Stepper interface.

Rigid bodies take no user code, so they always run here, in the session's
thread. Frames are ``kinds.rigid.frames`` (kind ``FRAME_KIND_RIGID``): every
body's X, theta, V, omega, the energies and momenta, and the contacts found in
the step that made the frame. ``geometry()`` is what the page needs once, in
``rigid_loaded``: each body's vertices in body space, mass, inertia, radius.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fosssim.kinds.rigid import RigidScene, RigidSimulation
from fosssim.kinds.rigid.frames import encode_rigid_frame
from fosssim.scene import SceneError
from fosssim.server.stepping import SimulationFailed

__all__ = ["RigidStepper"]

_FLOAT32_MAX = float(np.finfo(np.float32).max)


class RigidStepper:
    """A :class:`RigidSimulation` stepped for a session; ``n`` is the number of bodies."""

    triangles: list[tuple[int, int, int]] = []

    def __init__(self, scene: RigidScene):
        self.scene = scene
        self.sim = RigidSimulation(scene)  # SceneError for what it cannot run
        self.n = self.sim.model.n
        self.dt = float(self.sim.dt)
        self.num_steps = int(self.sim.num_steps)

    @property
    def step_index(self) -> int:
        return self.sim.step_index

    def geometry(self) -> list[dict[str, Any]]:
        """Per body: ``vertices`` in body space (m, theta = 0), ``mass`` (kg), ``inertia``
        (kg·m²), ``r`` (the collision radius, m), ``fixed``."""
        model = self.sim.model
        out = []
        for b in range(self.n):
            verts = model.body(b)
            out.append({"vertices": [(float(x), float(y)) for x, y in verts],
                        "mass": float(model.M[b]), "inertia": float(model.I[b]),
                        "r": float(model.r[b]), "fixed": bool(model.fixed[b])})
        return out

    def frame(self) -> bytes:
        sim = self.sim
        s = sim.state
        with np.errstate(over="ignore", invalid="ignore"):
            e = sim.energies()
            p, L = sim.momentum()
            c = sim.contacts  # those of the step that made this state (none at frame 0)
            return encode_rigid_frame(
                self.step_index, float(sim.t), s.X, s.theta, s.V, s.omega,
                translational=float(e["translational"]), rotational=float(e["rotational"]),
                potential=float(e["potential"]), momentum=p, angular_momentum=float(L),
                contact_positions=c.positions, contact_normals=c.normals, contact_pairs=c.pairs)

    def advance(self, steps: int, every: int) -> list[bytes]:
        frames: list[bytes] = []
        for k in range(1, steps + 1):
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    self.sim.step()
            except SceneError:
                raise
            except Exception as exc:  # the contact solver's own failure (ContactResponseError)
                raise SimulationFailed(f"step {self.step_index + 1} failed: {exc}", frames) from exc
            s = self.sim.state
            if not (np.abs(s.X).max(initial=0.0) < _FLOAT32_MAX and np.isfinite(s.V).all()
                    and np.isfinite(s.omega).all() and np.isfinite(s.theta).all()):
                raise SimulationFailed(
                    f"the bodies' state became infinite or NaN at step {self.step_index} "
                    f"(t = {self.sim.t:g}); try a smaller dt or softer springs", frames)
            if k % every == 0 or k == steps:
                frames.append(self.frame())
        return frames

    def reset(self) -> None:
        self.sim.reset()

