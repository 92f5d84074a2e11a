"""Reading and writing scenes and trajectories."""

from __future__ import annotations

from pathlib import Path

from fosssim.scene import Problem, Scene, SceneError

__all__ = ["load_scene", "save_scene"]


def load_scene(path: str | Path, warn=None) -> Scene:  # type: ignore[no-untyped-def]
    """Read a scene by its extension: ``.json`` as JSON, anything else as FOSSSim XML."""
    from fosssim.io import json as sjson
    from fosssim.io import xml as sxml
    p = Path(path)
    if p.suffix.lower() == ".json":
        return sjson.read_scene_json(p)
    return sxml.read_scene(p, warn)


def save_scene(scene: Scene, path: str | Path) -> None:
    """Write a scene by its extension (``.json`` or ``.xml``), atomically."""
    from fosssim.io import json as sjson
    from fosssim.io import xml as sxml
    p = Path(path)
    ext = p.suffix.lower()
    if ext == ".json":
        sjson.write_scene_json(scene, p)
    elif ext == ".xml":
        sxml.write_scene(scene, p)
    else:
        raise SceneError(Problem("scene", None, None,
                                 f"cannot tell the format of '{p}': expected a .xml or .json name"))
