"""Exercises: the course's milestones as folders, and checking a user's code against them.

The package holds the shipped exercise folders (``t1-explicit-euler/`` ...: instructions.md,
stub.py, scenes/, optionally exercise.toml and reference.py) beside its code:

- :mod:`.library`: :class:`Exercise`, :func:`find_exercises`, :func:`resolve_exercise`;
- :mod:`.runners`: where code runs (the sandbox, or this process) behind one interface;
- :mod:`.checking`: :func:`check_exercise` (per scene, the course's per-step rule against
  the reference), :class:`CheckReport`, :class:`SceneCheck`, :func:`reference_trajectory`;
- :mod:`.grading`: many submissions at once, locally or on a Dask cluster (``fosssim
  grade-all``).
"""

from fosssim.exercises.checking import (DEFAULT_TIME_LIMIT, CheckReport, ReferenceTrajectory,
                                        SceneCheck, check_exercise, describe_report,
                                        reference_trajectories, reference_trajectory)
from fosssim.exercises.library import (SHIPPED, Exercise, ExerciseError, find_exercises,
                                       read_exercise, resolve_exercise)

__all__ = ["Exercise", "ExerciseError", "find_exercises", "resolve_exercise", "read_exercise",
           "SHIPPED", "SceneCheck", "CheckReport", "ReferenceTrajectory", "check_exercise",
           "reference_trajectory", "reference_trajectories", "describe_report",
           "DEFAULT_TIME_LIMIT"]
