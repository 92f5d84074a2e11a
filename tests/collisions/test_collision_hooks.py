"""Collision hooks: a user's per-contact pieces replace the built-ins' in that run only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fosssim.catalogue import Catalogue
from fosssim.collisions import response
from fosssim.exercises import SHIPPED
from fosssim.io import load_scene
from fosssim.simulation import Simulation
from fosssim.usercode import UserCodeError, load_user_code

SOLUTIONS = Path(__file__).parents[1] / "exercises" / "solutions"


def run(scene_path: Path, catalogue: Catalogue | None) -> tuple[np.ndarray, list]:
    sim = Simulation(load_scene(scene_path, None, catalogue), catalogue)
    xs, imps = [sim.x.copy()], []
    for _ in range(sim.num_steps):
        sim.step()
        xs.append(sim.x.copy())
        imps.append([i.key for i in sim.impulses])
    return np.array(xs), imps


@pytest.mark.parametrize("exercise, scene", [
    ("t2-simple-penalty", "01-bounce.xml"), ("t2-simple-penalty", "03-edge.xml"),
    ("t2-simple-penalty", "05-penalty-edge.xml"), ("t2-continuous-hybrid", "03-moving-edge.xml"),
    ("t2-continuous-hybrid", "04-hybrid.xml")])
def test_hooks_written_as_the_course_writes_them_run_the_builtins_trajectory(
        exercise: str, scene: str) -> None:
    code = load_user_code((SOLUTIONS / f"{exercise}.py").read_text())
    assert code.catalogue.collision_hooks  # the module's hooks are in its catalogue ...
    assert not Catalogue.builtin().collision_hooks  # ... and nowhere else
    path = SHIPPED / exercise / "scenes" / scene
    mine, my_imps = run(path, code.catalogue)
    theirs, their_imps = run(path, None)
    assert my_imps == their_imps
    assert np.max(np.abs(mine - theirs)) < 1e-12
    assert np.max(np.abs(theirs[-1] - theirs[0])) > 0.1  # something happened


def test_without_hooks_the_handlers_call_the_builtin_formulas() -> None:
    sim = Simulation(load_scene(SHIPPED / "t2-simple-penalty" / "scenes" / "01-bounce.xml"))
    shapes = sim.collisions.shapes  # type: ignore[union-attr]
    assert shapes.hooks is None and shapes.responses is response


HALFPLANE = SHIPPED / "t2-simple-penalty" / "scenes" / "01-bounce.xml"


def test_a_hook_of_the_wrong_shape_is_told_with_its_name_and_line() -> None:
    code = load_user_code("import fosssim\n\n"
                          "@fosssim.register_collision_hook('particle-halfplane-response')\n"
                          "def bounce(m1, v1, n, cor):\n"
                          "    return [1.0, 2.0, 3.0]\n")
    sim = Simulation(load_scene(HALFPLANE, None, code.catalogue), code.catalogue)
    with pytest.raises(UserCodeError, match=r"collision hook 'particle-halfplane-response' "
                       r"\(bounce\) returned an array of shape \(3,\); expected \(2,\)") as e:
        for _ in range(sim.num_steps):
            sim.step()
    assert e.value.line == 3


def test_a_nan_from_a_hook_and_an_unknown_name() -> None:
    code = load_user_code("import fosssim\n\n"
                          "@fosssim.register_collision_hook('penalty-particle-halfplane')\n"
                          "def push(x1, p, nh, r1, k, h):\n"
                          "    return [float('nan'), 0.0]\n")
    scene = SHIPPED / "t2-simple-penalty" / "scenes" / "04-penalty-floor.xml"
    sim = Simulation(load_scene(scene, None, code.catalogue), code.catalogue)
    with pytest.raises(UserCodeError, match="returned .*a NaN or infinite entry"):
        for _ in range(sim.num_steps):
            sim.step()
    with pytest.raises(ValueError, match="unknown collision hook 'bounce'; expected one of "
                       "particle-particle-response"):
        load_user_code("import fosssim\n@fosssim.register_collision_hook('bounce')\n"
                       "def f(): pass\n")


def test_a_fixed_particle_never_changes_velocity_whatever_the_hook_says() -> None:
    code = load_user_code("import numpy as np\nimport fosssim\n\n"
                          "@fosssim.register_collision_hook('particle-particle-response')\n"
                          "def push(m1, m2, v1, v2, n, cor):\n"
                          "    return -n, n\n")
    scene = SHIPPED / "t2-simple-penalty" / "scenes" / "02-billiards.xml"
    sim = Simulation(load_scene(scene, None, code.catalogue), code.catalogue)
    fixed = np.flatnonzero(sim.system.fixed)
    assert len(fixed) == 1
    hit = False
    for _ in range(sim.num_steps):
        sim.step()
        hit = hit or any(fixed[0] in (i.i1, i.i2) for i in sim.impulses)
        assert np.all(sim.v.reshape(-1, 2)[fixed] == 0.0)
    assert hit
