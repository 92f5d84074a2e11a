"""check_derivatives: passes every built-in force, finds planted errors and says where."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest

from fosssim.catalogue import Catalogue
from fosssim.demos import DEMOS, load_demo
from fosssim.derivatives import DerivativeProblem, DerivativeReport, check_derivatives
from fosssim.forces.base import Force, Param
from fosssim.forces.drag import DragDamping
from fosssim.forces.per_instance import InstanceForce
from fosssim.forces.spring import SpringForce
from fosssim.scene import Collision, Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.sparse import Triplets
from fosssim.system import System
from helpers import random_scene

P = Mapping[str, Any]
EDGES = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 0), (0, 3)]


def catalogue_with(*classes: type[Force]) -> Catalogue:
    cat = Catalogue.builtin()
    for cls in classes:
        cat.add_force(cls)
    return cat


def filled(scene: Scene, catalogue: Catalogue | None = None) -> Scene:
    """``scene`` with every force's defaults filled in, as the readers fill them."""
    cat = catalogue or Catalogue.builtin()
    forces = []
    for f in scene.forces:
        cls = cat.force_class(f.type)
        assert cls is not None
        forces.append(ForceSpec(type=f.type, **cls.fill_defaults(f.params, scene)))
    return scene.model_copy(update={"forces": forces})


def every_builtin_force() -> list[ForceSpec]:
    """At least one instance of each built-in force type, on 6 particles."""
    return [
        *[ForceSpec(type="springforce", edge=e, k=2.0 + e, l0=0.4 + 0.2 * e, b=0.3 * (e % 2))
          for e in range(len(EDGES))],
        ForceSpec(type="simplegravity", fx=0.3, fy=-9.81),
        *[ForceSpec(type="gravitationalforce", i=i, j=j, G=0.7) for i, j in EDGES[:4]],
        ForceSpec(type="constantforce", fx=1.5, fy=-0.25),
        ForceSpec(type="dragdamping", b=0.4), ForceSpec(type="dragdamping", b=0.1),
        *[ForceSpec(type="vortexforce", i=0, j=k, kbs=0.8, kvc=3.0) for k in (1, 2)],
        ForceSpec(type="elasticbodyspringforce", i1=1, i2=4, alpha=3.0, l0=0.8),
        ForceSpec(type="elasticbodybendingforce", i1=0, i2=1, i3=2, alpha=1.5, theta0=0.3),
        ForceSpec(type="elasticbodycstforce", i1=3, i2=4, i3=5, youngsmodulus=5.0,
                  poissonratio=0.3),
    ]


