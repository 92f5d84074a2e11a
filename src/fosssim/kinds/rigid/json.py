"""The JSON form of rigid-body scenes: the RigidScene model, field for field.

``fosssim.io.json.scene_from_dict`` hands a dict here when its ``simtype`` is
rigid-body; writing is ``RigidScene.model_dump`` (through ``scene_to_json``).
Problems are located by JSON field (``bodies``, index, field) where pydantic finds
them, and by the XML element names where :func:`check_rigid_scene` does.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from fosssim.kinds.rigid.scene import RigidScene, check_rigid_scene
from fosssim.scene import Problem, SceneError

__all__ = ["rigid_scene_from_dict"]

# JSON fields (singular, as the pydantic locations give them) -> the XML elements that the
# scene's rules name, so that a problem reads the same from either form
_ELEMENTS = {"bodie": "rigidbody", "vertice": "rigidbodyvertex", "gravity": "rigidbodygravityforce",
             "spring": "rigidbodyspringforce", "wind": "rigidbodywindforce",
             "collision": "rigidbodycollisionhandling", "integrator": "rigidbodyintegrator",
             "dt": "rigidbodyintegrator"}


def _as_element(p: Problem) -> Problem:
    kind = _ELEMENTS.get(p.kind, p.kind)
    attr = p.attribute
    if p.kind == "dt" and attr is None:
        attr = "dt"
    elif p.kind == "integrator" and attr is None:
        attr = "type"
    elif kind == "rigidbody" and attr is not None and attr.split(".")[0] == "vertices":
        attr = "p"
    return Problem(kind, p.index, attr, p.message, line=p.line, file=p.file)


def rigid_scene_from_dict(data: dict[str, Any], file: str | None = None) -> RigidScene:
    """Validate a JSON-decoded rigid-body scene; SceneError with every problem."""
    from fosssim.io.json import _problem_from_pydantic
    try:
        scene = RigidScene.model_validate(data)
    except ValidationError as exc:
        raise SceneError([_as_element(_problem_from_pydantic(e, file))
                          for e in exc.errors()]) from None
    problems = check_rigid_scene(scene)
    if problems:
        raise SceneError([Problem(p.kind, p.index, p.attribute, p.message, file=file)
                          for p in problems])
    return scene
