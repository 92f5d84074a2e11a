"""The JSON form of a scene (what the web app edits): the Scene model, field for field.

``scene_to_json`` and ``parse_scene_json`` are exact inverses, and an XML scene
converted to JSON and back reads as an equal Scene.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from fosssim import catalogue as cat
from fosssim import gcpause
from fosssim.catalogue import Catalogue
from fosssim.forces.base import overrides
from fosssim.scene import ForceSpec, Problem, Scene, SceneError, check

# Imported here, not where used: the sandbox's workers import their modules before they
# lose the file system.
from fosssim.kinds.fluids import json as fluid_json
from fosssim.kinds.rigid import json as rigid_json

if TYPE_CHECKING:
    from fosssim.kinds.fluids.scene import FluidScene
    from fosssim.kinds.rigid.scene import RigidScene

__all__ = ["scene_to_json", "scene_to_dict", "parse_scene_json", "scene_from_dict",
           "read_scene_json", "write_scene_json"]


def scene_to_dict(scene: Scene | FluidScene | RigidScene) -> dict[str, Any]:
    return scene.model_dump(mode="json")


def scene_to_json(scene: Scene | FluidScene | RigidScene, indent: int | None = 1) -> str:
    return json.dumps(scene_to_dict(scene), indent=indent)


def _problem_from_pydantic(err: dict[str, Any], file: str | None) -> Problem:
    loc = [str(p) for p in err.get("loc", ())]
    kind, index, attr = "scene", None, None
    if loc:
        kind = loc[0]
        rest = loc[1:]
        if rest and rest[0].isdigit():
            index = int(rest[0])
            rest = rest[1:]
        if rest:
            attr = ".".join(rest)
        if kind.endswith("s") and index is not None:
            kind = kind[:-1]  # particles -> particle
    msg = err.get("msg", "invalid value")
    if "input" in err and err.get("type") != "missing":
        msg += f", got {err['input']!r}"
    return Problem(kind, index, attr, msg, file=file)


@gcpause.paused()  # half a million small objects for a large scene
def scene_from_dict(data: Any, file: str | None = None,
                    catalogue: Catalogue | None = None) -> Scene | FluidScene | RigidScene:
    """Validate a JSON-decoded scene; raise :class:`SceneError` with every problem.

    ``"simtype": "stable-fluids"`` makes it a fluid scene (``FluidScene``),
    ``"simtype": "rigid-body"`` a rigid-body scene (``RigidScene``).
    """
    if not isinstance(data, dict):
        raise SceneError(Problem("scene", None, None,
                                 f"a scene must be a JSON object, got {type(data).__name__}",
                                 file=file))
    if data.get("simtype") == "stable-fluids":  # the kinds are chosen by simtype
        return fluid_json.fluid_scene_from_dict(data, file)
    if data.get("simtype") == "rigid-body":
        return rigid_json.rigid_scene_from_dict(data, file)
    try:
        scene = Scene.model_validate(data)
    except ValidationError as exc:
        raise SceneError([_problem_from_pydantic(e, file) for e in exc.errors()]) from None
    known = catalogue if catalogue is not None else cat.default()
    scene.forces = [_with_defaults(f, scene, known) for f in scene.forces]
    problems = check(scene, known)
    if problems:
        raise SceneError([Problem(p.kind, p.index, p.attribute, p.message, file=file)
                          for p in problems])
    return scene


def _with_defaults(f: ForceSpec, scene: Scene, known: Catalogue) -> ForceSpec:
    """A force with its missing optional parameters filled in, as the XML reader does."""
    cls = known.force_class(f.type)
    if cls is None:
        return f  # reported by check()
    given = f.model_extra or {}
    if not overrides(cls, "fill_defaults") and all(p.name in given or p.default is None
                                          for p in cls.params):
        return f  # nothing to fill (a large scene's forces, written out whole: no copies)
    return ForceSpec(type=f.type, **cls.fill_defaults(given, scene))


def parse_scene_json(text: str, file: str | None = None,
                     catalogue: Catalogue | None = None) -> Scene | FluidScene:
    return scene_from_dict(load_json(text, file), file, catalogue)


def load_json(text: str, file: str | None = None) -> Any:
    """``json.loads`` with every failure a located SceneError, never an exception of its own."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError(Problem("scene", None, None, f"malformed JSON: {exc.msg}",
                                 line=exc.lineno, file=file)) from None
    except RecursionError:
        # json's parser recurses once per nesting level; no scene is nested more than a few.
        raise SceneError(Problem("scene", None, None, "malformed JSON: nested too deeply "
                                 "(a scene is a few levels deep)", file=file)) from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise SceneError(Problem("scene", None, None, f"malformed JSON: {exc}",
                                 file=file)) from None


def read_scene_json(path: str | Path, catalogue: Catalogue | None = None) -> Scene | FluidScene:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SceneError(Problem("scene", None, None, f"cannot read {path}: {exc.strerror}",
                                 file=str(path))) from None
    return parse_scene_json(text, str(path), catalogue)


def write_scene_json(scene: Scene | FluidScene, path: str | Path) -> None:
    from fosssim.io.files import write_atomic
    write_atomic(Path(path), (scene_to_json(scene) + "\n").encode("utf-8"))
