"""check_exercise on every shipped exercise: the reference passes, the stub fails with a clear
message, a correct solution passes, and planted bugs fail on the scenes that expose them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fosssim.exercises import (ReferenceTrajectory, check_exercise, find_exercises,
                               reference_trajectories, reference_trajectory, resolve_exercise)
from fosssim.exercises.checking import grade_steps
from fosssim.exercises.runners import Step
from fosssim.impulse import PH, PP, Impulse
from fosssim.sandbox import WorkerPool

HERE = Path(__file__).parent
SOLUTIONS = HERE / "solutions"
DATA = HERE / "data"
NAMES = [e.name for e in find_exercises()]


@pytest.fixture(scope="module")
def pool():
    p = WorkerPool(spare=2)
    yield p
    p.close()


_REFERENCES: dict[str, dict[str, ReferenceTrajectory]] = {}


def references(name: str) -> dict[str, ReferenceTrajectory]:
    """The built-in reference of each scene of exercise ``name``, computed once here."""
    if name not in _REFERENCES:
        _REFERENCES[name] = reference_trajectories(resolve_exercise(name), sandbox=False)
    return _REFERENCES[name]


def solution(name: str) -> str:
    return (SOLUTIONS / f"{name}.py").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", NAMES)
def test_the_reference_passes_and_a_filled_in_stub_passes(name: str, pool: WorkerPool) -> None:
    ex = resolve_exercise(name)
    refs = references(name)
    # No replacement: the built-ins against themselves (its own check), exactly.
    builtin = check_exercise(ex, "", sandbox=False, references=refs)
    assert builtin.passed, builtin.as_dict()
    assert all(s.max_position_residual == 0.0 and s.max_velocity_residual == 0.0
               for s in builtin.scenes)
    mine = check_exercise(ex, solution(name), pool=pool, references=refs)
    assert mine.passed, mine.as_dict()
    assert [s.scene for s in mine.scenes] == [p.name for p in ex.scenes]
    for s in mine.scenes:
        assert s.steps == refs[s.scene].steps > 0
        assert s.error is None and s.first_failing_step is None and s.detail == ""
        assert s.max_position_residual < 1e-13 and s.max_velocity_residual < 1e-11


@pytest.mark.parametrize("name", NAMES)
def test_the_stub_fails_every_scene_saying_what_to_fill_in(name: str, pool: WorkerPool) -> None:
    ex = resolve_exercise(name)
    report = check_exercise(ex, ex.stub, pool=pool, references=references(name))
    assert not report.passed
    for s in report.scenes:
        assert not s.passed
        assert s.error is not None and "NotImplementedError: fill in" in s.error \
            or "NotImplementedError: paste your" in s.error, s.error
        assert s.error.startswith("line "), s.error
        line = int(s.error.split(":")[0].split()[1])
        assert "raise NotImplementedError" in ex.stub.splitlines()[line - 1]


# (exercise, what the bug is, text of the correct solution, the bug's text, failing scenes)
BUGS = [
    ("t1-explicit-euler", "symplectic instead of explicit",
     "return x + dt * v, v + dt * F / system.m",
     "vn = v + dt * F / system.m\n    return x + dt * vn, vn", {"02-projectiles", "03-fixed"}),
    ("t1-explicit-euler", "gravity not scaled by mass", "return -m[:, None] * np.array(",
     "return -np.ones_like(m)[:, None] * np.array(", {"02-projectiles", "03-fixed"}),
    ("t1-explicit-euler", "gravity's sign", "return -m[:, None]", "return m[:, None]",
     {"02-projectiles", "03-fixed"}),
    ("t1-explicit-euler", "fixed particles stopped", "return x + dt * v, v + dt * F / system.m",
     "vn = v + dt * F / system.m\n    vn[system.fixed_dofs] = 0.0\n    return x + dt * v, vn",
     {"03-fixed"}),
    ("t1-springs-symplectic", "spring's sign",
     "* n\n        return np.array([-g, g])", "* n\n        return np.array([g, -g])",
     {"01-spring", "02-damped-chain"}),
    ("t1-springs-symplectic", "no damper", "p[\"b\"] * np.dot(n, v[1] - v[0]) * n", "0 * n",
     {"02-damped-chain"}),
    ("t1-springs-symplectic", "drag scaled by mass", "return p[\"b\"] * v",
     "return p[\"b\"] * v * self.system.m.reshape(-1, 2)", {"03-drag"}),
    ("t1-springs-symplectic", "gravitation over l instead of l^2", "/ l**2 * (d / l)",
     "/ l * (d / l)", {"04-orbit"}),
    ("t1-springs-symplectic", "explicit instead of symplectic", "return x + dt * v_new, v_new",
     "return x + dt * v, v_new", {"01-spring", "02-damped-chain", "03-drag", "04-orbit"}),
    ("t1-implicit-euler", "the damper's term of hess_x missing", "        B = B + p[\"b\"] / l *",
     "        B = B + 0 * p[\"b\"] / l *", {"02-damped"}),
    ("t1-implicit-euler", "hess_v missing", "B = p[\"b\"] * np.outer(n, n)",
     "B = 0 * np.outer(n, n)", {"02-damped"}),
    ("t1-implicit-euler", "hess_x without its (l - l0)/l term", "(l - p[\"l0\"]) / l * P)",
     "0 * P)", {"01-stiff-spring", "02-damped"}),
    ("t1-implicit-euler", "a single Newton iteration",
     "        if np.linalg.norm(delta) < 1e-9:\n            break\n", "        break\n",
     {"03-newton", "04-fixed"}),
    ("t1-implicit-euler", "fixed rows not the identity", "    A[f, f] = 1.0\n", "",
     {"01-stiff-spring", "02-damped", "03-newton", "04-fixed"}),
    ("t2-simple-penalty", "a wrong COR", "return -(1 + cor) * np.dot(v1, n) * n",
     "return -(1 + 0.5 * cor) * np.dot(v1, n) * n", {"01-bounce"}),
    ("t2-simple-penalty", "masses left out of the particle-particle impulse",
     "num / (1 + m1 / m2) * n,", "num / 2 * n,", {"01-bounce", "02-billiards", "03-edge"}),
    ("t2-simple-penalty", "an edge's ends swapped",
     "return num / d1 * n, -b * num / d2 * n, -alpha * num / d3 * n",
     "return num / d1 * n, -alpha * num / d2 * n, -b * num / d3 * n", {"03-edge"}),
    ("t2-simple-penalty", "the penalty's thickness left out", "g = k * (l - r1 - r2 - h) * n / l",
     "g = k * (l - r1 - r2) * n / l", {"04-penalty-floor"}),
    ("t2-simple-penalty", "the penalty shared equally by an edge's ends",
     "return [-g, (1 - alpha) * g, alpha * g]", "return [-g, 0.5 * g, 0.5 * g]",
     {"05-penalty-edge"}),
    ("t2-simple-penalty", "a halfplane's normal taken as unit",
     "n = np.dot(p - x1, nh) / np.dot(nh, nh) * nh", "n = np.dot(p - x1, nh) * nh",
     {"04-penalty-floor"}),
    ("t2-continuous-hybrid", "approach's sign", "[-u @ u, -(u @ d)]", "[u @ u, u @ d]",
     {"02-particles", "03-moving-edge", "04-hybrid"}),
    ("t2-continuous-hybrid", "a halfplane's normal taken as unit", "r * r * (nh @ nh) - s * s",
     "r * r - s * s", {"01-fast-walls", "04-hybrid"}),
    ("t2-continuous-hybrid", "no approach test against edges",
     "return [overlap, A, inside, vdot(rel, normal)]", "return [overlap, A, inside]",
     {"03-moving-edge"}),
    ("t4-elastic-bodies", "hess_x without its (l - l0)/l term",
     "(l - p[\"l0\"]) / l * (np.eye(2) - nn))", "0 * nn)", {"01-springs-linearized"}),
    ("t4-elastic-bodies", "the angle's sign",
     "np.arctan2(e1[0] * e2[1] - e1[1] * e2[0], e1 @ e2)",
     "np.arctan2(e1[1] * e2[0] - e1[0] * e2[1], e1 @ e2)", {"02-bending"}),
    ("t4-elastic-bodies", "wrong rest lengths", "x0 = self.system.x0.reshape(-1, 2)",
     "x0 = self.system.x0.reshape(-1, 2) * 1.1", {"02-bending"}),
    ("t4-elastic-bodies", "the shear term halved", "wxy = k * 4 * (1 - nu) * exy",
     "wxy = k * 2 * (1 - nu) * exy", {"03-cst"}),
    ("t4-elastic-bodies", "the rest shape taken from the scene's positions",
     "xb = np.array([[p[\"xb1x\"], p[\"xb1y\"]], [p[\"xb2x\"], p[\"xb2y\"]], [p[\"xb3x\"], p[\"xb3y\"]]])",
     "xb = self.system.x0.reshape(-1, 2)[[p[\"i1\"], p[\"i2\"], p[\"i3\"]]]", {"03-cst"}),
]


@pytest.mark.parametrize("name, what, good, bad, failing", BUGS,
                         ids=[f"{b[0]}: {b[1]}" for b in BUGS])
def test_a_planted_bug_fails_on_the_scene_that_exposes_it(name: str, what: str, good: str,
                                                          bad: str, failing: set[str]) -> None:
    source = solution(name)
    assert source.count(good) == 1, f"the solution of {name} no longer has {good!r}"
    # In this process (trusted code): the same check as in the sandbox, faster.
    report = check_exercise(resolve_exercise(name), source.replace(good, bad), sandbox=False,
                            references=references(name))
    failed = {s.scene.rsplit(".", 1)[0] for s in report.scenes if not s.passed}
    assert failed == failing, [(s.scene, s.detail, s.error) for s in report.scenes]
    for s in report.scenes:
        if not s.passed:
            assert s.first_failing_step is not None
            assert s.error or ("differs by" in s.detail or "impulse" in s.detail), s.detail


def test_the_sandbox_and_this_process_give_the_same_report(pool: WorkerPool) -> None:
    name, _, good, bad, _ = BUGS[5]  # no damper
    ex = resolve_exercise(name)
    code = solution(name).replace(good, bad)
    assert check_exercise(ex, code, pool=pool, references=references(name)).as_dict() == \
        check_exercise(ex, code, sandbox=False).as_dict()


TINY = DATA / "tiny-euler"
EULER = """import fosssim

