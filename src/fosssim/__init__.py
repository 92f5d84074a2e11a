"""fosssim: FOSSSim, the 2D physics simulator of a physically based animation course.

The pieces, bottom to top: :mod:`fosssim.scene` (what a file describes),
:mod:`fosssim.system` (a scene compiled to arrays), :mod:`fosssim.forces` and
:mod:`fosssim.integrators` (found by name through :mod:`fosssim.registry`),
:mod:`fosssim.simulation` (the step loop), :mod:`fosssim.io` (XML, JSON,
trajectories), :mod:`fosssim.grading` (the course's grader) and
:mod:`fosssim.mesh` (elastic sheets and rods as scenes).
"""

from fosssim.forces.base import Force, Param
from fosssim.impulse import Impulse
from fosssim.io import load_scene, save_scene
from fosssim.registry import register_force, register_integrator
from fosssim.scene import Scene, SceneError
from fosssim.simulation import Simulation
from fosssim.system import System

__version__ = "0.1.0"

__all__ = [
    "Force",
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
