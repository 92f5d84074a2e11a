"""The web app's server: the HTTP API, the WebSocket sessions and the built front end.

``create_app(workspace)`` builds the ASGI application ``fosssim serve`` runs.
The routes and bodies are those of :mod:`fosssim.server.protocol`. Every
request about a scene that cannot be met is answered with ``{"problems": [...]}``
(what is wrong, where) and a 4xx status, never with a traceback.

Users' code runs in the pool of sandboxed workers (:mod:`fosssim.sandbox`) that
the app owns; it starts with the first tab that sends code, or at start-up with
``prestart`` (``fosssim serve`` does), and its workers end with the app.
"""

from __future__ import annotations

import logging
import threading
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any, AsyncIterator

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool

from fosssim.catalogue import Catalogue
from fosssim.demos import DEMOS, load_demo
from fosssim.io.json import scene_from_dict, scene_to_json, parse_scene_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.scene import COLLISION_TYPES, Problem, Scene, SceneError
from fosssim.server import protocol as P
from fosssim.server.meshing import body_scene, parse_request
from fosssim.server.session import Session
from fosssim.server.workspace import CODE_SUFFIXES, Workspace, WorkspaceError
from fosssim.sandbox import Limits, WorkerPool, describe
from fosssim.usercode import stub

__all__ = ["create_app", "STATIC_DIR"]

STATIC_DIR = Path(__file__).resolve().parent / "static"
log = logging.getLogger("fosssim.server")

_NOT_BUILT = """<!doctype html><title>fosssim</title>
<h1>The fosssim front end is not built</h1>
<p>The server runs, but it has no page to show: <code>{static}</code> is missing.
Install the project with <code>pip install -e .</code> (which builds it, with npm), or build it by
hand: <code>cd web && npm ci && npm run build</code>, then copy <code>web/dist</code> there.</p>
"""


class ApiError(Exception):
    """A request answered with ``{"problems": [...]}`` and ``status``."""

    def __init__(self, status: int, problems: list[Problem]):
        self.status = status
        self.problems = problems


def _problem(message: str) -> Problem:
    return Problem("scene", None, None, message)


def _problems_json(problems: list[Problem]) -> dict[str, Any]:
    return P.ProblemsResponse(problems=[P.Problem.of(p) for p in problems]).model_dump(mode="json")


def _scene_or_problems(data: dict[str, Any], catalogue: Catalogue) -> Scene:
    try:
        return scene_from_dict(data, catalogue=catalogue)
    except SceneError as exc:
        raise ApiError(422, exc.problems) from None


def _file_text(scene: Scene, fmt: str) -> str:
    return scene_to_xml(scene) if fmt == "xml" else scene_to_json(scene) + "\n"


class _LazyPool:
    """The app's worker pool, started at the first call (or at start-up)."""

    def __init__(self, limits: Limits, spare: int):
        self.limits, self.spare = limits, spare
        self.pool: WorkerPool | None = None
        self._lock = threading.Lock()

    def __call__(self) -> WorkerPool:
        with self._lock:
            if self.pool is None:
                self.pool = WorkerPool(spare=self.spare, limits=self.limits)
            return self.pool

    def close(self) -> None:
        with self._lock:
            if self.pool is not None:
                self.pool.close()
                self.pool = None


