"""Exercises in the web app: the routes, the reference run, and `check_exercise` in a session.

The exercise is tests/server/exercise_data/tiny-euler (explicit Euler on two particles with
a spring and gravity), served beside the shipped exercises; checks run in the app's real
sandbox pool.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi import FastAPI
from starlette.testclient import TestClient

from fosssim.cli import main
from fosssim.sandbox import Limits
from fosssim.server import protocol as P
from fosssim.server.app import create_app
from fosssim.server.exercises import error_line
from server.conftest import Socket

DATA = Path(__file__).parent / "exercise_data"
NAME = "tiny-euler"
SCENE = "falling.xml"

RIGHT = '''
import fosssim


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + dt * v, v + dt * F / system.m
'''

FAILING = '''
import fosssim


@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + dt * v, v + dt * F / undefined_name
'''


@pytest.fixture(scope="module")
def exercise_app(tmp_path_factory: pytest.TempPathFactory) -> FastAPI:
    ws = tmp_path_factory.mktemp("workspace")
    return create_app(ws, static_dir=ws / "no-static", limits=Limits(call_seconds=20.0),
                      spare_workers=1, exercise_dirs=[DATA])


@pytest.fixture(scope="module")
def client(exercise_app: FastAPI) -> Iterator[TestClient]:
    with TestClient(exercise_app) as c:
        yield c


def explicit_euler_run() -> np.ndarray:
    """The scene by hand: explicit Euler with the spring (k 3, l0 1) and gravity; (S+1, 2, 2)."""
    m = np.array([1.0, 2.0])
    x = np.array([[0.0, 0.0], [1.0, 0.5]])
    v = np.array([[0.5, 1.0], [0.0, 0.0]])
    dt, k, l0 = 0.05, 3.0, 1.0
    out = [x.copy()]
    for _ in range(20):
        d = x[1] - x[0]
        length = np.linalg.norm(d)
        f1 = -k * (length - l0) * d / length  # on particle 1, towards particle 0 when stretched
        F = np.array([-f1, f1]) + m[:, None] * np.array([0.0, -9.81])
        x, v = x + dt * v, v + dt * F / m[:, None]
        out.append(x.copy())
    return np.array(out)


def test_the_list_has_the_extra_folder_beside_the_shipped_ones(client: TestClient) -> None:
    r = client.get("/api/exercises")
    assert r.status_code == 200
    listed = {e["name"]: e for e in r.json()["exercises"]}
    assert listed[NAME] == {"name": NAME, "title": "Tiny explicit Euler", "theme": "Test theme",
                            "order": 1}


def test_one_exercise_gives_instructions_stub_and_loadable_scenes(client: TestClient) -> None:
    r = client.get(f"/api/exercises/{NAME}")
    assert r.status_code == 200
    body = P.ExerciseResponse.model_validate(r.json())
    assert body.instructions.startswith("# Tiny explicit Euler") and "$$" in body.instructions
    assert "register_integrator" in body.stub
    assert [s.name for s in body.scenes] == [SCENE]
    scene = body.scenes[0].scene
    assert scene is not None and body.scenes[0].problems == []
    assert len(scene.particles) == 2 and scene.integrator.type == "explicit-euler"
    # The page loads it as it loads any scene.
    with client.websocket_connect(P.WS_PATH) as ws:
        sock = Socket(ws)
        loaded, f0 = sock.load(scene.model_dump(mode="json"))
        assert loaded["n"] == 2 and loaded["num_steps"] == 20
        assert np.allclose(f0.xy, [0.0, 0.0, 1.0, 0.5])


@pytest.mark.parametrize("path, words", [
    (f"/api/exercises/nope", ["no exercise named 'nope'", NAME]),
    (f"/api/exercises/{NAME}/reference/nope.xml", ["has no scene 'nope.xml'", SCENE]),
    (f"/api/exercises/nope/reference/{SCENE}", ["no exercise named 'nope'"]),
])
def test_bad_names_are_a_404_that_says_what_exists(client: TestClient, path: str,
                                                   words: list[str]) -> None:
    r = client.get(path)
    assert r.status_code == 404
    message = r.json()["problems"][0]["message"]
    for w in words:
        assert w in message


def test_the_reference_is_the_scene_run_by_explicit_euler(client: TestClient) -> None:
    r = client.get(f"/api/exercises/{NAME}/reference/{SCENE}")
    assert r.status_code == 200
    ref = P.ReferenceResponse.model_validate(r.json())
    assert (ref.n, ref.steps) == (2, 20)
    xy = np.array(ref.positions).reshape(ref.steps + 1, ref.n, 2)
    assert np.allclose(xy, explicit_euler_run(), rtol=0, atol=1e-12)
    # Asked again, the same answer (kept, not run again).
    assert client.get(f"/api/exercises/{NAME}/reference/{SCENE}").json() == r.json()


def check(client: TestClient, source: str, exercise: str = NAME, id: int = 7) -> dict[str, Any]:
    with client.websocket_connect(P.WS_PATH) as ws:
        sock = Socket(ws)
        sock.send(type="check_exercise", id=id, exercise=exercise, source=source)
        answer = sock.json()
        assert answer["type"] == "exercise_checked" and answer["id"] == id, answer
        return answer


def test_the_stub_fails_at_the_first_step_and_says_what_differs(client: TestClient) -> None:
    stub = client.get(f"/api/exercises/{NAME}").json()["stub"]
    report = check(client, stub)["report"]
    assert report["exercise"] == NAME and report["passed"] is False
    [scene] = report["scenes"]
    assert scene["scene"] == SCENE and scene["passed"] is False and scene["error"] is None
    assert scene["first_failing_step"] == 0
    assert scene["max_velocity_residual"] > 0.1  # gravity alone: |dv| = 9.81 * 0.05 per step
    assert scene["detail"]


def test_a_right_solution_passes(client: TestClient) -> None:
    report = check(client, RIGHT)["report"]
    assert report["passed"] is True
    [scene] = report["scenes"]
    assert scene["passed"] and scene["first_failing_step"] is None and scene["steps"] == 20
    assert scene["max_position_residual"] < 1e-12


def test_code_that_fails_is_told_at_its_line(client: TestClient) -> None:
    report = check(client, FAILING)["report"]
    [scene] = report["scenes"]
    assert scene["passed"] is False
    assert "undefined_name" in scene["error"]
    line = next(k for k, text in enumerate(FAILING.splitlines(), 1) if "undefined_name" in text)
    assert scene["error_line"] == line


def test_an_unknown_exercise_is_an_answer_not_a_silence(client: TestClient) -> None:
    answer = check(client, RIGHT, exercise="nope")
    assert answer["report"] is None and "no exercise named 'nope'" in answer["message"]


def test_error_line_reads_the_line_of_a_code_problem() -> None:
    assert error_line("line 14: NameError: name 'x' is not defined (during step 3)") == 14
    assert error_line("time: the check ran past its deadline") is None
    assert error_line(None) is None


def test_serve_refuses_an_exercises_folder_that_is_not_one(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["serve", "--no-browser", "--exercises", str(tmp_path / "nope")]) == 2
    assert "--exercises" in (err := capsys.readouterr().err) and "no such folder" in err
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "stub.py").write_text("")  # an exercise folder without instructions or scenes
    assert main(["serve", "--no-browser", "--exercises", str(broken)]) == 2
    err = capsys.readouterr().err
    assert "instructions.md" in err and "Traceback" not in err


def test_a_scene_the_builtins_cannot_read_comes_with_its_problems(tmp_path: Path) -> None:
    folder = tmp_path / "own-force"
    (folder / "scenes").mkdir(parents=True)
    (folder / "instructions.md").write_text("# Own force\n")
    (folder / "stub.py").write_text("")
    (folder / "scenes" / "a.xml").write_text(
        '<scene><duration time="1"/><integrator type="my-euler" dt="0.1"/>'
        '<particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/></scene>')
    app = create_app(None, static_dir=tmp_path / "no-static", exercise_dirs=[tmp_path])
    with TestClient(app) as c:
        body = c.get("/api/exercises/own-force").json()
    [scene] = body["scenes"]
    assert scene["name"] == "a.xml" and scene["scene"] is None
    assert any("my-euler" in p["message"] for p in scene["problems"])


def test_a_server_without_users_code_says_it_checks_nothing() -> None:
    from fosssim.server.exercises import ExerciseShelf, check_message
    msg = P.CheckExerciseMessage(type="check_exercise", id=3, exercise=NAME, source=RIGHT)
    answer = check_message(ExerciseShelf([DATA]), None, msg)
    assert answer.id == 3 and answer.report is None and "runs no users' code" in answer.message


def test_a_check_that_breaks_in_the_server_is_still_answered(monkeypatch: pytest.MonkeyPatch) -> None:
    import fosssim.exercises
    from fosssim.server.exercises import ExerciseShelf, check_message

    def broken(*args: Any, **kwargs: Any) -> Any:
        raise RuntimeError("planted fault")

    monkeypatch.setattr(fosssim.exercises, "check_exercise", broken)
    msg = P.CheckExerciseMessage(type="check_exercise", id=4, exercise=NAME, source=RIGHT)
    answer = check_message(ExerciseShelf([DATA]), lambda: None, msg)  # type: ignore[arg-type,return-value]
    assert answer.id == 4 and answer.report is None
    assert "RuntimeError: planted fault" in answer.message
