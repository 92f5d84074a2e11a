"""A study (``fosssim.study``) for the web app, in a process of its own.

A study runs the scene dozens of times: seconds to minutes of pure computing. In the
server's process it would hold the interpreter's lock against every tab's stepping
and frames; so each study runs in a fresh process (``spawn``: no copy of the server's
threads and sockets), started by :class:`StudyProcess`. It runs the server's own
code only, on built-in forces and integrators (the scene is read with the built-in
catalogue; no user code, so it needs none of the sandbox's confinement), and writes
JSON lines back on a pipe: progress, at most ten a second, then the result. The
server reads JSON only (no pickles from the child). Cancelling ends the process at
once (it writes no files and holds nothing that needs cleaning up).
"""

from __future__ import annotations

import json
import math
import multiprocessing
import time
from multiprocessing.connection import Connection
from typing import Any

__all__ = ["StudyProcess", "StudyEnded", "run_study"]

_PROGRESS_EVERY = 0.1  # s between two progress messages


class StudyEnded(Exception):
    """The study's process ended without a result (killed, crashed)."""


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def run_study(scene_data: dict[str, Any], request: dict[str, Any],
              send: Any, cancel: Any = None) -> dict[str, Any]:
    """The study of ``request`` (a ``StudyRequestMessage`` as a dict) on the scene: the
    fields of a ``study_result`` (without type and id). ``send(dict)`` gets progress."""
    from fosssim.catalogue import Catalogue
    from fosssim.io.json import scene_from_dict
    from fosssim.scene import Scene, SceneError
    from fosssim.study import StudyError, convergence, stability

    catalogue = Catalogue.builtin()
    try:
        scene = scene_from_dict(scene_data, catalogue=catalogue)
    except SceneError as exc:
        return {"status": "failed", "message": "studies run the built-in forces and "
                "integrators; this scene cannot run with them: "
                + "; ".join(str(p) for p in exc.problems[:5])}
    if not isinstance(scene, Scene):
        return {"status": "failed", "message": "studies of integrators are for "
                "particle-system scenes; this scene is not one"}
    names = list(request["integrators"])
    phases = (["convergence"] if request.get("convergence", True) else []) + \
             ([f"stability:{n}" for n in names] if request.get("stability") else [])
    if not phases:
        return {"status": "failed", "message": "choose convergence, stability or both"}
    weights = {p: (0.6 if p == "convergence" and len(phases) > 1 else
                   (0.4 if p != "convergence" and "convergence" in phases else 1.0))
               / (1 if p == "convergence" else len(names)) for p in phases}
    last = [0.0]
    base = [0.0]

    def progress(phase: str) -> Any:
        def report(done: float, stage: str) -> None:
            now = time.monotonic()
            if now - last[0] >= _PROGRESS_EVERY:
                last[0] = now
                send({"kind": "progress", "done": min(1.0, base[0] + weights[phase] * done),
                      "stage": stage})
        return report

    out: dict[str, Any] = {"status": "done", "convergence": [], "stability": []}
    try:
        if "convergence" in phases:
            conv = convergence(scene, catalogue, names, levels=int(request.get("levels", 5)),
                               end_time=request.get("end_time"),
                               progress=progress("convergence"), cancel=cancel)
            base[0] += weights["convergence"]
            out.update(end_time=conv.end_time, norm=conv.norm, reference=conv.reference,
                       fit_rule=conv.fit_rule)
            out["convergence"] = [
                {"integrator": ic.integrator, "order": _finite(ic.order), "fitted": ic.fitted,
                 "points": [{"dt": p.dt, "steps": p.steps, "error": _finite(p.error),
                             "failure": p.failure} for p in ic.points]}
                for ic in conv.integrators]
        for name in names if request.get("stability") else []:
            phase = f"stability:{name}"
            try:
                st = stability(scene, catalogue, name, progress=progress(phase), cancel=cancel)
            except StudyError as exc:  # this integrator's search only: the rest stands
                out["stability"].append({"integrator": name, "largest_stable_dt": None,
                                         "smallest_unstable_dt": None,
                                         "summary": f"not searched: {exc}"})
            else:
                out["criterion"] = st.criterion
                out["stability"].append({"integrator": name,
                                         "largest_stable_dt": st.largest_stable_dt,
                                         "smallest_unstable_dt": st.smallest_unstable_dt,
                                         "summary": st.summary})
            base[0] += weights[phase]
    except (StudyError, SceneError) as exc:
        return {"status": "failed", "message": str(exc)}
    return out


def _child(conn: Connection, scene_data: dict[str, Any], request: dict[str, Any]) -> None:
    """The study process: progress and the result as JSON on ``conn``."""
    def send(item: dict[str, Any]) -> None:
        conn.send_bytes(json.dumps(item).encode())

    try:
        result = run_study(scene_data, request, send)
    except Exception as exc:  # an integrator's failure the study did not expect
        result = {"status": "failed", "message": f"the study failed: {type(exc).__name__}: {exc}"}
    send({"kind": "result", **result})
    conn.close()


class StudyProcess:
    """One study running in a spawned process; read its messages with :meth:`receive`."""

    def __init__(self, scene_data: dict[str, Any], request: dict[str, Any]):
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=False)
        self.process = ctx.Process(target=_child, args=(child, scene_data, request),
                                   name="fosssim-study", daemon=True)
        self.process.start()
        child.close()
        self.cancelled = False

    def receive(self, timeout: float) -> dict[str, Any] | None:
        """The next message (``kind``: progress or result), None if none came within
        ``timeout`` s; StudyEnded when the process is gone without one."""
        try:
            if not self._conn.poll(timeout):
                return None
            return json.loads(self._conn.recv_bytes())
        except (EOFError, OSError):
            self.process.join(timeout=5)
            raise StudyEnded(f"the study's process ended (exit code {self.process.exitcode})") from None

    def cancel(self) -> None:
        """End the process now (SIGTERM, then SIGKILL if it lingers)."""
        self.cancelled = True
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout=2)
            if self.process.is_alive():
                self.process.kill()
                self.process.join(timeout=2)
        self.close()

    def close(self) -> None:
        try:
            self._conn.close()
        except OSError:
            pass
        if not self.process.is_alive():
            self.process.join(timeout=0)
