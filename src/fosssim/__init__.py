"""fosssim: FOSSSim, the 2D physics simulator of a physically based animation course.

The pieces, bottom to top: :mod:`fosssim.scene` (what a file describes),
:mod:`fosssim.system` (a scene compiled to arrays), :mod:`fosssim.forces` and
:mod:`fosssim.integrators` (found by name in a :mod:`fosssim.catalogue`),
:mod:`fosssim.simulation` (the step loop), :mod:`fosssim.io` (XML, JSON,
trajectories), :mod:`fosssim.grading` (the course's grader) and
:mod:`fosssim.mesh` (elastic sheets and rods as scenes).
"""

from fosssim.forces.base import Force, Param
from fosssim.forces.per_instance import ForceResultError, InstanceForce
from fosssim.impulse import Impulse
from fosssim.io import load_scene, save_scene
from fosssim.catalogue import Catalogue, register_force, register_integrator
from fosssim.derivatives import DerivativeProblem, DerivativeReport, check_derivatives
from fosssim.scene import Scene, SceneError
from fosssim.simulation import Simulation
from fosssim.system import System

__version__ = "0.1.0"

__all__ = [
    "Catalogue",
    "Force",
    "InstanceForce",
    "ForceResultError",
    "check_derivatives",
    "DerivativeReport",
    "DerivativeProblem",
    "Param",
    "Impulse",
    "Scene",
    "SceneError",
    "Simulation",
    "System",
    "load_scene",
    "save_scene",
    "register_force",
    "register_integrator",
    "__version__",
]
