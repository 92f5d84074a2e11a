"""InstanceForce: forces written one instance at a time give the batched forces' numbers."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest

from fosssim.catalogue import Catalogue
from fosssim.derivatives import check_derivatives
from fosssim.forces.base import Force, Param
from fosssim.forces.per_instance import ForceResultError, InstanceForce
from fosssim.forces.spring import SpringForce
from fosssim.scene import Edge, ForceSpec, Integrator, Particle, Scene
from fosssim.simulation import Simulation
from fosssim.sparse import Triplets
from fosssim.system import System
from helpers import random_scene

INTEGRATORS = ["explicit-euler", "symplectic-euler", "forward-backward-euler",
               "linearized-implicit-euler", "implicit-euler"]
P = Mapping[str, Any]


# --- forces as a student writes them (spec, "Forces") ------------------------------
class StudentSpring(InstanceForce):
    """The course's spring, one edge at a time, with damping b."""

    xml_name = "springforce"
    order = 0
    params = (Param("edge", kind="edge"), Param("k", rule="nonnegative"),
              Param("l0", rule="nonnegative"), Param("b", default=0.0, rule="nonnegative"))

    @staticmethod
    def geometry(x: np.ndarray) -> tuple[float, np.ndarray]:
        d = x[1] - x[0]
        l = float(np.sqrt(d @ d))
        return l, d / l

    def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
        l, _ = self.geometry(x)
        return 0.5 * p["k"] * (l - p["l0"]) ** 2

    def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        l, n = self.geometry(x)
        gj = p["k"] * (l - p["l0"]) * n + p["b"] * (n @ (v[1] - v[0])) * n
        return np.array([-gj, gj])  # (2, 2): rows are the particles

    def hess_x(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        l, n = self.geometry(x)
        nn = np.outer(n, n)
        P_ = np.eye(2) - nn
        dv = v[1] - v[0]
        B = p["k"] * (nn + (l - p["l0"]) / l * P_)
        B = B + (p["b"] / l) * (np.outer(n, dv) + (n @ dv) * np.eye(2)) @ P_
        return np.block([[B, -B], [-B, B]])

    def hess_v(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        _, n = self.geometry(x)
        B = p["b"] * np.outer(n, n)
        return np.block([[B, -B], [-B, B]])


class PointGravity(InstanceForce):
    """Gravity on one particle: U = -m_i g . x_i; no Hessians."""

    xml_name = "pointgravity"
    params = (Param("i", kind="particle"), Param("gx"), Param("gy"))

    def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
        m = self.system.m[2 * p["i"]]
        return float(-m * (p["gx"] * x[0, 0] + p["gy"] * x[0, 1]))

    def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        m = self.system.m[2 * p["i"]]
        return np.array([-m * p["gx"], -m * p["gy"]])  # (2k,) = (2,)


class Laplacian(InstanceForce):
    """A bending-like three-particle energy: U = k/2 |x1 - 2 x2 + x3|^2."""

    xml_name = "laplacian"
    params = (Param("i1", kind="particle"), Param("i2", kind="particle"),
              Param("i3", kind="particle"), Param("k", rule="nonnegative"))
    W = np.array([1.0, -2.0, 1.0])

    def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
        c = self.W @ x
        return 0.5 * p["k"] * float(c @ c)

    def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        return p["k"] * np.outer(self.W, self.W @ x)  # (3, 2)

    def hess_x(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
        return p["k"] * np.kron(np.outer(self.W, self.W), np.eye(2))  # (6, 6)


def catalogue_with(*classes: type[Force]) -> Catalogue:
    """The built-ins with ``classes`` added or replacing (never the process's user layer)."""
    cat = Catalogue.builtin()
    for cls in classes:
        cat.add_force(cls)
    return cat


# --- the same numbers as the batched spring ----------------------------------------
def random_springs(seed: int, n: int = 12, e: int = 30) -> tuple[Scene, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pairs: list[tuple[int, int]] = []
    while len(pairs) < e:
        i, j = (int(a) for a in rng.choice(n, 2, replace=False))
        pairs.append((i, j))
    forces = [ForceSpec(type="springforce", edge=k, k=float(rng.uniform(0.5, 50)),
                        l0=float(rng.uniform(0.1, 2)), b=float(rng.uniform(0, 3) * (k % 3 != 0)))
              for k in range(e)]
    scene = random_scene(rng, n, forces, pairs)
    return scene, rng.normal(size=2 * n), rng.normal(size=2 * n)


def dense(add: Any, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    H = Triplets()
    add(x, v, H)
    return H.to_coo(len(x)).toarray()


@pytest.mark.parametrize("seed", range(4))
def test_student_spring_equals_builtin_spring(seed: int) -> None:
    scene, x, v = random_springs(seed)
    ours = System(scene, catalogue_with(StudentSpring))
    theirs = System(scene)
    (a,), (b,) = ours.forces, theirs.forces
    assert isinstance(a, StudentSpring) and type(b) is SpringForce
    assert np.isclose(a.energy(x, v), b.energy(x, v), rtol=1e-13)
    ga, gb = np.zeros_like(x), np.zeros_like(x)
    a.add_gradient(x, v, ga)
    b.add_gradient(x, v, gb)
    np.testing.assert_allclose(ga, gb, rtol=0, atol=1e-12 * np.abs(gb).max())
    for which in ("add_hess_x", "add_hess_v"):
        Ha, Hb = dense(getattr(a, which), x, v), dense(getattr(b, which), x, v)
        assert np.abs(Hb).max() > 1.0  # not vacuous
        np.testing.assert_allclose(Ha, Hb, rtol=0, atol=1e-12 * np.abs(Hb).max())


def test_flags_follow_the_methods_written() -> None:
    assert (StudentSpring.has_energy, StudentSpring.has_hess_x, StudentSpring.has_hess_v) == (
        True, True, True)
    assert (PointGravity.has_energy, PointGravity.has_hess_x, PointGravity.has_hess_v) == (
        True, False, False)
    assert Laplacian.describe()["has_hess_v"] is False  # what the forms are told

    class Drag(InstanceForce):
        xml_name = "mydrag"
        params = (Param("i", kind="particle"), Param("b"))

        def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return p["b"] * v

        def hess_v(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return p["b"] * np.eye(2)

    assert (Drag.has_energy, Drag.has_hess_x, Drag.has_hess_v) == (False, False, True)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_simulation_with_student_spring_runs_as_builtin(integrator: str) -> None:
    scene, _, _ = random_springs(7, n=8, e=14)
    scene = scene.model_copy(update={
        "integrator": Integrator(type=integrator, dt=0.01), "duration": 0.5,
        "forces": scene.forces + [ForceSpec(type="simplegravity", fx=0.0, fy=-9.81)]})
    sims = [Simulation(scene, catalogue_with(StudentSpring)), Simulation(scene)]
    assert isinstance(sims[0].system.forces[0], StudentSpring)
    for _ in range(sims[0].num_steps):
        for sim in sims:
            sim.step()
    ours, theirs = sims
    assert np.abs(theirs.x - theirs.system.x0).max() > 1e-2  # it moved
    # to round-off (measured: 3e-15 in x, 1e-14 in v after 50 steps)
    np.testing.assert_allclose(ours.x, theirs.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours.v, theirs.v, rtol=0, atol=1e-11)


# --- one-particle and three-particle instances -------------------------------------
def test_point_gravity_on_every_particle_is_simple_gravity() -> None:
    rng = np.random.default_rng(3)
    n = 6
    base = random_scene(rng, n, [ForceSpec(type="simplegravity", fx=0.5, fy=-9.81)],
                        integrator="implicit-euler", dt=0.01)
    mine = base.model_copy(update={"forces": [
        ForceSpec(type="pointgravity", i=i, gx=0.5, gy=-9.81) for i in range(n)]})
    cat = catalogue_with(PointGravity)
    ours, theirs = System(mine, cat), System(base)
    x, v = rng.normal(size=2 * n), rng.normal(size=2 * n)
    np.testing.assert_allclose(ours.gradient(x, v), theirs.gradient(x, v), rtol=1e-14)
    assert np.isclose(ours.potential_energy(x, v), theirs.potential_energy(x, v), rtol=1e-13)
    H = Triplets()
    ours.add_hess_x(x, v, H)
    ours.add_hess_v(x, v, H)
    assert H.rows == []  # missing Hessians add nothing
    a, b = Simulation(mine, cat), Simulation(base)
    for _ in range(20):
        a.step()
        b.step()
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-12)
    assert check_derivatives(ours, x, v).ok


def laplacian_scene(seed: int) -> tuple[Scene, list[tuple[int, int, int, float]]]:
    rng = np.random.default_rng(seed)
    triples = [(0, 1, 2, 3.0), (1, 2, 3, 0.5), (2, 3, 4, 8.0), (4, 0, 2, 1.5)]
    forces = [ForceSpec(type="laplacian", i1=a, i2=b, i3=c, k=k) for a, b, c, k in triples]
    return random_scene(rng, 5, forces, integrator="implicit-euler", dt=0.01), triples


def test_three_particle_instances_scatter_onto_their_particles() -> None:
    scene, triples = laplacian_scene(0)
    system = System(scene, catalogue_with(Laplacian))
    (force,) = system.forces
    rng = np.random.default_rng(1)
    x, v = rng.normal(size=10), rng.normal(size=10)
    X = x.reshape(-1, 2)
    grad = np.zeros((5, 2))
    energy = 0.0
    H = np.zeros((10, 10))
    W = np.array([1.0, -2.0, 1.0])
    for a, b, c, k in triples:
        lap = X[a] - 2 * X[b] + X[c]
        energy += 0.5 * k * lap @ lap
        dofs = np.array([2 * a, 2 * a + 1, 2 * b, 2 * b + 1, 2 * c, 2 * c + 1])
        for w, i in zip(W, (a, b, c)):
            grad[i] += k * w * lap
        H[np.ix_(dofs, dofs)] += k * np.kron(np.outer(W, W), np.eye(2))
    assert np.isclose(force.energy(x, v), energy, rtol=1e-14)
    g = np.zeros(10)
    force.add_gradient(x, v, g)
    np.testing.assert_allclose(g, grad.ravel(), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(dense(force.add_hess_x, x, v), H, rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(force.instance_particles(3), [4, 0, 2])
    report = check_derivatives(system, x, v)
    assert report.ok, report
    assert report.checked == ["laplacian: 4 of 4 instances: gradient, hess_x (no hess_v)"]


def test_three_particle_force_runs_under_implicit_euler_and_keeps_momentum() -> None:
    scene, _ = laplacian_scene(2)
    sim = Simulation(scene, catalogue_with(Laplacian))
    p0 = sim.momentum()
    for _ in range(30):
        sim.step()
    assert np.all(np.isfinite(sim.x))
    # internal forces: the weights sum to zero, so total momentum is kept
    np.testing.assert_allclose(sim.momentum(), p0, atol=1e-9)


def test_particles_hook_allows_instances_of_different_sizes() -> None:
    class Tether(InstanceForce):
        """U = k/2 sum |x_a|^2 over particles first .. first + count - 1."""

        xml_name = "tether"
        params = (Param("first", kind="int"), Param("count", kind="int"), Param("k"))

        def particles(self, p: P, system: System) -> range:
            return range(p["first"], p["first"] + p["count"])

        def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
            return 0.5 * p["k"] * float(np.sum(x * x))

        def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return p["k"] * x

        def hess_x(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return p["k"] * np.eye(x.size)

    rng = np.random.default_rng(5)
    n = 6
    x, v = rng.normal(size=2 * n), rng.normal(size=2 * n)
    cols = {"first": np.array([0, 2, 1, 5]), "count": np.array([2, 3, 1, 1]),
            "k": np.array([1.0, 2.0, 4.0, 8.0])}
    system = System.from_arrays(x, v, np.ones(n), forces=[(Tether, cols)])
    (force,) = system.forces
    per_particle_k = np.zeros(n)
    for first, count, k in zip(cols["first"], cols["count"], cols["k"]):
        per_particle_k[first:first + count] += k
    kk = np.repeat(per_particle_k, 2)
    g = np.zeros(2 * n)
    force.add_gradient(x, v, g)
    np.testing.assert_allclose(g, kk * x, rtol=1e-14)
    np.testing.assert_allclose(dense(force.add_hess_x, x, v), np.diag(kk), rtol=1e-14)
    assert np.isclose(force.energy(x, v), 0.5 * np.sum(kk * x * x), rtol=1e-14)


def test_energy_with_parameters_is_the_instance_energy() -> None:
    scene, x, v = random_springs(1)
    (force,) = System(scene, catalogue_with(StudentSpring)).forces
    p = force.instance_params[0]
    X = x.reshape(-1, 2)[force.instance_particles(0)]
    l = np.linalg.norm(X[1] - X[0])
    assert np.isclose(force.energy(X, X, p), 0.5 * p["k"] * (l - p["l0"]) ** 2)
    assert isinstance(p["edge"], int) and isinstance(p["k"], float)
    with pytest.raises(TypeError):
        p["k"] = 1.0  # type: ignore[index]  # read-only


def test_declared_defaults_are_filled_in() -> None:
    scene = Scene(particles=[Particle(m=1, px=0, py=0), Particle(m=1, px=2, py=0)],
                  edges=[Edge(i=0, j=1)],
                  forces=[ForceSpec(type="springforce", edge=0, k=1.0, l0=1.0)])  # no b
    (force,) = System(scene, catalogue_with(StudentSpring)).forces
    assert force.instance_params[0]["b"] == 0.0


# --- clear errors ----------------------------------------------------------------------
class Faulty(InstanceForce):
    """Instance 2 (k == 3) returns what ``mode`` says; the others are fine."""

    xml_name = "faulty"
    params = (Param("i", kind="particle"), Param("j", kind="particle"), Param("k"))
    mode = ""

    def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> Any:
        if p["k"] == 3 and self.mode == "energy-array":
            return np.array([1.0, 2.0])
        return 0.5 * p["k"] * float(np.sum((x[1] - x[0]) ** 2))

    def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> Any:
        d = p["k"] * (x[1] - x[0])
        if p["k"] == 3:
            if self.mode == "gradient-shape":
                return np.zeros(3)
            if self.mode == "gradient-none":
                return None
            if self.mode == "gradient-nan":
                return np.array([-d, [np.nan, 0.0]])
        return np.array([-d, d])

    def hess_x(self, x: np.ndarray, v: np.ndarray, p: P) -> Any:
        B = p["k"] * np.eye(2)
        H = np.block([[B, -B], [-B, B]])
        if p["k"] == 3:
            if self.mode == "hess-shape":
                return H[:2]
            if self.mode == "hess-inf":
                H[1, 2] = np.inf
        return H


def faulty_system(mode: str) -> tuple[System, Force]:
    cls = type("Faulty_" + mode.replace("-", "_"), (Faulty,), {"mode": mode})
    rng = np.random.default_rng(0)
    forces = [ForceSpec(type="faulty", i=i, j=i + 1, k=float(i + 1)) for i in range(4)]
    system = System(random_scene(rng, 5, forces), catalogue_with(cls))
    return system, system.forces[0]


@pytest.mark.parametrize("mode, method, expected, got", [
    ("gradient-shape", "add_gradient", "(2, 2) or (4,)", "shape (3,)"),
    ("gradient-none", "add_gradient", "(2, 2) or (4,)", "returned None"),
    ("hess-shape", "add_hess_x", "(4, 4)", "shape (2, 4)"),
    ("energy-array", "energy", "a number", "shape (2,)"),
])
def test_wrong_shapes_name_force_instance_method_and_shapes(mode: str, method: str,
                                                            expected: str, got: str) -> None:
    system, force = faulty_system(mode)
    x, v = system.x0, system.v0
    args: tuple[Any, ...] = (x, v) if method == "energy" else (
        (x, v, np.zeros_like(x)) if method == "add_gradient" else (x, v, Triplets()))
    with pytest.raises(ForceResultError) as info:
        getattr(force, method)(*args)
    e = info.value
    assert isinstance(e, ValueError)
    assert (e.force, e.instance) == ("faulty", 2)
    assert e.method == {"add_gradient": "gradient", "add_hess_x": "hess_x"}.get(method, method)
    text = str(e)
    assert text.startswith(f"faulty instance 2: {e.method}(x, v, p) returned ")
    assert expected in text and got in text, text


@pytest.mark.parametrize("mode, method, where", [
    ("gradient-nan", "add_gradient", "nan at entry 2 (particle 1, x)"),
    ("hess-inf", "add_hess_x", "inf at row 1, column 2"),
])
def test_non_finite_results_are_errors(mode: str, method: str, where: str) -> None:
    system, force = faulty_system(mode)
    x, v = system.x0, system.v0
    target: Any = np.zeros_like(x) if method == "add_gradient" else Triplets()
    with pytest.raises(ForceResultError) as info:
        getattr(force, method)(x, v, target)
    assert info.value.instance == 2
    assert where in str(info.value) and "finite" in str(info.value), str(info.value)


def test_a_result_error_in_a_derivative_check_names_the_scene_instance() -> None:
    system, _ = faulty_system("hess-inf")
    with pytest.raises(ForceResultError) as info:
        check_derivatives(system)
    assert info.value.instance == 2  # not 0, the single-instance copy's own number


def test_particles_out_of_range_is_an_error() -> None:
    class Far(InstanceForce):
        xml_name = "far"
        params = (Param("k"),)

        def particles(self, p: P, system: System) -> list[int]:
            return [0, system.n]

        def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
            return np.zeros_like(x)

    with pytest.raises(ForceResultError, match=r"far instance 0: particles\(p, system\) "
                                               r"returned particle 3; expected particle "
                                               r"indices in 0\.\.2"):
        System.from_arrays(np.zeros(6), np.zeros(6), np.ones(3), forces=[(Far, {"k": [1.0]})])


def test_class_definition_mistakes_are_told_at_once() -> None:
    with pytest.raises(TypeError, match="must define gradient"):
        class NoGradient(InstanceForce):  # noqa: F841
            xml_name = "nograd"

            def energy(self, x: np.ndarray, v: np.ndarray, p: P) -> float:
                return 0.0

    with pytest.raises(TypeError, match=r"must take \(self, x, v, p\)"):
        class TwoArgs(InstanceForce):  # noqa: F841
            xml_name = "twoargs"

            def gradient(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
                return x

    with pytest.raises(TypeError, match="sets has_hess_x = True but does not define hess_x"):
        class Claims(InstanceForce):  # noqa: F841
            xml_name = "claims"
            has_hess_x = True

            def gradient(self, x: np.ndarray, v: np.ndarray, p: P) -> np.ndarray:
                return x


def test_the_course_decorator_registers_an_instance_force() -> None:
    import fosssim

    cat = Catalogue.builtin()
    with cat.collecting():
        @fosssim.register_force
        class Registered(StudentSpring):
            xml_name = "registeredspring"

    assert cat.force_class("registeredspring") is Registered
    assert Registered.has_hess_v  # inherited methods count
