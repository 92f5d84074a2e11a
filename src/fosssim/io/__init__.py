"""Reading and writing scenes and trajectories."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from fosssim.scene import Problem, Scene, SceneError

if TYPE_CHECKING:
    from fosssim.catalogue import Catalogue
    from fosssim.kinds.fluids.scene import FluidScene

__all__ = ["load_scene", "save_scene"]


def load_scene(path: str | Path, warn=None,  # type: ignore[no-untyped-def]
               catalogue: Catalogue | None = None) -> Scene | FluidScene:
    """Read a scene by its extension: ``.json`` as JSON, anything else as FOSSSim XML.

    A stable-fluids scene (``<simtype type="stable-fluids">``) is a ``FluidScene``.

    Its force types and integrator are looked up in ``catalogue`` (default:
    ``fosssim.catalogue.default()``).
    """
    from fosssim.io import json as sjson
    from fosssim.io import xml as sxml
    p = Path(path)
    if p.suffix.lower() == ".json":
        return sjson.read_scene_json(p, catalogue)
    return sxml.read_scene(p, warn, catalogue)


def save_scene(scene: Scene | FluidScene, path: str | Path) -> None:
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
