"""The JSON form of fluid scenes: the FluidScene model, field for field.

``fosssim.io.json.scene_from_dict`` hands a dict here when its ``simtype`` is
stable-fluids; writing is ``FluidScene.model_dump`` (through ``scene_to_json``).
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from fosssim.kinds.fluids.scene import FluidScene, check_fluid_scene
from fosssim.scene import Problem, SceneError

__all__ = ["fluid_scene_from_dict"]


def fluid_scene_from_dict(data: dict[str, Any], file: str | None = None) -> FluidScene:
    """Validate a JSON-decoded fluid scene; SceneError with every problem (by JSON field)."""
    from fosssim.io.json import _problem_from_pydantic
    try:
        scene = FluidScene.model_validate(data)
    except ValidationError as exc:
        raise SceneError([_problem_from_pydantic(e, file) for e in exc.errors()]) from None
    problems = check_fluid_scene(scene)
    if problems:
        raise SceneError([Problem(p.kind, p.index, p.attribute, p.message, file=file)
                          for p in problems])
    return scene