def random_state(system: System, rng: np.random.Generator,
                 spread: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    X = system.x0.reshape(-1, 2)
    size = max(float(np.ptp(X, axis=0).max()), 1.0)
    x = system.x0 + spread * size * rng.normal(size=system.x0.size)
    return x, rng.normal(size=system.x0.size)


# --- every built-in force passes -----------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_every_builtin_force_passes_on_random_states(seed: int) -> None:
    rng = np.random.default_rng(seed)
    system = System(filled(random_scene(rng, 6, every_builtin_force(), EDGES)))
    x, v = rng.normal(size=12), rng.normal(size=12)
    report = check_derivatives(system, x, v)
    assert report.ok, report
    lines = {line.split(":")[0]: line for line in report.checked}
    assert set(lines) == {"springforce", "simplegravity", "gravitationalforce", "constantforce",
                          "dragdamping", "vortexforce", "elasticbodyspringforce",
                          "elasticbodybendingforce", "elasticbodycstforce"}
    assert lines["springforce"] == "springforce: 7 of 7 instances: gradient, hess_x, hess_v"
    assert lines["dragdamping"] == ("dragdamping: 2 of 2 instances: hess_v "
                                    "(no energy: gradient not checked; no hess_x)")
    assert lines["vortexforce"] == ("vortexforce: 2 instances, nothing to check (no energy: "
                                    "gradient not checked; no hess_x; no hess_v)")
    assert lines["gravitationalforce"] == ("gravitationalforce: 4 of 4 instances: gradient, "
                                           "hess_x (no hess_v)")


@pytest.mark.parametrize("name", list(DEMOS))
def test_demo_scenes_pass_at_rest_and_at_random_states(name: str) -> None:
    system = System(load_demo(name))
    # At the scene's own state: springs at rest length with no velocity have a gradient
    # of exactly zero, computed to round-off; that must not be a problem.
    assert check_derivatives(system).ok
    rng = np.random.default_rng(len(name))
    for _ in range(2):
        report = check_derivatives(system, *random_state(system, rng))
        assert report.ok, report


def test_large_positions_and_stiffnesses_pass_and_planted_errors_still_show() -> None:
    rng = np.random.default_rng(11)
    forces = [ForceSpec(type="springforce", edge=e, k=1e8 * (1 + e), l0=0.5, b=1e3)
              for e in range(len(EDGES))]
    forces.append(ForceSpec(type="gravitationalforce", i=0, j=3, G=1e6))
    scene = random_scene(rng, 6, forces, EDGES)
    shifted = scene.model_copy(update={"particles": [
        p.model_copy(update={"px": p.px + 1e6, "py": p.py - 3e5}) for p in scene.particles]})
    system = System(shifted)
    x, v = random_state(system, rng, spread=0.0)
    assert check_derivatives(system, x, v).ok
    bad = System(shifted, catalogue_with(OnePercentSpring))
    report = check_derivatives(bad, x, v)
    assert [(p.instance, p.quantity) for p in report.problems] == [(3, "hess_x")]


def test_penalty_force_is_checked_as_a_whole() -> None:
    ps = [Particle(m=1, px=0.0, py=0.0, radius=0.5), Particle(m=1, px=0.7, py=0.2, radius=0.5),
          Particle(m=1, px=0.3, py=0.8, radius=0.5)]
    scene = Scene(particles=ps, collision=Collision(type="penalty", k=100.0, thickness=0.01),
                  forces=[ForceSpec(type="simplegravity", fx=0.0, fy=-1.0)])
    report = check_derivatives(System(scene), v=np.ones(6))
    assert report.ok, report
    assert report.checked[-1] == ("penalty: as a whole (not made of the scene's instances): "
                                  "gradient (no hess_x; no hess_v)")


def test_arrays_systems_are_checked_as_a_whole_on_a_sample_of_dofs() -> None:
    rng = np.random.default_rng(2)
    n, e = 400, 1000
    edges = np.stack([np.arange(e) % n, (np.arange(e) * 7 + 1) % n], axis=1)
    x, v = rng.normal(size=2 * n), rng.normal(size=2 * n)
    cols = {"edge": np.arange(e), "k": rng.uniform(1, 2, e), "l0": rng.uniform(0.1, 1, e),
            "b": rng.uniform(0, 1, e)}
    system = System.from_arrays(x, v, np.ones(n), edges=edges, forces=[(SpringForce, cols)])
    report = check_derivatives(system, x, v, max_dofs=10)
    assert report.ok, report
    assert report.checked == ["springforce: as a whole (not made of the scene's instances), "
                              "40 of 800 degrees of freedom: gradient, hess_x, hess_v"]


# --- planted errors --------------------------------------------------------------------
class SignFlippedSpring(SpringForce):
    """The built-in spring with its gradient's sign flipped (a classic mistake)."""

    def add_gradient(self, x: np.ndarray, v: np.ndarray, grad: np.ndarray) -> None:
        g = np.zeros_like(grad)
        super().add_gradient(x, v, g)
        grad -= g


class OnePercentSpring(InstanceForce):
    """A correct spring (no damping) except for hess_x[0, 1] of the instance with k = 4."""

    xml_name = "springforce"
    params = SpringForce.params

    def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
        l = float(np.linalg.norm(x[1] - x[0]))
        return 0.5 * p["k"] * (l - p["l0"]) ** 2

    def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        d = x[1] - x[0]
        l = float(np.linalg.norm(d))
        g = p["k"] * (l - p["l0"]) * d / l + p["b"] * (d @ (v[1] - v[0])) * d / l**2
        return np.concatenate([-g, g])

    def hess_x(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        H = self.exact_hess_x(x, v, p)
        if p["k"] in (4.0, 4e8):  # instance 3 of the scenes below
            H[0, 1] *= 1.01
        return H

    @staticmethod
    def exact_hess_x(x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        d = x[1] - x[0]
        l = float(np.linalg.norm(d))
        n = d / l
        nn = np.outer(n, n)
        proj = np.eye(2) - nn
        dv = v[1] - v[0]
        B = p["k"] * (nn + (l - p["l0"]) / l * proj)
        B = B + (p["b"] / l) * (np.outer(n, dv) + (n @ dv) * np.eye(2)) @ proj
        return np.block([[B, -B], [-B, B]])

    def hess_v(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
        B = p["b"] * np.outer(n, n)
        return np.block([[B, -B], [-B, B]])


class HalfDrag(DragDamping):
    """Drag whose hess_v is half of what its gradient says."""

    def add_hess_v(self, x: np.ndarray, v: np.ndarray, H: Triplets) -> None:
        H.add(self.dofs, self.dofs, np.full(self.dofs.size, 0.5 * float(np.sum(self.b))))


def spring_scene(seed: int, b: float = 0.0) -> tuple[Scene, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    forces = [ForceSpec(type="springforce", edge=e, k=1.0 + e, l0=0.7, b=b)
              for e in range(len(EDGES))]
    scene = random_scene(rng, 6, forces, EDGES)
    return scene, rng.normal(size=12), rng.normal(size=12)


def test_finds_a_sign_error_in_a_gradient() -> None:
    scene, x, v = spring_scene(0)
    report = check_derivatives(System(scene, catalogue_with(SignFlippedSpring)), x, v,
                               max_problems=1000)
    assert not report.ok
    grads = [p for p in report.problems if p.quantity == "gradient"]
    # every instance's every entry is wrong, by a factor -1: error about 2
    assert {p.instance for p in grads} == set(range(len(EDGES)))
    for p in grads:
        assert p.got == pytest.approx(-p.expected, rel=1e-6) and p.error == pytest.approx(2, rel=1e-5)
    assert str(report).startswith("derivatives: ")


@pytest.mark.parametrize("b", [0.0, 0.6])
def test_finds_a_one_percent_error_in_one_hessian_entry_and_names_it(b: float) -> None:
    scene, x, v = spring_scene(1, b)
    system = System(scene, catalogue_with(OnePercentSpring))
    report = check_derivatives(system, x, v)
    assert not report.ok
    (p,) = report.problems  # that entry and nothing else
    i, j = EDGES[3]
    exact = OnePercentSpring.exact_hess_x(x.reshape(-1, 2)[[i, j]], v.reshape(-1, 2)[[i, j]],
                                          system.forces[0].instance_params[3])
    assert (p.force, p.instance, p.quantity, p.row, p.col) == (
        "springforce", 3, "hess_x", 2 * i, 2 * i + 1)
    assert p.got == pytest.approx(1.01 * exact[0, 1], rel=1e-12)
    assert p.expected == pytest.approx(exact[0, 1], rel=1e-6)
    assert p.error == pytest.approx(0.01 * abs(exact[0, 1]) / max(abs(exact[0, 1]), 1e-3 * np.abs(exact).max()), rel=1e-3)


def test_finds_a_wrong_hess_v() -> None:
    rng = np.random.default_rng(4)
    scene = random_scene(rng, 4, [ForceSpec(type="dragdamping", b=0.8)])
    x, v = rng.normal(size=8), rng.normal(size=8)
    report = check_derivatives(System(scene, catalogue_with(HalfDrag)), x, v)
    assert not report.ok
    assert {p.quantity for p in report.problems} == {"hess_v"}
    assert {(p.row, p.col) for p in report.problems} == {(k, k) for k in range(8)}
    for p in report.problems:
        assert (p.force, p.instance) == ("dragdamping", 0)
        assert (p.expected, p.got) == (pytest.approx(0.8), pytest.approx(0.4))


def test_problems_are_worst_first_capped_and_fit_the_protocol() -> None:
    scene, x, v = spring_scene(2)
    report = check_derivatives(System(scene, catalogue_with(SignFlippedSpring)), x, v,
                               max_problems=5)
    assert len(report.problems) == 5 < report.found
    errors = [p.error for p in report.problems]
    assert errors == sorted(errors, reverse=True)
    from fosssim.server.protocol import DerivativeProblem as Message, DerivativesMessage
    msg = DerivativesMessage(ok=report.ok, checked=report.checked,
                             problems=[Message(**p.as_dict()) for p in report.problems])
    assert msg.problems[0].quantity == report.problems[0].quantity


def test_exceptions_of_the_force_propagate() -> None:
    class Broken(InstanceForce):
        xml_name = "broken"
        params = (Param("i", kind="particle"),)

        def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
            return 1.0 / 0.0

        def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return np.zeros(2)

    scene = Scene(particles=[Particle(m=1, px=0, py=0)], forces=[ForceSpec(type="broken", i=0)])
    with pytest.raises(ZeroDivisionError):
        check_derivatives(System(scene, catalogue_with(Broken)))


def test_state_of_the_wrong_shape_is_refused() -> None:
    scene, x, v = spring_scene(0)
    with pytest.raises(ValueError, match=r"x must have shape \(12,\)"):
        check_derivatives(System(scene), x[:4], v)


# --- bounded work ----------------------------------------------------------------------
def test_twenty_thousand_springs_check_a_bounded_sample() -> None:
    n, e = 5000, 20000
    rng = np.random.default_rng(9)
    i = np.arange(e) % n
    j = (i + 1 + np.arange(e) // n * 13) % n
    ps = [Particle(m=1.0, px=float(a), py=float(b)) for a, b in rng.normal(size=(n, 2)) * 10]
    scene = Scene(particles=ps, edges=[Edge(i=int(a), j=int(b)) for a, b in zip(i, j)],
                  forces=[ForceSpec(type="springforce", edge=k, k=10.0, l0=1.0, b=0.1)
                          for k in range(e)] + [ForceSpec(type="simplegravity", fx=0, fy=-9.8)],
                  integrator=Integrator(type="implicit-euler", dt=0.01))
    system = System(scene)
    report: DerivativeReport = check_derivatives(system, v=rng.normal(size=2 * n))
    assert report.ok, report
    assert report.checked == [
        "springforce: 32 of 20000 instances, evenly spread: gradient, hess_x, hess_v",
        "simplegravity: 1 of 1 instances, 24 of 10000 degrees of freedom each: gradient "
        "(no hess_x; no hess_v)"]


def test_problem_text_names_force_instance_and_entry() -> None:
    p = DerivativeProblem("springforce", 3, "hess_x", 4, 5, expected=2.0, got=2.02, error=0.01)
    assert str(p) == ("springforce instance 3: hess_x[4, 5] = 2.02, finite difference 2 "
                      "(error 0.01)")
