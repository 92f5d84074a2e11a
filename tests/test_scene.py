"""scene.check: the column-at-a-time screens give exactly the one-by-one check's problems."""

from __future__ import annotations

import math
import random
from typing import Any

import pytest

import fosssim.forces.base as base
import fosssim.scene as scene_mod
from fosssim import Force, Param
from fosssim.catalogue import Catalogue
from fosssim.io.json import parse_scene_json, scene_from_dict
from fosssim.scene import Scene, SceneError, check


class Knobs(Force):
    """A force with every kind of parameter and rule (no built-in has an int or a bool)."""

    xml_name = "knobs"
    params = (
        Param("i", "particle"),
        Param("e", "edge", default=0),
        Param("count", "int", rule="positive"),
        Param("on", "bool", default=0),
        Param("alpha", rule="below_one", default=0.5),
        Param("k", rule="nonnegative"),
    )

    def energy(self, x: Any, v: Any) -> float:
        return 0.0

    def add_gradient(self, x: Any, v: Any, grad: Any) -> None:
        return None


class Pairs(Knobs):
    """Rules across parameters (check_instance): two different particles."""

    xml_name = "pairs"
    params = (Param("i", "particle"), Param("j", "particle"))

    @classmethod
    def check_instance(cls, params: Any, index: int, scene: Scene) -> list[Any]:
        return cls.distinct_particles(params, index, ("i", "j"))


class Worded(Knobs):
    """A class that words its own parameter checks."""

    xml_name = "worded"
    params = (Param("k"),)

    @classmethod
    def check_params(cls, params: Any, index: int, counts: Any, scene: Scene) -> list[Any]:
        return [scene_mod.Problem(cls.xml_name, index, "k", "never right")]


def catalogue() -> Catalogue:
    c = Catalogue.builtin()
    for cls in (Knobs, Pairs, Worded):
        c.add_force(cls)
    return c


# Values a parameter may be given, good and bad for one kind or another.
VALUES: list[Any] = [0, 1, 2, 3, -1, 0.0, 1.0, 2.5, 0.999, 1e300, -0.0, True, False,
                     math.inf, -math.inf, math.nan, 2**60, 2**60 + 1, 10**400, "3", None, [1]]


def random_force(rng: random.Random) -> dict[str, Any]:
    kind = rng.choice(["knobs", "knobs", "pairs", "springforce", "simplegravity", "worded"])
    names = {"knobs": ["i", "e", "count", "on", "alpha", "k"], "pairs": ["i", "j"],
             "springforce": ["edge", "k", "l0", "b"], "simplegravity": ["fx", "fy"],
             "worded": ["k"]}[kind]
    good = {"i": 1, "j": 2, "e": 0, "count": 3, "on": 1, "alpha": 0.25, "k": 2.0, "edge": 1,
            "l0": 1.0, "b": 0.0, "fx": 0.0, "fy": -9.8}
    f: dict[str, Any] = {"type": kind, **{n: good[n] for n in names}}
    if rng.random() < 0.3:  # one fault, or an unusual value that may be fine
        what = rng.random()
        name = rng.choice(names)
        if what < 0.15:
            del f[name]
        elif what < 0.25:
            f["colour"] = 1
        else:
            f[name] = rng.choice(VALUES)
    return f


def random_scene(rng: random.Random) -> dict[str, Any]:
    n = 4
    particles = [{"px": float(k), "py": 0.0, "m": 1.0} for k in range(n)]
    edges = [{"i": 0, "j": 1}, {"i": 1, "j": 2}, {"i": 2, "j": 3}]
    if rng.random() < 0.3:
        p = rng.choice(particles)
        p[rng.choice(["px", "vy", "m", "radius"])] = rng.choice([math.nan, math.inf, -1.0, 0.0])
    if rng.random() < 0.3:
        e = rng.choice(edges)
        e[rng.choice(["i", "j"])] = rng.choice([-1, 4, 2**70, 0, 1])
    if rng.random() < 0.2:
        rng.choice(edges)["radius"] = rng.choice([-0.5, math.inf])
    forces = [random_force(rng) for _ in range(rng.randint(1, 8))]
    return {"particles": particles, "edges": edges, "forces": forces}


def one_by_one(monkeypatch: pytest.MonkeyPatch, scene: Scene, known: Catalogue) -> list[Any]:
    """check() with every screen answering "maybe a problem": the loops word everything."""
    with monkeypatch.context() as m:
        m.setattr(base, "_screened", lambda *a: False)
        m.setattr(scene_mod, "_particles_fine", lambda *a: False)
        m.setattr(scene_mod, "_edges_fine", lambda *a: False)
        return check(scene, known)


