"""Studies over the WebSocket: study_request -> study_progress ... study_result, in a
process of the server's own; cancelling ends that process."""

from __future__ import annotations

import time
from typing import Any

import pytest

from fosssim.io.json import scene_to_dict
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.server.studying import run_study
from server.conftest import Socket


def oscillator(duration: float = 2.0, dt: float = 0.05) -> dict[str, Any]:
    """omega = 2 (k = 4, m = 1, a zero-length spring to a fixed anchor): stable dt < 1."""
    return scene_to_dict(Scene(
        duration=duration, integrator=Integrator(type="symplectic-euler", dt=dt),
        particles=[Particle(px=0, py=0, fixed=True), Particle(px=1, py=0, vy=1.0)],
        edges=[Edge(i=0, j=1)],
        forces=[ForceSpec(type="springforce", edge=0, k=4.0, l0=0.0, b=0.0)]))


def _until_result(sock: Socket, request: int) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    progress = []
    while True:
        m = sock.json()
        if m["type"] == "study_progress":
            assert m["id"] == request
            progress.append(m)
        elif m["type"] == "study_result" and m["id"] == request:
            return progress, m


def test_a_study_reports_progress_orders_and_the_stable_dt(sock: Socket) -> None:
    sock.load(oscillator(duration=200.0, dt=0.2))
    sock.send(type="study_request", id=7, integrators=["explicit-euler", "symplectic-euler"],
              levels=5, end_time=2.0, convergence=True, stability=True)
    progress, result = _until_result(sock, 7)
    assert result["status"] == "done", result
    assert progress and all(0 <= p["done"] <= 1 for p in progress)
    orders = {c["integrator"]: c["order"] for c in result["convergence"]}
    assert orders == {"explicit-euler": pytest.approx(1.0, abs=0.1),
                      "symplectic-euler": pytest.approx(1.0, abs=0.1)}
    assert len(result["convergence"][0]["points"]) == 5
    stable = {s["integrator"]: s["largest_stable_dt"] for s in result["stability"]}
    assert 0.98 <= stable["symplectic-euler"] <= 1.002  # 2 / omega
    assert "RK4" in result["reference"] and "|E(t) - E(0)|" in result["criterion"]


def test_cancel_ends_a_long_study(sock: Socket) -> None:
    sock.load(oscillator(duration=2000.0, dt=0.01))
    sock.send(type="study_request", id=3, integrators=["implicit-euler"], levels=8)
    m = sock.json()
    while m["type"] != "study_progress":  # it runs
        m = sock.json()
    start = time.monotonic()
    sock.send(type="study_cancel", id=3)
    _, result = _until_result(sock, 3)
    assert result["status"] == "cancelled"
    assert time.monotonic() - start < 5.0
    # the session goes on: a short study after it runs to its end
    sock.send(type="study_request", id=4, integrators=["symplectic-euler"], levels=2,
              end_time=0.1)
    _, result = _until_result(sock, 4)
    assert result["status"] == "done"


def test_study_problems_are_results_not_tracebacks(sock: Socket) -> None:
    sock.send(type="study_request", id=1, integrators=["explicit-euler"])
    assert sock.json() == {**sock_result(1, "failed"), "message": "no scene is loaded yet"}
    sock.load(oscillator())
    sock.send(type="study_request", id=2, integrators=["verlet"], end_time=0.5)
    _, result = _until_result(sock, 2)
    assert result["status"] == "failed" and "unknown integrator 'verlet'" in result["message"]
    sock.send(type="study_request", id=5, integrators=["explicit-euler"], levels=99)
    assert sock.json()["type"] == "error"  # refused by the schema, with where and why


def sock_result(request: int, status: str) -> dict[str, Any]:
    return {"type": "study_result", "id": request, "status": status, "message": "",
            "end_time": None, "norm": "", "reference": "", "fit_rule": "", "criterion": "",
            "convergence": [], "stability": []}


def test_run_study_refuses_user_forces() -> None:
    data = oscillator()
    data["forces"] = [{"type": "myforce"}]
    out = run_study(data, {"integrators": ["explicit-euler"]}, send=lambda item: None)
    assert out["status"] == "failed" and "built-in forces" in out["message"]
