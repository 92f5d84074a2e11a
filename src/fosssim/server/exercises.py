"""Exercises in the web app: the routes that list and open them, and the session's check.

``GET /api/exercises`` lists the shipped exercises and those of the ``--exercises``
folders; ``GET /api/exercises/{name}`` gives one (instructions, stub, its scenes read as
the page loads scenes); ``GET /api/exercises/{name}/reference/{scene}`` the positions of
the reference run of one of its scenes, which the page draws as a ghost over the user's.
An unknown exercise or scene is a 404 with ``{"problems": [...]}`` naming what exists.

A ``check_exercise`` message is answered by :func:`check_message`, which the session runs
in a thread of its own (a check runs every scene of the exercise in the sandbox: seconds,
during which the session's stepping and the event loop go on).

Exercise folders are read again at every listing and opening: an instructor editing one
while the server runs sees the change at the next reload, and never a stale copy.
"""

from __future__ import annotations

import logging
import re
import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import anyio
import numpy as np
from fastapi import APIRouter
from fastapi.responses import JSONResponse

from fosssim.catalogue import Catalogue
from fosssim.io import load_scene
from fosssim.scene import Scene, SceneError
from fosssim.server import protocol as P

if TYPE_CHECKING:
    from fosssim.exercises import Exercise
    from fosssim.sandbox import WorkerPool

log = logging.getLogger("fosssim.server")

__all__ = ["ExerciseShelf", "ExerciseNotFound", "exercise_routes", "check_message"]

# Reference runs computed at once (each takes a sandbox worker), and how many are kept.
REFERENCE_THREADS = 2
REFERENCES_KEPT = 32


class ExerciseNotFound(Exception):
    """A name that is no exercise (or no scene of one); the message lists what there is."""


class ExerciseShelf:
    """The exercises the app offers: the shipped ones and those of ``extra_dirs``.

    Looked up by name only: a request never names a path on the server's disk.
    Reference trajectories are kept (up to ``REFERENCES_KEPT``) by exercise, scene and
    the files' modification times, so an edited reference or scene is computed again.
    """

    def __init__(self, extra_dirs: Sequence[Path] = ()):
        self.extra_dirs = tuple(Path(d) for d in extra_dirs)
        self._references: OrderedDict[tuple[Any, ...], P.ReferenceResponse] = OrderedDict()
        self._lock = threading.Lock()

    def all(self) -> list[Exercise]:
        """Every exercise, in the course's order (``ExerciseError`` for a broken folder)."""
        from fosssim.exercises import find_exercises
        return find_exercises(self.extra_dirs)

    def get(self, name: str) -> Exercise:
        exercises = self.all()
        for ex in exercises:
            if ex.name == name:
                return ex
        raise ExerciseNotFound(f"no exercise named '{name}'; the exercises are "
                               + (", ".join(e.name for e in exercises) or "(none)"))

    def scene_path(self, exercise: Exercise, scene: str) -> Path:
        for path in exercise.scenes:
            if path.name == scene:
                return path
        raise ExerciseNotFound(f"exercise '{exercise.name}' has no scene '{scene}'; its scenes "
                               "are " + ", ".join(p.name for p in exercise.scenes))

    def reference(self, name: str, scene: str, pool: Callable[[], WorkerPool]) -> P.ReferenceResponse:
        """(Blocking.) The reference run of one scene of an exercise, as the page draws it."""
        from fosssim.exercises import reference_trajectory
        exercise = self.get(name)
        path = self.scene_path(exercise, scene)
        key = (name, scene, str(path), _mtime(path),
               _mtime(exercise.reference) if exercise.reference else None)
        with self._lock:
            if key in self._references:
                self._references.move_to_end(key)
                return self._references[key]
        xy = np.asarray(reference_trajectory(exercise, path, pool=pool()).positions,
                        dtype=np.float64)
        steps, n = xy.shape[0] - 1, xy.shape[1] if xy.ndim == 3 else 0
        answer = P.ReferenceResponse(exercise=name, scene=scene, n=n, steps=steps,
                                     positions=xy.reshape(-1).tolist())
        with self._lock:
            self._references[key] = answer
            while len(self._references) > REFERENCES_KEPT:
                self._references.popitem(last=False)
        return answer


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0


def summary(ex: Exercise) -> P.ExerciseSummary:
    return P.ExerciseSummary(name=ex.name, title=ex.title, theme=ex.theme, order=ex.order)


