"""The scene builder's Mesh form: a ``MeshRequest`` turned into an elastic body.

``body_scene`` calls :mod:`fosssim.mesh` and returns the body as a scene
without gravity (the page adds gravity when the scene it joins has none).
Every problem names the request field it is about (``attribute``), so the
page can show it at that field.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from fosssim import mesh
from fosssim.scene import Problem, Scene, SceneError
from fosssim.server.protocol import MeshRequest

__all__ = ["parse_request", "body_scene"]

# fosssim.mesh names some problems by its own arguments; the form's fields are these.
_FIELDS = {"size": "width", "cells": "nx"}
_NO_GRAVITY = mesh.Setup(gravity=0.0)


def _problem(attribute: str | None, message: str) -> Problem:
    return Problem("mesh", None, attribute, message)


def parse_request(data: Any) -> MeshRequest:
    """The request, or SceneError with one problem per bad field."""
    try:
        return MeshRequest.model_validate(data)
    except ValidationError as exc:
        problems = []
        for e in exc.errors():
            loc = [str(x) for x in e.get("loc", ())]
            field = loc[0] if loc else None
            where = ".".join(loc) or "request"
            problems.append(_problem(field, f"{where}: {e.get('msg', 'invalid')}"))
        raise SceneError(problems) from None


def _shifted(points: list[tuple[float, float]], req: MeshRequest) -> list[tuple[float, float]]:
    return [(x + req.cx, y + req.cy) for x, y in points]


def body_scene(req: MeshRequest, max_particles: int | None = None) -> Scene:
    """The elastic body the request describes; SceneError (problems at fields) if it cannot be made.

    A body of more than ``max_particles`` (default ``mesh.MAX_PARTICLES``) is refused
    before any work, at the field that sets its size.
    """
    fixed = list(req.fixed) or None
    material = mesh.Material(youngsmodulus=req.youngsmodulus, poissonratio=req.poissonratio,
                             density=req.density)
    limit = dict(max_particles=max_particles)
    try:
        if req.shape == "rectangle":
            return mesh.rectangle((req.width, req.height), (req.nx, req.ny), center=(req.cx, req.cy),
                                  material=material, setup=_NO_GRAVITY, fixed=fixed, **limit)
        if req.shape == "disc":
            return mesh.disc(req.radius, req.rings, center=(req.cx, req.cy), material=material,
                             setup=_NO_GRAVITY, fixed=fixed, **limit)
        if req.shape == "polygon":
            return mesh.polygon(_shifted(req.points, req), req.spacing, material=material,
                                setup=_NO_GRAVITY, fixed=fixed, **limit)
        if len(req.points) < 2:
            raise SceneError(_problem("points", "a rod needs at least 2 points (x, y)"))
        return mesh.rod(_shifted(req.points, req), stretch=req.stretch, bend=req.bend,
                        density=req.density, segments=req.segments, setup=_NO_GRAVITY,
                        fixed=fixed, **limit)
    except SceneError as exc:
        raise SceneError([_problem(_FIELDS.get(p.attribute or "", p.attribute), p.message)
                          for p in exc.problems]) from None