def create_app(workspace: str | Path | None = None, static_dir: str | Path | None = None, *,
               limits: Limits | None = None, spare_workers: int = 2,
               prestart: bool = False) -> FastAPI:
    """The application; ``workspace`` is the folder of scenes to list and save into.

    ``limits`` bound each run of users' code; ``spare_workers`` sandboxed workers wait
    ready (from start-up with ``prestart``, else from the first code sent).
    """
    ws = Workspace(workspace) if workspace is not None else None
    static = Path(static_dir) if static_dir is not None else STATIC_DIR
    pool = _LazyPool(limits or Limits(), spare_workers)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if prestart:
            await run_in_threadpool(pool)
        try:
            yield
        finally:
            for session in list(app.state.sessions):
                await session.close()
            await run_in_threadpool(pool.close)

    app = FastAPI(title="fosssim", docs_url=None, redoc_url=None, openapi_url=None,
                  lifespan=lifespan)
    app.state.pool = pool
    app.state.workspace = ws
    app.state.sessions = set()  # the live sessions, one per open socket
    # The server's own catalogue: the built-ins only. Users' code never runs here; the
    # force types it defines are known to requests by their descriptions (`forces`).
    builtins = Catalogue.builtin()
    app.state.catalogue = builtins

    def known(forces: list[P.ForceType]) -> Catalogue:
        if not forces:
            return builtins
        try:
            return builtins.with_described([f.model_dump() for f in forces])
        except ValueError as exc:
            raise ApiError(422, [_problem(f"request forces: {exc}")]) from None

    @app.exception_handler(ApiError)
    async def _api_error(request: Request, exc: ApiError) -> JSONResponse:
        return JSONResponse(_problems_json(exc.problems), status_code=exc.status)

    @app.exception_handler(WorkspaceError)
    async def _workspace_error(request: Request, exc: WorkspaceError) -> JSONResponse:
        return JSONResponse(_problems_json([_problem(str(exc))]), status_code=exc.status)

    @app.exception_handler(RequestValidationError)
    async def _bad_body(request: Request, exc: RequestValidationError) -> JSONResponse:
        problems = []
        for e in exc.errors():
            loc = ".".join(str(x) for x in e.get("loc", ()) if x != "body")
            problems.append(_problem(f"request {loc or 'body'}: {e.get('msg', 'invalid')}"))
        return JSONResponse(_problems_json(problems), status_code=422)

    def need_workspace() -> Workspace:
        if ws is None:
            raise ApiError(409, [_problem(
                "there is no workspace folder to save into: start the server with "
                "'fosssim serve FOLDER', or export the scene as a file")])
        return ws

    @app.get("/api/info", response_model=P.InfoResponse)
    async def info() -> P.InfoResponse:
        from fosssim import __version__
        forces = [P.ForceType.model_validate(d) for d in builtins.describe_forces()]
        layers, missing = describe()
        return P.InfoResponse(version=__version__, workspace=str(ws.root) if ws else None,
                              forces=forces, integrators=builtins.integrator_names(),
                              collision_types=list(COLLISION_TYPES), code_stub=stub(),
                              sandbox=P.SandboxInfo(enabled=True, layers=layers,
                                                    missing=missing))

    @app.get("/api/scenes", response_model=P.ScenesResponse)
    def scenes() -> P.ScenesResponse:
        out = [P.SceneSummary(name=name, title=load_demo(name).description, source="demo")
               for name in DEMOS]
        if ws is not None:
            out += [P.SceneSummary(name=n, title=n, source="workspace") for n in ws.names()]
        return P.ScenesResponse(scenes=out)

    def open_scene(name: str, catalogue: Catalogue) -> P.SceneResponse:
        if name in DEMOS:
            return P.SceneResponse(name=name, scene=load_demo(name))
        if ws is None:
            raise ApiError(404, [_problem(f"no demo named '{name}'; the demos are "
                                          + ", ".join(DEMOS))])
        try:
            return P.SceneResponse(name=name, scene=ws.load(name, catalogue))
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None

    @app.get("/api/scenes/{name:path}", response_model=P.SceneResponse)
    def get_scene(name: str) -> P.SceneResponse:
        return open_scene(name, builtins)

    @app.post("/api/open", response_model=P.SceneResponse)
    def open_with_forces(body: P.OpenRequest) -> P.SceneResponse:
        return open_scene(body.name, known(body.forces))

    @app.put("/api/scenes/{name:path}", response_model=P.SaveResponse)
    def put_scene(name: str, body: P.SaveRequest) -> P.SaveResponse:
        w = need_workspace()
        if not name.lower().endswith((".xml", ".json")):
            name = f"{name}.{body.format}"
        elif not name.lower().endswith("." + body.format):
            raise ApiError(400, [_problem(f"'{name}' does not end in .{body.format}, "
                                          f"the format asked for")])
        w.path(name)  # refuse unsafe names before anything else
        scene = _scene_or_problems(body.scene, known(body.forces))
        try:
            w.save(name, scene, overwrite=body.overwrite)
        except SceneError as exc:
            raise ApiError(500, exc.problems) from None
        return P.SaveResponse(name=name)

    @app.post("/api/parse", response_model=P.ParseResponse)
    def parse(body: P.ParseRequest) -> P.ParseResponse:
        filename = body.filename or f"scene.{body.format}"
        try:
            if body.format == "xml":
                scene = parse_scene(body.text, filename, catalogue=known(body.forces))
            else:
                scene = parse_scene_json(body.text, filename, known(body.forces))
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None
        return P.ParseResponse(scene=scene)

    @app.post("/api/export")
    def export(body: P.ExportRequest) -> Response:
        scene = _scene_or_problems(body.scene, known(body.forces))
        media = "application/xml" if body.format == "xml" else "application/json"
        return Response(_file_text(scene, body.format), media_type=f"{media}; charset=utf-8",
                        headers={"Content-Disposition": f'attachment; filename="scene.{body.format}"'})

    @app.get("/api/code", response_model=P.CodeFilesResponse)
    def code_files() -> P.CodeFilesResponse:
        return P.CodeFilesResponse(files=need_workspace().names(CODE_SUFFIXES))

    @app.get("/api/code/{name:path}", response_model=P.CodeFile)
    def get_code(name: str) -> P.CodeFile:
        return P.CodeFile(name=name, source=need_workspace().read_code(name))

    @app.put("/api/code/{name:path}", response_model=P.SaveResponse)
    def put_code(name: str, body: P.CodeFile) -> P.SaveResponse:
        w = need_workspace()
        if not name.lower().endswith(CODE_SUFFIXES):
            name += P.CODE_SUFFIX
        w.save_code(name, body.source, overwrite=body.overwrite)
        return P.SaveResponse(name=name)

    @app.post("/api/mesh", response_model=P.MeshResponse)
    async def make_mesh(request: Request) -> P.MeshResponse:
        try:
            body = await request.json()
        except ValueError:
            raise ApiError(400, [_problem("the request body is not JSON")]) from None
        try:
            return P.MeshResponse(scene=await run_in_threadpool(lambda: body_scene(parse_request(body))))
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None

    @app.websocket(P.WS_PATH)
    async def websocket(sock: WebSocket) -> None:
        await sock.accept()
        session = Session(sock.send_text, sock.send_bytes, builtins, pool)
        app.state.sessions.add(session)
        try:
            while True:
                msg = await sock.receive()
                if msg["type"] == "websocket.disconnect":
                    break
                text = msg.get("text")
                if text is None:
                    await session.send(P.ErrorMessage(
                        message="expected a JSON text message, got binary data"))
                    continue
                await session.handle_text(text)
        except WebSocketDisconnect:
            pass
        except Exception:  # a send to a socket that just closed, mostly
            log.debug("socket ended", exc_info=True)
        finally:
            await session.close()
            app.state.sessions.discard(session)

    if (static / "index.html").is_file():
        app.mount("/", StaticFiles(directory=static, html=True), name="static")
    else:
        @app.get("/", response_class=HTMLResponse)
        async def not_built() -> HTMLResponse:
            return HTMLResponse(_NOT_BUILT.format(static=static), status_code=503)

    return app
