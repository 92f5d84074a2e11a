"""Exercise folders: finding them, reading them, resolving a name or a path to one.

An exercise is a folder (its name is the exercise's name) holding:

- ``instructions.md``: Markdown with ``$...$`` / ``$$...$$`` maths; its first ``# `` heading
  is the exercise's title;
- ``stub.py``: the module a student starts from (it loads and runs, and fails the check);
- ``scenes/*.xml`` or ``*.json``: the scenes the check runs, in file-name order;
- ``reference.py`` (optional): an instructor's module that replaces the built-ins as the
  reference (run in the sandbox like any user's code);
- ``exercise.toml`` (optional): ``theme = "Theme 1"`` and ``order = 10`` (the list's sort
  key); without it the theme is "Other" and the order 1000.

The shipped exercises are folders of this package; :func:`find_exercises` adds the folders
of instructors' directories to them.
"""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Exercise", "ExerciseError", "find_exercises", "resolve_exercise", "SHIPPED",
           "read_exercise", "is_exercise_folder"]

SHIPPED = Path(__file__).resolve().parent
"""The folder of the shipped exercises (each a subfolder with an ``instructions.md``)."""

SCENE_SUFFIXES = (".xml", ".json")
DEFAULT_THEME = "Other"
DEFAULT_ORDER = 1000


class ExerciseError(Exception):
    """An exercise that cannot be found or read; the message says what, where, what was expected."""


@dataclass(frozen=True)
class Exercise:
    """One exercise, read from its folder."""

    name: str
    """The folder's name, e.g. ``"t1-explicit-euler"``."""
    title: str
    """From the first ``# `` heading of instructions.md."""
    theme: str
    """E.g. ``"Theme 1"`` (from exercise.toml)."""
    order: int
    """Sort key within the list."""
    folder: Path
    instructions: str
    """Markdown with ``$...$`` / ``$$...$$`` maths."""
    stub: str
    """The source of stub.py."""
    scenes: tuple[Path, ...]
    """scenes/*.xml|*.json, sorted by name."""
    reference: Path | None
    """reference.py if the folder has one (else the built-ins are the reference)."""


def is_exercise_folder(folder: Path) -> bool:
    """Whether ``folder`` looks like an exercise (it has an instructions.md or a stub.py)."""
    return (folder / "instructions.md").is_file() or (folder / "stub.py").is_file()


def _read_text(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ExerciseError(f"exercise folder {path.parent}: no {path.name} ({what})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ExerciseError(f"{path}: cannot read the {what}: "
                            f"{getattr(exc, 'strerror', None) or exc}") from None


def _title(instructions: str, path: Path) -> str:
    for line in instructions.splitlines():
        if line.startswith("# ") and line[2:].strip():
            return line[2:].strip()
    raise ExerciseError(f"{path}: no title; expected a first-level heading ('# Title') "
                        "in the instructions")


def _meta(folder: Path) -> tuple[str, int]:
    path = folder / "exercise.toml"
    if not path.exists():
        return DEFAULT_THEME, DEFAULT_ORDER
    try:
        data = tomllib.loads(_read_text(path, "exercise settings"))
    except tomllib.TOMLDecodeError as exc:
        raise ExerciseError(f"{path}: not valid TOML: {exc}") from None
    unknown = sorted(set(data) - {"theme", "order"})
    if unknown:
        raise ExerciseError(f"{path}: unknown setting(s) {', '.join(unknown)}; "
                            "expected only 'theme' and 'order'")
    theme = data.get("theme", DEFAULT_THEME)
    order = data.get("order", DEFAULT_ORDER)
    if not isinstance(theme, str) or not theme.strip():
        raise ExerciseError(f"{path}: 'theme' must be a non-empty string, got {theme!r}")
    if isinstance(order, bool) or not isinstance(order, int):
        raise ExerciseError(f"{path}: 'order' must be an integer, got {order!r}")
    return theme.strip(), order


def read_exercise(folder: Path) -> Exercise:
    """The exercise in ``folder``; ExerciseError naming what is missing or wrong."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ExerciseError(f"no such exercise folder: {folder}")
    instructions = _read_text(folder / "instructions.md", "instructions, Markdown")
    stub = _read_text(folder / "stub.py", "the module students start from")
    scenes_dir = folder / "scenes"
    if not scenes_dir.is_dir():
        raise ExerciseError(f"exercise folder {folder}: no scenes/ folder; expected one with "
                            "the check's scene files (*.xml or *.json)")
    scenes = tuple(sorted((p for p in scenes_dir.iterdir()
                           if p.is_file() and p.suffix.lower() in SCENE_SUFFIXES),
                          key=lambda p: p.name))
    if not scenes:
        raise ExerciseError(f"{scenes_dir}: no scene files; expected at least one *.xml or "
                            "*.json")
    reference = folder / "reference.py"
    theme, order = _meta(folder)
    return Exercise(name=folder.name, title=_title(instructions, folder / "instructions.md"),
                    theme=theme, order=order, folder=folder.resolve(),
                    instructions=instructions, stub=stub, scenes=scenes,
                    reference=reference.resolve() if reference.is_file() else None)


def _folders(directory: Path) -> list[Path]:
    """The exercise folders of ``directory``: itself if it is one, else its subfolders."""
    if not directory.is_dir():
        raise ExerciseError(f"no such exercises folder: {directory}")
    if is_exercise_folder(directory):
        return [directory]
    return sorted((p for p in directory.iterdir()
                   if p.is_dir() and not p.name.startswith((".", "_")) and is_exercise_folder(p)),
                  key=lambda p: p.name)


def find_exercises(extra_dirs: Sequence[Path] = ()) -> list[Exercise]:
    """The shipped exercises and those of each of ``extra_dirs``, sorted by (order, name).

    Each extra directory is an exercise folder itself, or holds exercise folders (its
    subfolders with an instructions.md or a stub.py). A folder given twice counts once; two
    different folders of the same name are an ExerciseError.
    """
    seen: dict[Path, Exercise] = {}
    for directory in [SHIPPED, *(Path(d) for d in extra_dirs)]:
        for folder in _folders(directory):
            key = folder.resolve()
            if key not in seen:
                seen[key] = read_exercise(folder)
    by_name: dict[str, Exercise] = {}
    for ex in seen.values():
        if ex.name in by_name:
            raise ExerciseError(f"two exercises are named {ex.name!r}: {by_name[ex.name].folder} "
                                f"and {ex.folder}; rename one of the folders")
        by_name[ex.name] = ex
    return sorted(by_name.values(), key=lambda e: (e.order, e.name))


def resolve_exercise(name_or_path: str, extra_dirs: Sequence[Path] = ()) -> Exercise:
    """The exercise named ``name_or_path`` (shipped or in ``extra_dirs``), or in that folder."""
    path = Path(name_or_path)
    if ("/" in name_or_path or name_or_path.startswith(".")) or (
            path.is_dir() and is_exercise_folder(path)):
        if not path.is_dir():
            raise ExerciseError(f"no such exercise folder: {name_or_path}")
        return read_exercise(path)
    exercises = find_exercises(extra_dirs)
    for ex in exercises:
        if ex.name == name_or_path:
            return ex
    raise ExerciseError(f"unknown exercise {name_or_path!r}; expected one of "
                        + ", ".join(e.name for e in exercises) + " or an exercise folder's path")