@fosssim.register_integrator("explicit-euler")
def explicit_euler(system, x, v, dt):
    F = system.force(x, v)
    return x + dt * v, v + dt * F / system.m
"""


def test_failures_of_the_code_are_failed_scenes_at_their_lines(pool: WorkerPool) -> None:
    ex = resolve_exercise(str(TINY))
    assert check_exercise(ex, EULER, pool=pool).passed
    syntax = check_exercise(ex, "def broken(:\n", pool=pool)
    assert [s.error for s in syntax.scenes] == \
        ["line 1: SyntaxError: invalid syntax (during loading the code)"] * 2
    late = EULER.replace("    F = system.force(x, v)\n",
                         "    F = system.force(x, v)\n    if x[0] > 0.05:\n        1 / 0\n")
    report = check_exercise(ex, late, pool=pool)
    a = report.scenes[0]  # a-drift: x[0] = 0.01 k, so step 6 (from x = 0.06) divides by zero
    assert not a.passed and a.first_failing_step == 6 and a.steps == 6
    assert a.error == "line 7: ZeroDivisionError: division by zero (during step 7)"
    assert a.max_position_residual == 0.0  # the six steps before it were right
    nan = check_exercise(ex, EULER.replace("v + dt * F / system.m", "v * float('nan')"),
                         pool=pool)
    assert "returned v_new in which 2 entries are NaN" in nan.scenes[0].error
    data = json.loads(json.dumps(nan.as_dict(), allow_nan=False))
    assert data["passed"] is False and len(data["scenes"]) == 2


def test_an_endless_loop_and_a_crash_are_limits_not_hangs(pool: WorkerPool) -> None:
    ex = resolve_exercise(str(TINY))
    looping = EULER.replace("    F = system.force(x, v)\n",
                            "    F = system.force(x, v)\n    while True:\n        pass\n")
    report = check_exercise(ex, looping, time_limit=1.0)
    for s in report.scenes:
        assert not s.passed and s.error.startswith("line "), s.error
        assert "time: the code ran for more than 1 s" in s.error
    crash = check_exercise(ex, "import os\n" + EULER.replace(
        "    F = system.force(x, v)\n", "    os._exit(3)\n"), pool=pool)
    assert all("crash: the worker ended with exit status 3" in s.error for s in crash.scenes)


def test_an_instructors_reference_py_is_the_reference(pool: WorkerPool) -> None:
    ex = resolve_exercise(str(DATA / "quadratic-drag"))
    assert ex.reference is not None
    assert check_exercise(ex, ex.reference.read_text(), pool=pool).passed
    nothing = check_exercise(ex, "", pool=pool)  # the built-ins know no quadratic drag
    assert not nothing.passed and nothing.scenes[0].first_failing_step == 0
    assert "velocity of particle" in nothing.scenes[0].detail or \
        "position of particle" in nothing.scenes[0].detail
    # The reference itself: a drag F = -c |v| v slows both particles down.
    ref = reference_trajectory(ex, ex.scenes[0], pool=pool)
    speed = np.linalg.norm(ref.velocities, axis=2)
    assert ref.positions.shape == (51, 2, 2) and ref.t[-1] == pytest.approx(0.5)
    assert np.all(np.diff(speed, axis=0) < 0)


def _ref(n: int, steps: int) -> ReferenceTrajectory:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(steps + 1, n, 2))
    v = rng.normal(size=(steps + 1, n, 2))
    return ReferenceTrajectory("s.xml", x, v, 0.01 * np.arange(steps + 1), None)


def test_grading_counts_residuals_and_names_the_first_difference() -> None:
    ref = _ref(3, 5)
    steps = [Step(ref.x[k + 1].copy(), ref.v[k + 1].copy()) for k in range(5)]
    steps[3].v[2 * 1 + 1] += 3e-9  # step 3, particle 1, velocity y
    steps[4].x[0] += 5e-11  # under the maximum's tolerance
    t = grade_steps(ref, steps)
    assert t.steps == 5 and t.first == 3
    assert t.max_v == pytest.approx(3e-9) and t.acc_v == pytest.approx(3e-9)
    assert t.max_x == pytest.approx(5e-11) and t.acc_x == pytest.approx(5e-11)
    assert t.detail.startswith("step 3 (frame 3 to 4): velocity of particle 1 differs by 3e-09 "
                               "(tolerance 1e-10)")
    # many residuals each under the maximum add up past the accumulated tolerance
    big = _ref(20_000, 1)
    t = grade_steps(big, [Step(big.x[1] + 9e-11 / math.sqrt(2), big.v[1].copy())])
    assert t.first == 0 and "accumulated position residual reached 1.8e-06" in t.detail


def test_impulses_are_compared_by_kind_and_bodies_and_normals() -> None:
    ref = _ref(2, 1)
    ref.impulses = [[], [Impulse(PP, 0, 1, (1.0, 0.0)), Impulse(PH, 1, 0, (0.0, 1.0))]]
    same = Step(ref.x[1], ref.v[1], [Impulse(PH, 1, 0, (0.0, 1.0)), Impulse(PP, 0, 1, (1.0, 0.0))])
    assert grade_steps(ref, [same]).first is None
    missing = Step(ref.x[1], ref.v[1], [Impulse(PP, 0, 1, (1.0, 0.0))])
    t = grade_steps(ref, [missing])
    assert t.first == 0 and "the particle-halfplane impulse of particle 1 with halfplane 0 " \
        "is missing" in t.detail
    ref.continuous = True
    tilted = Step(ref.x[1], ref.v[1], [Impulse(PP, 0, 1, (1.0, 1e-6)),
                                       Impulse(PH, 1, 0, (0.0, 1.0))])
    assert "the normal of the particle-particle impulse of particle 0 with particle 1 differs" \
        in grade_steps(ref, [tilted]).detail


def test_json_scenes_check_like_xml_ones(tmp_path: Path, pool: WorkerPool) -> None:
    import shutil

    from fosssim.io import load_scene, save_scene
    folder = Path(shutil.copytree(TINY, tmp_path / "tiny-json"))
    for xml in list((folder / "scenes").glob("*.xml")):
        save_scene(load_scene(xml), xml.with_suffix(".json"))
        xml.unlink()
    ex = resolve_exercise(str(folder))
    assert [p.suffix for p in ex.scenes] == [".json", ".json"]
    sign = EULER.replace("v + dt * F", "v - dt * F")
    for sandbox in (True, False):
        assert check_exercise(ex, EULER, pool=pool, sandbox=sandbox).passed
        report = check_exercise(ex, sign, pool=pool, sandbox=sandbox)
        assert [s.passed for s in report.scenes] == [True, False]
