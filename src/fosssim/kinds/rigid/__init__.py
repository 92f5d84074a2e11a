"""Rigid bodies (Theme 3 of the course): polygons of mass points moved by gravity, springs
and wind, with all-pairs contacts answered by an LCP, a velocity projection, or their
generalized reflections, as the original does (spec, "Rigid bodies").

Parts, as every kind has them:

- ``scene``: :class:`RigidScene` (pydantic), the XML/JSON form; ``check_rigid_scene``;
- ``xml`` / ``json``: reading (located errors, the repeated ``p``) and writing;
- ``model``: :class:`RigidModel`, what a scene compiles to (M, X0, I, body-space
  vertices, radii, forces); ``state``: :class:`RigidState` (X, theta, V, omega);
- ``kernels``: rotations and world points over flat arrays; ``forces``: gravity,
  springs, wind (objects over flat arrays, by XML name); ``integrators``: explicit
  and symplectic Euler; ``catalogue``: :class:`RigidCatalogue` of both;
- ``contacts``: vertex-edge detection, the ordered contact set, the N matrix;
  ``lcp``: Dantzig pivoting; ``qp``: Goldfarb-Idnani with the original's early exit;
  ``responses``: lcp, velocity-projection and their generalized reflections;
- ``step``: ``step(model, state) -> state``, pure; ``simulation``:
  :class:`RigidSimulation` (state + loop + read-outs); ``readouts``: energies, momenta;
- ``trajectory``: the course's binary file and a .npz; ``grading``: its rule;
  ``cli``: what ``fosssim run`` / ``grade`` do with a rigid-body scene.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

# The pure step, imported now: a function named as its module must be bound after the
# module is (importing ``fosssim.kinds.rigid.step`` binds the module under that name).
from fosssim.kinds.rigid.step import step, step_with_contacts

# Every other name is imported from its module when first asked for: reading a scene file
# (fosssim.io.xml, on every command) needs neither the grader nor the trajectory formats.
_WHERE = {
    "RigidCatalogue": "catalogue",
    "Contacts": "contacts", "detect_contacts": "contacts", "contact_matrix": "contacts",
    "BUILTIN_RIGID_FORCES": "forces", "RigidForce": "forces",
    "RigidGradeReport": "grading", "grade_rigid": "grading",
    "RigidModel": "model", "compile_model": "model", "initial_state": "model",
    "ContactResponseError": "responses",
    "RigidBody": "scene", "RigidCollision": "scene", "RigidGravity": "scene",
    "RigidScene": "scene", "RigidSpring": "scene", "RigidVertex": "scene", "RigidWind": "scene",
    "check_rigid_scene": "scene",
    "RigidSimulation": "simulation",
    "RigidState": "state",
    "RigidBinWriter": "trajectory", "RigidNpzWriter": "trajectory",
    "RigidTrajectory": "trajectory", "read_rigid_bin": "trajectory",
    "read_rigid_npz": "trajectory", "read_rigid_trajectory": "trajectory",
}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'fosssim.kinds.rigid' has no attribute '{name}'")
    value = getattr(import_module(f"fosssim.kinds.rigid.{module}"), name)
    globals()[name] = value
    return value


if TYPE_CHECKING:
    from fosssim.kinds.rigid.catalogue import RigidCatalogue
    from fosssim.kinds.rigid.contacts import Contacts, contact_matrix, detect_contacts
    from fosssim.kinds.rigid.forces import BUILTIN_RIGID_FORCES, RigidForce
    from fosssim.kinds.rigid.grading import RigidGradeReport, grade_rigid
    from fosssim.kinds.rigid.model import RigidModel, compile_model, initial_state
    from fosssim.kinds.rigid.responses import ContactResponseError
    from fosssim.kinds.rigid.scene import (RigidBody, RigidCollision, RigidGravity, RigidScene,
                                           RigidSpring, RigidVertex, RigidWind,
                                           check_rigid_scene)
    from fosssim.kinds.rigid.simulation import RigidSimulation
    from fosssim.kinds.rigid.state import RigidState
    from fosssim.kinds.rigid.trajectory import (RigidBinWriter, RigidNpzWriter,
                                                RigidTrajectory, read_rigid_bin,
                                                read_rigid_npz, read_rigid_trajectory)

__all__ = [
    "RigidScene", "RigidVertex", "RigidBody", "RigidGravity", "RigidSpring", "RigidWind",
    "RigidCollision", "check_rigid_scene",
    "RigidModel", "compile_model", "initial_state", "RigidState",
    "RigidForce", "BUILTIN_RIGID_FORCES", "RigidCatalogue",
    "Contacts", "detect_contacts", "contact_matrix", "ContactResponseError",
    "step", "step_with_contacts", "RigidSimulation",
    "RigidTrajectory", "RigidBinWriter", "RigidNpzWriter", "read_rigid_bin", "read_rigid_npz",
    "read_rigid_trajectory",
    "RigidGradeReport", "grade_rigid",
]
