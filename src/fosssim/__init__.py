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
from fosssim.catalogue import (Catalogue, register_collision_hook, register_force,
                               register_integrator)
from fosssim.derivatives import DerivativeProblem, DerivativeReport, check_derivatives
from fosssim.scene import Scene, SceneError
from fosssim.simulation import Simulation
from fosssim.system import System

__version__ = "0.1.0"


def widget(scene, catalogue=None, **options):  # type: ignore[no-untyped-def]
    """The player in a Jupyter notebook (play, pause, scrub, energy plot) for ``scene``:
    a Scene, a scene file's path or a demo's name. Needs anywidget (the ``notebook``
    extra); see :func:`fosssim.notebook.widget` for the options."""
    from fosssim.notebook import widget as _widget
    return _widget(scene, catalogue, **options)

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
    "register_collision_hook",
    "widget",
    "__version__",
]
