"""Grading a class: submissions per minute, sequential vs a local Dask cluster vs a cluster.

    python bench/bench_grading.py                     # 24 submissions of t1-explicit-euler
    python bench/bench_grading.py -n 40 --workers 2 --exercise t1-springs-symplectic

Submissions are generated from the exercise's stub and a correct module: a third right, a
third with a planted bug (a residual from step 0), a third the stub (it fails at once). Rows,
measured in this process, one after the other, on the same submissions:

- baseline: ``check_exercise`` for each submission in turn, in this process, with one
  sandbox pool (spare workers starting in the background) and the references computed once;
- local: ``grade_all`` on a Dask LocalCluster of ``--workers`` processes (its start included);
- cluster: ``grade_all`` with ``--scheduler`` on a scheduler and ``--workers`` workers started
  here as ``dask scheduler`` / ``dask worker`` processes on 127.0.0.1 (their start excluded:
  a cluster is there before grading starts).

Every row must give the same verdicts; each is printed with submissions per minute and its
ratio to the baseline. Each submission gets a sandboxed worker of its own (Python, numpy,
fosssim started): that start, not the physics, is most of the cost of a small exercise.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fosssim
from fosssim.exercises import check_exercise, reference_trajectories, resolve_exercise
from fosssim.exercises.batch import Submission, grade_all
from fosssim.sandbox import WorkerPool

RIGHT = {
    "t1-explicit-euler": ("""import numpy as np
import fosssim
from fosssim import Param


@fosssim.register_force
class SimpleGravity(fosssim.InstanceForce):
    xml_name = "simplegravity"
    order = 1
    params = (Param("fx"), Param("fy"))

    def gradient(self, x, v, p):
        return -self.system.m[0::2, None] * np.array([p["fx"], p["fy"]])


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    return x + dt * v, v + dt * system.force(x, v) / system.m
""", "x + dt * v,", "x + dt * v + dt * dt * system.force(x, v) / system.m,"),
}


def submissions(name: str, n: int) -> list[Submission]:
    ex = resolve_exercise(name)
    if name not in RIGHT:
        raise SystemExit(f"no generated submissions for {name}; choose one of {', '.join(RIGHT)}")
    right, good, bad = RIGHT[name]
    kinds = [right, right.replace(good, bad), ex.stub]
    return [Submission(f"s{k:03d}", Path(f"s{k:03d}.py"), kinds[k % 3]) for k in range(n)]


def baseline(name: str, subs: list[Submission], time_limit: float) -> tuple[float, list[bool]]:
    ex = resolve_exercise(name)
    start = time.perf_counter()
    refs = reference_trajectories(ex)
    pool = WorkerPool(spare=2)
    try:
        verdicts = [check_exercise(ex, s.source or "", pool=pool, references=refs,
                                   time_limit=time_limit).passed for s in subs]
    finally:
        pool.close()
    return time.perf_counter() - start, verdicts


def verdicts_of(rows: list, subs: list[Submission]) -> list[bool]:
    by: dict[str, bool] = {}
    for r in rows:
        by[r.student] = by.get(r.student, True) and r.passed
    return [by[s.student] for s in subs]


def start_cluster(workers: int) -> tuple[str, list[subprocess.Popen]]:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ)
    src = str(Path(fosssim.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    cwd = tempfile.mkdtemp(prefix="fosssim-bench-dask-")
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env, "cwd": cwd}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                               "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet)]
    for k in range(workers):
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                                       address, "--nthreads", "1", "--no-dashboard", "--host",
                                       "127.0.0.1", "--name", f"w{k}"], **quiet))
    import distributed
    deadline = time.monotonic() + 120
    while True:
        try:
            with distributed.Client(address, timeout="5s") as c:
                c.wait_for_workers(workers, timeout=max(1.0, deadline - time.monotonic()))
            return address, procs
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)


def stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        p.terminate()
    for p in reversed(procs):
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", type=int, default=24, help="submissions (default 24)")
    ap.add_argument("--workers", type=int, default=2, help="Dask worker processes (default 2)")
    ap.add_argument("--exercise", default="t1-explicit-euler")
    ap.add_argument("--time-limit", type=float, default=10.0)
    args = ap.parse_args()
    subs = submissions(args.exercise, args.n)
    ex = resolve_exercise(args.exercise)

    base_s, base_v = baseline(args.exercise, subs, args.time_limit)
    local = grade_all(ex, subs, workers=args.workers, time_limit=args.time_limit)
    address, procs = start_cluster(args.workers)
    try:
        remote = grade_all(ex, subs, scheduler=address, time_limit=args.time_limit)
    finally:
        stop(procs)
    for label, rows in (("local", local.rows), ("cluster", remote.rows)):
        if verdicts_of(rows, subs) != base_v:
            raise SystemExit(f"the {label} verdicts differ from the baseline's")

    print(f"{args.n} submissions of {args.exercise} ({len(ex.scenes)} scenes each), "
          f"{args.workers} Dask workers, {os.cpu_count()} cores; "
          f"{sum(base_v)} pass in every row")
    print(f"{'row':<44} {'seconds':>8} {'submissions/min':>16} {'ratio':>6}")
    base_rate = 60.0 * args.n / base_s
    for label, secs in (("baseline: one after another, one pool", base_s),
                        (f"local: LocalCluster of {args.workers} (start included)",
                         local.seconds),
                        (f"cluster: scheduler + {args.workers} workers on loopback",
                         remote.seconds)):
        rate = 60.0 * args.n / secs
        print(f"{label:<44} {secs:8.1f} {rate:16.1f} {rate / base_rate:5.2f}x")


if __name__ == "__main__":
    main()
