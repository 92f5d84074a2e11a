"""Grading a class: many submissions of one exercise, each checked in the sandbox, on Dask.

The client (``fosssim grade-all``) reads the submissions (one ``.py`` per student, the
student being the file's stem), computes the exercise's reference trajectories once, and
sends one Dask task per submission: the exercise packed as data (its scenes' text and the
references, so that a worker on another machine needs no copy of the folder), the source
and the limits. Each Dask worker process makes one sandbox :class:`WorkerPool` the first
time it grades (kept for the process's life, closed by a worker plugin's teardown or at
exit), and checks the submission there with :func:`~fosssim.exercises.check_exercise`.

Nothing is lost: the sandbox bounds every request (``time_limit``), each task has its own
wall deadline (scenes left after it fail unchecked), the client waits at most a batch
deadline, and a task that fails or never comes back (a dead worker, a lost connection)
becomes failed rows saying why. Locally (no ``scheduler``) the cluster is a Dask
``LocalCluster`` of ``workers`` single-threaded processes on 127.0.0.1: the same code path
as a real cluster, and a crash of one process takes no other submission with it.
"""

from __future__ import annotations

import atexit
import hashlib
import math
import os
import tempfile
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from distributed import WorkerPlugin

from fosssim.exercises.checking import (CheckReport, ReferenceTrajectory, SceneCheck,
                                        check_exercise, reference_trajectories)
from fosssim.exercises.library import Exercise, ExerciseError

if TYPE_CHECKING:
    from fosssim.sandbox import WorkerPool

__all__ = ["Submission", "Row", "CSV_COLUMNS", "collect_submissions", "grade_all",
           "grade_submission", "rows_of", "write_csv", "summary_lines", "task_seconds"]

CSV_COLUMNS = ("student", "scene", "pass", "max_position_residual", "max_velocity_residual",
               "accumulated_position_residual", "accumulated_velocity_residual",
               "first_failing_step", "error")

_WORKER_START_SECONDS = 60.0  # a sandbox worker's imports, on a loaded machine


@dataclass(frozen=True)
class Submission:
    """One student's module: ``source``, or ``error`` when the file cannot be read."""

    student: str
    path: Path
    source: str | None
    error: str | None = None


@dataclass
class Row:
    """One line of the results: a student's scene."""

    student: str
    scene: str
    passed: bool
    max_position_residual: float = math.nan
    max_velocity_residual: float = math.nan
    accumulated_position_residual: float = math.nan
    accumulated_velocity_residual: float = math.nan
    first_failing_step: int | None = None
    error: str | None = None

    def cells(self) -> list[str]:
        """The CSV cells, in :data:`CSV_COLUMNS` order (floats to 17 digits, nan as 'nan')."""
        def num(x: float) -> str:
            return "nan" if math.isnan(x) else repr(float(x))
        return [self.student, self.scene, "true" if self.passed else "false",
                num(self.max_position_residual), num(self.max_velocity_residual),
                num(self.accumulated_position_residual), num(self.accumulated_velocity_residual),
                "" if self.first_failing_step is None else str(self.first_failing_step),
                self.error or ""]


def collect_submissions(folder: Path) -> list[Submission]:
    """Every ``*.py`` of ``folder`` (not its subfolders), by student name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ExerciseError(f"no such submissions folder: {folder}")
    out = []
    for path in sorted(folder.glob("*.py"), key=lambda p: p.stem):
        if not path.is_file():
            continue
        try:
            out.append(Submission(path.stem, path, path.read_text(encoding="utf-8")))
        except UnicodeDecodeError as exc:
            out.append(Submission(path.stem, path, None,
                                  f"the file is not UTF-8 text (byte {exc.start})"))
        except OSError as exc:
            out.append(Submission(path.stem, path, None,
                                  f"cannot read the file: {exc.strerror or exc}"))
    if not out:
        raise ExerciseError(f"{folder}: no submissions; expected one .py file per student")
    return out


def rows_of(student: str, report: CheckReport) -> list[Row]:
    return [_row(student, s) for s in report.scenes]


def _row(student: str, s: SceneCheck) -> Row:
    return Row(student, s.scene, s.passed, s.max_position_residual, s.max_velocity_residual,
               s.accumulated_position_residual, s.accumulated_velocity_residual,
               s.first_failing_step, s.error)


def _failed_rows(student: str, scenes: Sequence[str], error: str) -> list[Row]:
    return [Row(student, name, False, error=error) for name in scenes]


# --- the exercise as data, for workers on other machines ----------------------------------


@dataclass(frozen=True)
class ExercisePack:
    """What a Dask task needs of an exercise: its name and its scenes' text, by file name."""

    name: str
    scenes: tuple[tuple[str, str], ...]

    @classmethod
    def of(cls, exercise: Exercise) -> ExercisePack:
        scenes = []
        for p in exercise.scenes:
            try:
                scenes.append((p.name, p.read_text(encoding="utf-8")))
            except (OSError, UnicodeDecodeError) as exc:
                raise ExerciseError(f"{p}: cannot read the scene: {exc}") from None
        return cls(exercise.name, tuple(scenes))

    def digest(self) -> str:
        h = hashlib.sha256(self.name.encode())
        for name, text in self.scenes:
            h.update(b"\0" + name.encode() + b"\0" + text.encode())
        return h.hexdigest()[:16]


