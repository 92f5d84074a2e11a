"""The HTTP routes of the rigid-body page (rigid.html): its demos and files.

- ``GET /api/rigid/scenes``: the rigid-body demos, then the workspace's scene files;
- ``GET /api/rigid/scenes/{name}``: a demo or a workspace file, read as a rigid-body scene
  (any other kind is a 422 that says which page plays it);
- ``PUT /api/rigid/scenes/{name}`` (a ``SaveRequest``): checked, then written atomically;
- ``POST /api/rigid/parse`` (a ``ParseRequest``): a file the user picked, read;
- ``POST /api/rigid/export`` (an ``ExportRequest``): the scene as XML or JSON text.

Every scene goes through ``check_rigid_scene`` (by way of the readers); a bad one is
answered with ``{"problems": [...]}`` and 422, never a traceback. Reading, checking and
writing run in the app's scene threads (``limiter``), off the event loop.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

import anyio
from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response

from fosssim.io.json import parse_scene_json, scene_from_dict, scene_to_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.kinds.rigid.demos import RIGID_DEMOS, load_rigid_demo
from fosssim.kinds.rigid.scene import RigidScene
from fosssim.scene import Problem, SceneError
from fosssim.server import protocol as P
from fosssim.server.workspace import Workspace

__all__ = ["rigid_routes"]

T = TypeVar("T")


class _Refused(Exception):
    def __init__(self, status: int, problems: list[Problem]):
        self.status, self.problems = status, problems


def _problems(status: int, problems: list[Problem]) -> JSONResponse:
    body = P.ProblemsResponse(problems=[P.Problem.of(p) for p in problems])
    return JSONResponse(body.model_dump(mode="json"), status_code=status)


def _only_rigid(scene: Any, name: str) -> RigidScene:
    if isinstance(scene, RigidScene):
        return scene
    kind = getattr(scene, "simtype", "particle-system")
    raise _Refused(422, [Problem("simtype", None, "type", f"'{name}' is a {kind} scene: the "
                                 "rigid-body page edits rigid-body scenes (simtype rigid-body); "
                                 "particle systems play on the main page, stable fluids on "
                                 "fluids.html")])


def _read(data: Any, name: str) -> RigidScene:
    try:
        return _only_rigid(scene_from_dict(data, name), name)
    except SceneError as exc:
        raise _Refused(422, exc.problems) from None


def rigid_routes(ws: Workspace | None, limiter: anyio.CapacityLimiter) -> APIRouter:
    """The routes, over the workspace ``ws`` (None: demos only)."""
    router = APIRouter()

    async def answer(fn: Callable[..., T], *args: Any) -> T | JSONResponse:
        try:
            return await anyio.to_thread.run_sync(functools.partial(fn, *args), limiter=limiter)
        except _Refused as exc:
            return _problems(exc.status, exc.problems)
        except SceneError as exc:
            return _problems(422, exc.problems)

    def need_workspace() -> Workspace:
        if ws is None:
            raise _Refused(409, [Problem("scene", None, None, "there is no workspace folder to "
                                         "save into: start the server with 'fosssim serve "
                                         "FOLDER', or download the scene as a file")])
        return ws

    def list_scenes() -> P.ScenesResponse:
        out = [P.SceneSummary(name=name, title=make().description, source="demo")
               for name, make in RIGID_DEMOS.items()]
        if ws is not None:
            out += [P.SceneSummary(name=n, title=n, source="workspace") for n in ws.names()]
        return P.ScenesResponse(scenes=out)

    def open_scene(name: str) -> P.RigidSceneResponse:
        if name in RIGID_DEMOS:
            return P.RigidSceneResponse(name=name, scene=load_rigid_demo(name))
        if ws is None:
            raise _Refused(404, [Problem("scene", None, None, f"no rigid-body demo named "
                                         f"'{name}'; the demos are " + ", ".join(RIGID_DEMOS))])
        scene = _only_rigid(ws.load(name), name)
        return P.RigidSceneResponse(name=name, scene=scene, version=ws.version(name))

    def save(name: str, body: P.SaveRequest) -> P.SaveResponse:
        w = need_workspace()
        if not name.lower().endswith((".xml", ".json")):
            name = f"{name}.{body.format}"
        elif not name.lower().endswith("." + body.format):
            raise _Refused(400, [Problem("scene", None, None, f"'{name}' does not end in "
                                         f".{body.format}, the format asked for")])
        w.path(name)  # unsafe names are refused before anything else
        scene = _read(body.scene, name)
        try:  # the workspace's rules (412, 403, 409, 404) and its atomic write
            w.save(name, scene, overwrite=body.overwrite,  # type: ignore[arg-type]
                   base_version=body.base_version)
        except SceneError as exc:
            raise _Refused(500, exc.problems) from None
        return P.SaveResponse(name=name, version=w.version(name))

    def parse(body: P.ParseRequest) -> P.RigidParseResponse:
        filename = body.filename or f"scene.{body.format}"
        if body.format == "xml":
            scene = parse_scene(body.text, filename)
        else:
            scene = parse_scene_json(body.text, filename)
        return P.RigidParseResponse(scene=_only_rigid(scene, filename))

    def export(body: P.ExportRequest) -> Response:
        scene = _read(body.scene, "scene")
        text = scene_to_xml(scene) if body.format == "xml" else scene_to_json(scene) + "\n"
        media = "application/xml" if body.format == "xml" else "application/json"
        return Response(text, media_type=f"{media}; charset=utf-8", headers={
            "Content-Disposition": f'attachment; filename="scene.{body.format}"'})

    @router.get("/api/rigid/scenes", response_model=P.ScenesResponse)
    async def get_scenes() -> Any:
        return await answer(list_scenes)

    @router.get("/api/rigid/scenes/{name:path}", response_model=P.RigidSceneResponse)
    async def get_scene(name: str) -> Any:
        return await answer(open_scene, name)

    @router.put("/api/rigid/scenes/{name:path}", response_model=P.SaveResponse)
    async def put_scene(name: str, body: P.SaveRequest) -> Any:
        return await answer(save, name, body)

    @router.post("/api/rigid/parse", response_model=P.RigidParseResponse)
    async def post_parse(body: P.ParseRequest) -> Any:
        return await answer(parse, body)

    @router.post("/api/rigid/export")
    async def post_export(body: P.ExportRequest) -> Any:
        return await answer(export, body)

    return router
