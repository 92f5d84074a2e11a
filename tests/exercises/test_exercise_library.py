"""Exercise folders: the shipped ones, instructors' folders, and the errors of broken ones."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from fosssim.exercises import ExerciseError, find_exercises, resolve_exercise
from fosssim.exercises.library import SHIPPED

DATA = Path(__file__).parent / "data"

SHIPPED_NAMES = ["t1-explicit-euler", "t1-springs-symplectic", "t1-implicit-euler",
                 "t2-simple-penalty", "t2-continuous-hybrid", "t4-elastic-bodies"]


def test_the_shipped_exercises_in_order() -> None:
    exercises = find_exercises()
    assert [e.name for e in exercises] == SHIPPED_NAMES
    assert [e.theme for e in exercises] == ["Theme 1"] * 3 + ["Theme 2"] * 2 + ["Theme 4"]
    for e in exercises:
        assert e.folder == SHIPPED / e.name
        assert e.title and not e.title.startswith("#")
        assert "$" in e.instructions  # the equations are written as maths
        assert e.stub.strip() and "NotImplementedError" in e.stub
        assert len(e.scenes) >= 3 and all(p.suffix == ".xml" for p in e.scenes)
        assert list(e.scenes) == sorted(e.scenes, key=lambda p: p.name)
        assert e.reference is None  # the built-ins are the reference
    assert exercises[0].title == "Explicit Euler with gravity"


def test_extra_folders_and_a_folder_that_is_an_exercise() -> None:
    names = [e.name for e in find_exercises([DATA])]
    assert names[0] == "tiny-euler"  # order 5 comes before the shipped ones
    assert "quadratic-drag" in names and names[-1] == "quadratic-drag"  # no toml: order 1000
    one = find_exercises([DATA / "quadratic-drag"])
    assert [e.name for e in one][-1] == "quadratic-drag"
    drag = resolve_exercise("quadratic-drag", [DATA])
    assert drag.reference == (DATA / "quadratic-drag" / "reference.py").resolve()
    assert drag.theme == "Other"
    # the same folder twice counts once
    assert len(find_exercises([DATA, DATA])) == len(find_exercises([DATA]))


def test_resolve_by_name_or_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert resolve_exercise("t1-explicit-euler").name == "t1-explicit-euler"
    assert resolve_exercise(str(DATA / "tiny-euler")).name == "tiny-euler"
    monkeypatch.chdir(DATA)
    assert resolve_exercise("tiny-euler").name == "tiny-euler"  # a folder here, by its name
    with pytest.raises(ExerciseError, match="unknown exercise 'nope'; expected one of "
                       "t1-explicit-euler"):
        resolve_exercise("nope")
    with pytest.raises(ExerciseError, match="no such exercise folder: ./missing"):
        resolve_exercise("./missing")


def _copy(tmp_path: Path, name: str = "tiny-euler") -> Path:
    return Path(shutil.copytree(DATA / name, tmp_path / name))


@pytest.mark.parametrize("broken, message", [
    (lambda d: (d / "stub.py").unlink(), r"tiny-euler: no stub.py"),
    (lambda d: (d / "instructions.md").write_text("no heading\n"),
     r"instructions.md: no title; expected a first-level heading"),
    (lambda d: shutil.rmtree(d / "scenes"), r"no scenes/ folder"),
    (lambda d: [p.unlink() for p in (d / "scenes").iterdir()], r"scenes: no scene files"),
    (lambda d: (d / "exercise.toml").write_text("order = 'first'\n"),
     r"exercise.toml: 'order' must be an integer, got 'first'"),
    (lambda d: (d / "exercise.toml").write_text("colour = 1\n"),
     r"exercise.toml: unknown setting\(s\) colour; expected only 'theme' and 'order'"),
    (lambda d: (d / "exercise.toml").write_text("theme = \n"), r"exercise.toml: not valid TOML"),
])
def test_a_broken_folder_is_named_with_what_is_wrong(tmp_path: Path, broken, message: str) -> None:
    folder = _copy(tmp_path)
    broken(folder)
    with pytest.raises(ExerciseError, match=message):
        find_exercises([tmp_path])


def test_two_exercises_of_one_name(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    shutil.copytree(DATA / "tiny-euler", tmp_path / "a" / "t1-explicit-euler")
    with pytest.raises(ExerciseError, match="two exercises are named 't1-explicit-euler'"):
        find_exercises([tmp_path / "a"])
    with pytest.raises(ExerciseError, match="no such exercises folder"):
        find_exercises([tmp_path / "nowhere"])