def exercise_scene(path: Path, catalogue: Catalogue) -> P.ExerciseScene:
    """A scene file of an exercise as the page loads it, or why the built-ins cannot read it.

    (A scene whose types only the user's code defines runs all the same: the session
    reads it in the worker; the page then needs the file's text, not this.)
    """
    try:
        scene = load_scene(path, catalogue=catalogue)
    except SceneError as exc:
        return P.ExerciseScene(name=path.name, scene=None,
                               problems=[P.Problem.of(p) for p in exc.problems])
    except OSError as exc:
        return P.ExerciseScene(name=path.name, scene=None, problems=[P.Problem(
            kind="scene", message=f"{path.name}: cannot read it: {exc.strerror or exc}")])
    if not isinstance(scene, Scene):
        return P.ExerciseScene(name=path.name, scene=None, problems=[P.Problem(
            kind="simtype", message=f"{path.name} is not a particle system; the exercise "
            "page shows particle systems")])
    return P.ExerciseScene(name=path.name, scene=scene)


def detail(ex: Exercise, catalogue: Catalogue) -> P.ExerciseResponse:
    return P.ExerciseResponse(
        name=ex.name, title=ex.title, theme=ex.theme, order=ex.order,
        instructions=ex.instructions, stub=ex.stub,
        scenes=[exercise_scene(p, catalogue) for p in ex.scenes],
        # Without a reference.py the built-ins are the reference: there is always one.
        has_reference=True)


def _exercise_error(exc: Exception) -> bool:
    """Whether ``exc`` is the exercise library's error (imported when first needed)."""
    from fosssim.exercises import ExerciseError
    return isinstance(exc, ExerciseError)


def _problems(status: int, message: str) -> JSONResponse:
    body = P.ProblemsResponse(problems=[P.Problem(kind="exercise", message=message)])
    return JSONResponse(body.model_dump(mode="json"), status_code=status)


def exercise_routes(shelf: ExerciseShelf, catalogue: Catalogue,
                    pool: Callable[[], WorkerPool]) -> APIRouter:
    """The exercise routes; every blocking read runs in a worker thread, never on the loop."""
    router = APIRouter()
    references = anyio.CapacityLimiter(REFERENCE_THREADS)

    async def answer(fn: Callable[[], Any], limiter: anyio.CapacityLimiter | None = None) -> Any:
        try:
            return await anyio.to_thread.run_sync(fn, limiter=limiter)
        except ExerciseNotFound as exc:
            return _problems(404, str(exc))
        except Exception as exc:
            if not _exercise_error(exc):
                raise
            # A folder that cannot be read: the server's files, not the request.
            return _problems(500, f"exercises: {exc}")

    @router.get("/api/exercises", response_model=P.ExercisesResponse)
    async def list_exercises() -> Any:
        return await answer(lambda: P.ExercisesResponse(
            exercises=[summary(e) for e in shelf.all()]))

    @router.get("/api/exercises/{name}", response_model=P.ExerciseResponse)
    async def get_exercise(name: str) -> Any:
        return await answer(lambda: detail(shelf.get(name), catalogue))

    @router.get("/api/exercises/{name}/reference/{scene}", response_model=P.ReferenceResponse)
    async def get_reference(name: str, scene: str) -> Any:
        return await answer(lambda: shelf.reference(name, scene, pool), references)

    return router


def check_message(shelf: ExerciseShelf | None, pool: Callable[[], WorkerPool] | None,
                  msg: P.CheckExerciseMessage) -> P.ExerciseCheckedMessage:
    """(Blocking.) The answer to ``check_exercise``: the report, or why there is none."""
    from fosssim.exercises import ExerciseError, check_exercise
    if shelf is None or pool is None:
        return P.ExerciseCheckedMessage(id=msg.id, message="this server does not check "
                                        "exercises (it runs no users' code)")
    try:
        exercise = shelf.get(msg.exercise)
        report = check_exercise(exercise, msg.source, pool=pool())
    except (ExerciseNotFound, ExerciseError) as exc:
        return P.ExerciseCheckedMessage(id=msg.id, message=str(exc))
    except Exception as exc:  # a fault of the server's, still an answer: the page waits for one
        log.error("checking exercise %s failed", msg.exercise, exc_info=exc)
        return P.ExerciseCheckedMessage(id=msg.id, message=f"the server failed to check the "
                                        f"exercise ({type(exc).__name__}: {exc})")
    data = report.as_dict()
    for scene in data["scenes"]:
        scene["error_line"] = error_line(scene.get("error"))
    return P.ExerciseCheckedMessage(id=msg.id, report=P.ExerciseReport.model_validate(data))


_LINE = re.compile(r"^line (\d+): ")


def error_line(error: str | None) -> int | None:
    """The line a code failure names (``fosssim.exercises.runners.problem_text``: 'line 14: ...')."""
    m = _LINE.match(error or "")
    return int(m.group(1)) if m else None