def test_screened_check_finds_what_the_one_by_one_check_finds(monkeypatch: pytest.MonkeyPatch) -> None:
    known = catalogue()
    rng = random.Random(4167)
    found = 0
    for _ in range(600):
        data = random_scene(rng)
        scene = Scene.model_validate(data)  # pydantic's own faults are not check()'s
        expected = one_by_one(monkeypatch, scene, known)
        assert check(scene, known) == expected, data
        found += bool(expected)
    assert 150 < found < 550  # both kinds of scene were tried


def test_the_screens_pass_a_large_clean_scene_without_the_loops(monkeypatch: pytest.MonkeyPatch) -> None:
    n = 2000
    scene = Scene.model_validate({
        "particles": [{"px": float(k), "py": 0.0} for k in range(n)],
        "edges": [{"i": k, "j": k + 1} for k in range(n - 1)],
        "forces": [{"type": "springforce", "edge": k, "k": 1.0, "l0": 1.0, "b": 0.0}
                   for k in range(n - 1)]})

    def fail(*a: Any) -> list[Any]:
        raise AssertionError("checked one by one")

    monkeypatch.setattr(base.Force, "check_params", classmethod(fail))
    assert check(scene) == []


def test_whole_number_parameters_that_are_not_finite_are_a_clear_problem() -> None:
    base_text = ('{"particles":[{"px":0,"py":0},{"px":1,"py":0}],"edges":[{"i":0,"j":1}],'
                 '"forces":[{"type":"springforce","edge":EDGE,"k":1,"l0":1}]}')
    for value in ("Infinity", "-Infinity", "NaN", "1e400"):
        with pytest.raises(SceneError) as err:
            parse_scene_json(base_text.replace("EDGE", value))
        assert "'edge': expected a whole number" in str(err.value)


def test_a_class_that_words_its_own_checks_is_asked() -> None:
    known = catalogue()
    with pytest.raises(SceneError, match="never right"):
        scene_from_dict({"forces": [{"type": "worded", "k": 1.0}]}, catalogue=known)


def test_problems_keep_each_type_s_own_numbering() -> None:
    known = catalogue()
    scene = Scene.model_validate({
        "particles": [{"px": 0.0, "py": 0.0}, {"px": 1.0, "py": 0.0}],
        "forces": [{"type": "pairs", "i": 0, "j": 1}, {"type": "nosuch"},
                   {"type": "pairs", "i": 1, "j": 1}, {"type": "nosuch"}, {"type": "nosuch"}]})
    got = [(p.kind, p.index) for p in check(scene, known)]
    assert got == [("nosuch", 0), ("pairs", 1), ("nosuch", 1), ("nosuch", 2)]


def test_complete_forces_are_kept_and_missing_defaults_filled() -> None:
    known = catalogue()
    scene = scene_from_dict({
        "particles": [{"px": 0.0, "py": 0.0}, {"px": 1.0, "py": 0.0}],
        "forces": [{"type": "knobs", "i": 1, "e": 0, "count": 2, "on": 1, "alpha": 0.1, "k": 1.0},
                   {"type": "knobs", "i": 0, "count": 2, "k": 1.0}],
        "edges": [{"i": 0, "j": 1}]}, catalogue=known)
    assert scene.forces[0].params == {"i": 1, "e": 0, "count": 2, "on": 1, "alpha": 0.1, "k": 1.0}
    assert scene.forces[1].params == {"i": 0, "count": 2, "k": 1.0, "e": 0, "on": 0, "alpha": 0.5}


def test_ints_past_float64_s_exact_ones_are_not_whole_numbers_of_an_int_parameter() -> None:
    known = catalogue()
    for value in (2**60 + 1, 10**300, -(10**400)):
        with pytest.raises(SceneError, match="'count': expected a whole number"):
            scene_from_dict({"particles": [{"px": 0.0, "py": 0.0}], "edges": [],
                             "forces": [{"type": "knobs", "i": 0, "count": value, "k": 1.0}]},
                            catalogue=known)


def test_a_class_s_checks_get_a_copy_of_the_parameters() -> None:
    class Greedy(Pairs):
        xml_name = "greedy"

        @classmethod
        def check_instance(cls, params: Any, index: int, scene: Scene) -> list[Any]:
            params["i"] = 99  # a check that changes what it was given changes nothing
            return []

    known = catalogue()
    known.add_force(Greedy)
    scene = scene_from_dict({"particles": [{"px": 0.0, "py": 0.0}, {"px": 1.0, "py": 0.0}],
                             "forces": [{"type": "greedy", "i": 0, "j": 1}]}, catalogue=known)
    assert scene.forces[0].params == {"i": 0, "j": 1}