_lock = threading.Lock()
_pools: dict[tuple[Any, ...], WorkerPool] = {}
_unpacked: dict[str, Exercise] = {}


def _unpack(pack: ExercisePack) -> Exercise:
    """The pack as an Exercise whose scenes are files in a folder of this process (once)."""
    key = pack.digest()
    with _lock:
        if key in _unpacked:
            return _unpacked[key]
        folder = Path(tempfile.mkdtemp(prefix=f"fosssim-exercise-{key}-"))
        (folder / "scenes").mkdir()
        for name, text in pack.scenes:
            (folder / "scenes" / Path(name).name).write_text(text, encoding="utf-8")
        ex = Exercise(name=pack.name, title=pack.name, theme="", order=0, folder=folder,
                      instructions="", stub="",
                      scenes=tuple(folder / "scenes" / Path(n).name for n, _ in pack.scenes),
                      reference=None)
        _unpacked[key] = ex
        return ex


def process_pool(time_limit: float) -> WorkerPool:
    """This process's sandbox pool for ``time_limit`` (made at the first call, then kept)."""
    from fosssim.sandbox import Limits, WorkerPool
    key = (float(time_limit),)
    with _lock:
        pool = _pools.get(key)
        if pool is None or pool.closed:
            pool = WorkerPool(spare=1, limits=Limits(call_seconds=time_limit))
            _pools[key] = pool
            atexit.register(pool.close)
        return pool


def close_process_pools() -> None:
    """End this process's sandbox pools and their workers."""
    with _lock:
        pools = list(_pools.values())
        _pools.clear()
    for p in pools:
        p.close()


def task_seconds(scenes: int, time_limit: float) -> float:
    """The wall time one submission may take: loading the code, then two requests a scene
    (load it, step it), each bounded by the sandbox, and a fresh worker's start after each
    scene that ended one (a limit hit)."""
    from fosssim.sandbox.pool import hard_seconds
    return _WORKER_START_SECONDS + (2 * scenes + 1) * (hard_seconds(time_limit) + 2.0) \
        + 10.0 * scenes


def grade_submission(pack: ExercisePack, student: str, source: str,
                     references: Mapping[str, ReferenceTrajectory], time_limit: float,
                     sandbox: bool = True) -> list[Row]:
    """(A Dask task.) The rows of one submission, checked in this process's sandbox pool."""
    exercise = _unpack(pack)
    deadline = time.monotonic() + task_seconds(len(pack.scenes), time_limit)
    try:
        report = check_exercise(exercise, source, pool=process_pool(time_limit) if sandbox
                                else None, sandbox=sandbox, references=references,
                                deadline=deadline, filename=f"{student}.py")
    except Exception as exc:  # noqa: BLE001 - a row, not a lost batch
        return _failed_rows(student, [n for n, _ in pack.scenes],
                            f"grading failed: {type(exc).__name__}: {exc}")
    return rows_of(student, report)


class SandboxPoolPlugin(WorkerPlugin):
    """A Dask worker plugin: the process's sandbox pools end with the Dask worker."""

    name = "fosssim-sandbox-pools"

    def setup(self, worker: Any) -> None:  # pools are made lazily, at the first task
        return None

    def teardown(self, worker: Any) -> None:
        close_process_pools()


# --- the client --------------------------------------------------------------------------


@dataclass
class GradeResult:
    """Every row, in (student, scene) order, and how long grading took."""

    rows: list[Row] = field(default_factory=list)
    seconds: float = 0.0
    where: str = ""


