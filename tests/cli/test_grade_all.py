"""fosssim grade-all: 30 generated submissions (right, wrong, an endless loop, a syntax error,
a crash) graded into the expected CSV, on a local Dask cluster and on a Dask cluster of a
scheduler and two workers started here on loopback."""

from __future__ import annotations

import csv
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fosssim
from fosssim.cli import main
from fosssim.exercises import ExerciseError, resolve_exercise
from fosssim.exercises.batch import CSV_COLUMNS, collect_submissions, grade_all

TINY = Path(__file__).parents[1] / "exercises" / "data" / "tiny-euler"

RIGHT = """import fosssim

@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + {dx}, v + dt * F / system.m
"""
# symplectic instead of explicit: right without forces (a-drift), wrong with gravity (b-fall)
SYMPLECTIC = """import fosssim

@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    v_new = v + dt * system.force(x, v) / system.m
    return x + dt * v_new, v_new
"""
SIGN = RIGHT.format(dx="dt * v").replace("v + dt * F", "v - {k} * dt * F")
STUB = (TINY / "stub.py").read_text()
LOOP = RIGHT.format(dx="dt * v").replace("    F = system.force", "    while True:\n        pass\n    F = system.force")
SYNTAX = "import fosssim\n\ndef explicit_euler(system, x, v, dt)\n    return x, v\n"
CRASH = "import os\n" + RIGHT.format(dx="dt * v").replace("    F = system.force", "    os._exit(7)\n    F = system.force")


def submissions(folder: Path) -> dict[str, tuple[str, str]]:
    """30 submissions, by student: what each should get for (a-drift, b-fall)."""
    folder.mkdir()
    made: dict[str, tuple[str, str]] = {}

    def put(name: str, code: str, a: str, b: str) -> None:
        (folder / f"{name}.py").write_text(code)
        made[name] = (a, b)

    for k in range(12):
        put(f"right{k:02d}", RIGHT.format(dx=["dt * v", "v * dt", "dt * v + 0.0"][k % 3]),
            "pass", "pass")
    for k in range(6):
        put(f"symplectic{k}", SYMPLECTIC, "pass", "residual")
    for k in range(5):
        put(f"sign{k}", SIGN.format(k=k + 1), "pass", "residual")
    for k in range(4):
        put(f"stub{k}", STUB, "NotImplementedError: fill in explicit_euler",
            "NotImplementedError: fill in explicit_euler")
    put("loops", LOOP, "time: the code ran for more than 1.5 s", "time: the code ran for more")
    put("syntax", SYNTAX, "line 3: SyntaxError", "line 3: SyntaxError")
    put("crashes", CRASH, "crash: the worker ended with exit status 7", "crash: the worker ended")
    assert len(made) == 30
    return made


def check_csv(path: Path, expected: dict[str, tuple[str, str]]) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_COLUMNS
    body = rows[1:]
    assert [(r[0], r[1]) for r in body] == [(s, scene) for s in sorted(expected)
                                            for scene in ("a-drift.xml", "b-fall.xml")]
    for student, scene, ok, mx, mv, ax, av, first, error in body:
        want = expected[student][0 if scene == "a-drift.xml" else 1]
        if want == "pass":
            assert ok == "true" and error == "" and first == "", (student, scene, error)
            assert float(mx) < 1e-10 and float(mv) < 1e-10
        elif want == "residual":
            assert ok == "false" and error == "" and first == "0", (student, scene)
            # off at once: by dt g (a velocity) or dt^2 g (a position)
            assert max(float(mx), float(mv)) > 5e-4
        else:
            assert ok == "false" and want in error, (student, scene, error)
    return body


@pytest.mark.slow
def test_grade_all_locally(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    expected = submissions(tmp_path / "subs")
    out = tmp_path / "results.csv"
    assert main(["grade-all", str(TINY), str(tmp_path / "subs"), "-o", str(out),
                 "--workers", "2", "--time-limit", "1.5"]) == 0
    check_csv(out, expected)
    text = capsys.readouterr().out
    assert "12 of 30 submissions pass" in text
    assert "a local Dask cluster of 2 processes" in text
    lines = {line.split()[0]: line for line in text.splitlines()[1:31]}
    assert lines["right00"].split()[1:3] == ["2/2", "PASS"]
    assert lines["sign0"].split()[1:3] == ["1/2", "FAIL"]
    assert "b-fall.xml: residual over tolerance from step 0" in lines["sign0"]
    assert lines["loops"].split()[1:3] == ["0/2", "FAIL"]
    test_grade_all_locally.csv = out.read_text()  # type: ignore[attr-defined]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def dask_cluster(tmp_path: Path):
    """A scheduler and two single-threaded workers, as subprocesses on 127.0.0.1."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ)
    src = str(Path(fosssim.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    worker = [sys.executable, "-m", "distributed.cli.dask_worker"]
    procs = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                      "--no-dashboard"], env=env, cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for k in range(2):
            procs.append(subprocess.Popen(
                worker + [address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                          "--host", "127.0.0.1", "--name", f"w{k}"],
                env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        import distributed
        deadline = time.monotonic() + 120
        while True:
            try:
                with distributed.Client(address, timeout="5s") as c:
                    c.wait_for_workers(2, timeout=max(1.0, deadline - time.monotonic()))
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.mark.slow
def test_grade_all_on_a_dask_cluster(tmp_path: Path, dask_cluster: str,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    expected = submissions(tmp_path / "subs")
    out = tmp_path / "results.csv"
    assert main(["grade-all", str(TINY), str(tmp_path / "subs"), "-o", str(out),
                 "--scheduler", dask_cluster, "--time-limit", "1.5"]) == 0
    check_csv(out, expected)
    text = capsys.readouterr().out
    assert "12 of 30 submissions pass" in text and f"the Dask cluster at {dask_cluster}" in text
    local = getattr(test_grade_all_locally, "csv", None)
    if local is not None:  # the same results wherever they were computed
        assert out.read_text() == local


@pytest.mark.parametrize("argv, message", [
    (["grade-all", "nope", "subs", "-o", "r.csv"], "unknown exercise 'nope'"),
    (["grade-all", str(TINY), "nowhere", "-o", "r.csv"], "no such submissions folder: nowhere"),
    (["grade-all", str(TINY), ".", "-o", "no/such/dir/r.csv"], "the folder no/such/dir does not exist"),
    (["grade-all", str(TINY), ".", "-o", "r.csv", "--workers", "0"], "--workers must be at least 1"),
])
def test_usage_errors_exit_2(argv: list[str], message: str, tmp_path: Path,
                             monkeypatch: pytest.MonkeyPatch,
                             capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_an_empty_folder_and_an_unreachable_scheduler(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "subs").mkdir()
    assert main(["grade-all", str(TINY), str(tmp_path / "subs"), "-o",
                 str(tmp_path / "r.csv")]) == 2
    assert "no submissions; expected one .py file per student" in capsys.readouterr().err
    (tmp_path / "subs" / "a.py").write_text("")
    nobody = f"tcp://127.0.0.1:{_free_port()}"
    with pytest.raises(ExerciseError, match=f"cannot reach the Dask scheduler at {nobody}"):
        grade_all(resolve_exercise(str(TINY)), collect_submissions(tmp_path / "subs"),
                  scheduler=nobody, connect_seconds=2.0)