def grade_all(exercise: Exercise, submissions: Sequence[Submission], *,
              scheduler: str | None = None, workers: int = 2, time_limit: float = 10.0,
              progress: Callable[[int], None] | None = None,
              batch_seconds: float | None = None,
              connect_seconds: float = 20.0) -> GradeResult:
    """Grade ``submissions`` on a Dask cluster: the one at ``scheduler`` (an address such as
    tcp://host:8786), or a LocalCluster of ``workers`` processes made for the call.

    ``progress(k)`` is called with the number of submissions done. ``batch_seconds``: how
    long to wait for all of them (default: enough for each worker's share, each submission
    taking at most :func:`task_seconds`); what has not come back by then fails with that as
    its reason. ``connect_seconds``: how long to try reaching ``scheduler``.
    """
    import distributed

    start = time.perf_counter()
    scenes = [p.name for p in exercise.scenes]
    references = reference_trajectories(exercise)  # once, here: the built-ins or reference.py
    pack = ExercisePack.of(exercise)
    results: dict[str, list[Row]] = {}
    for s in submissions:
        if s.source is None:
            results[s.student] = _failed_rows(s.student, scenes, s.error or "unreadable")
    todo = [s for s in submissions if s.source is not None]
    cluster = None
    try:
        if scheduler is None:
            cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                               processes=True, host="127.0.0.1",
                                               dashboard_address=None, silence_logs=40)
            client = distributed.Client(cluster)
            where = f"a local Dask cluster of {workers} processes"
        else:
            try:
                client = distributed.Client(scheduler, timeout=f"{connect_seconds}s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ExerciseError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") \
                    from None
            where = f"the Dask cluster at {scheduler}"
        with client:
            _register_plugin(client)
            nworkers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
            # One object each (a dict would be scattered value by value, under its keys:
            # scene names, which two batches on one cluster could share).
            [refs] = client.scatter([references], broadcast=True)
            packed = client.scatter(pack, broadcast=True)
            futures = {client.submit(grade_submission, packed, s.student, s.source, refs,
                                     time_limit, key=f"fosssim-grade-{s.student}-"
                                     f"{os.urandom(6).hex()}", pure=False, retries=0): s.student
                       for s in todo}
            wait = batch_seconds if batch_seconds is not None else \
                task_seconds(len(scenes), time_limit) * math.ceil(max(len(todo), 1) / nworkers) + 30
            done = len(results)
            if progress is not None:
                progress(done)
            try:
                for fut in distributed.as_completed(list(futures), timeout=wait):
                    student = futures[fut]
                    try:
                        results[student] = fut.result()
                    except Exception as exc:  # noqa: BLE001 - a dead worker, a lost task
                        results[student] = _failed_rows(
                            student, scenes, f"grading failed on the cluster: "
                            f"{type(exc).__name__}: {exc}")
                    done += 1
                    if progress is not None:
                        progress(done)
            except (TimeoutError, distributed.TimeoutError):
                pass
            for fut, student in futures.items():
                if student not in results:
                    fut.cancel()
                    results[student] = _failed_rows(
                        student, scenes, f"time: grading did not finish within the batch's "
                        f"{wait:.0f} s")
    finally:
        if cluster is not None:
            cluster.close()
    rows = [r for s in submissions for r in results[s.student]]
    return GradeResult(rows, time.perf_counter() - start, where)


def _register_plugin(client: Any) -> None:
    client.register_plugin(SandboxPoolPlugin(), name=SandboxPoolPlugin.name)


def write_csv(rows: Sequence[Row], path: Path) -> None:
    """The rows as CSV (:data:`CSV_COLUMNS`), written to a temporary file renamed over ``path``."""
    import csv
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(CSV_COLUMNS)
            for r in rows:
                w.writerow(r.cells())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def summary_lines(rows: Sequence[Row]) -> list[str]:
    """Per student: scenes passed / total, the verdict, and the first problem."""
    students: dict[str, list[Row]] = {}
    for r in rows:
        students.setdefault(r.student, []).append(r)
    width = max([len("student"), *(len(s) for s in students)])
    lines = [f"{'student':<{width}}  passed  verdict  first problem"]
    for name, rs in students.items():
        ok = sum(r.passed for r in rs)
        first = next((r for r in rs if not r.passed), None)
        why = "" if first is None else f"{first.scene}: " + (
            first.error or f"residual over tolerance from step {first.first_failing_step}")
        if len(why) > 100:
            why = why[:97] + "..."
        lines.append(f"{name:<{width}}  {ok:>2}/{len(rs):<3}  "
                     f"{'PASS' if ok == len(rs) else 'FAIL':<7}  {why}")
    passed = sum(all(r.passed for r in rs) for rs in students.values())
    lines.append(f"{passed} of {len(students)} submissions pass")
    return lines
