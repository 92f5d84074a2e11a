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

import asyncio
import functools
import logging
import threading
from collections.abc import Callable, Sequence
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any, AsyncIterator, TypeVar

import anyio
from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException as StarletteHTTPException

from fosssim import mesh

from fosssim.catalogue import Catalogue
from fosssim.demos import DEMOS, load_demo
from fosssim.io.json import scene_from_dict, scene_to_json, parse_scene_json
from fosssim.io.xml import parse_scene, scene_to_xml
from fosssim.scene import COLLISION_TYPES, Problem, Scene, SceneError
from fosssim.server import protocol as P
from fosssim.server.limits import MAX_BODY, BodyLimit
from fosssim.server.meshing import body_scene, parse_request
from fosssim.server.exercises import ExerciseShelf, exercise_routes
from fosssim.server.rigid_routes import rigid_routes
from fosssim.server.session import Session
from fosssim.server.workspace import CODE_SUFFIXES, Workspace, WorkspaceError
from fosssim.sandbox import Limits, WorkerPool, describe
from fosssim.usercode import stub

__all__ = ["create_app", "STATIC_DIR"]

STATIC_DIR = Path(__file__).resolve().parent / "static"
log = logging.getLogger("fosssim.server")
T = TypeVar("T")

# Threads that read, parse, write and mesh scenes at once. Each holds up to a body's worth
# of scene (or a mesh of up to max_particles) in memory: these bound the server's memory.
SCENE_THREADS = 4
MESH_THREADS = 2
_POLL_SECONDS = 0.2  # how often a long request looks whether its client is still there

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


class _ClientGone(Exception):
    """The client of a request went away before its answer was ready."""


async def _unless_client_leaves(request: Request, fn: Callable[[], T],
                                limiter: anyio.CapacityLimiter, cancel: threading.Event) -> T:
    """``fn()`` in a thread of ``limiter``; if the client leaves first, ``cancel`` is set.

    ``fn`` is expected to stop soon after ``cancel`` is set; this waits until it has, so
    that the memory it held is free before another request is let in.
    """
    task = asyncio.ensure_future(anyio.to_thread.run_sync(fn, limiter=limiter))
    while True:
        done, _ = await asyncio.wait({task}, timeout=_POLL_SECONDS)
        if done:
            return task.result()
        if await request.is_disconnected():
            cancel.set()
            task.cancel()  # if it still waits for a thread, it never starts
            await asyncio.wait({task})
            raise _ClientGone()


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
               prestart: bool = False, max_body: int = MAX_BODY,
               max_particles: int | None = None,
               exercise_dirs: Sequence[str | Path] = ()) -> FastAPI:
    """The application; ``workspace`` is the folder of scenes to list and save into.

    ``limits`` bound each run of users' code; ``spare_workers`` sandboxed workers wait
    ready (from start-up with ``prestart``, else from the first code sent). Request bodies
    over ``max_body`` bytes are refused (413), and so are meshes of more than
    ``max_particles`` particles (default ``fosssim.mesh.MAX_PARTICLES``).
    ``exercise_dirs`` are listed beside the shipped exercises (``server/exercises.py``).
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
    app.add_middleware(BodyLimit, max_bytes=max_body)
    scene_threads = anyio.CapacityLimiter(SCENE_THREADS)
    mesh_threads = anyio.CapacityLimiter(MESH_THREADS)

    async def in_pool(fn: Callable[..., T], *args: Any) -> T:
        """``fn(*args)`` in one of the app's scene threads, off the event loop."""
        return await anyio.to_thread.run_sync(functools.partial(fn, *args), limiter=scene_threads)
    app.state.pool = pool
    app.state.workspace = ws
    app.state.sessions = set()  # the live sessions, one per open socket
    # The server's own catalogue: the built-ins only. Users' code never runs here; the
    # force types it defines are known to requests by their descriptions (`forces`).
    builtins = Catalogue.builtin()
    app.state.catalogue = builtins
    exercises = ExerciseShelf([Path(d) for d in exercise_dirs])
    app.state.exercises = exercises
    app.include_router(exercise_routes(exercises, builtins, pool))
    app.include_router(rigid_routes(ws, scene_threads))  # the rigid-body page's demos and files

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

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        return JSONResponse(_problems_json([_problem(f"request: {exc.detail}")]),
                            status_code=exc.status_code)

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        # A fault of the server, not of the request: still told as a problem, not as text.
        log.error("request %s failed", request.url.path, exc_info=exc)
        return JSONResponse(_problems_json([_problem(
            f"the server failed on this request ({type(exc).__name__}); it was not applied")]),
            status_code=500)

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
    async def scenes() -> P.ScenesResponse:
        return await in_pool(list_scenes)

    def list_scenes() -> P.ScenesResponse:
        out = [P.SceneSummary(name=name, title=d, source="demo", description=d)
               for name in DEMOS for d in (load_demo(name).description,)]
        if ws is not None:
            out += [P.SceneSummary(name=n, title=n, source="workspace", description=ws.description(n))
                    for n in ws.names()]
        return P.ScenesResponse(scenes=out)

    def particles_only(scene: Any, name: str) -> Scene:
        """The scene builder's scenes are particle systems; other kinds have pages of their own."""
        if isinstance(scene, Scene):
            return scene
        raise ApiError(422, [Problem("simtype", None, "type", f"'{name}' is a "
                                     f"{getattr(scene, 'simtype', 'different')} scene: the scene "
                                     "builder edits particle systems; stable fluids run in the "
                                     "fluids page (fluids.html), rigid bodies in the rigid-body "
                                     "page (rigid.html), and 'fosssim run' runs any kind")])

    def open_scene(name: str, catalogue: Catalogue) -> P.SceneResponse:
        if name in DEMOS:
            return P.SceneResponse(name=name, scene=load_demo(name))
        if ws is None:
            raise ApiError(404, [_problem(f"no demo named '{name}'; the demos are "
                                          + ", ".join(DEMOS))])
        try:
            scene = particles_only(ws.load(name, catalogue), name)
            return P.SceneResponse(name=name, scene=scene, version=ws.version(name))
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None

    @app.get("/api/scenes/{name:path}", response_model=P.SceneResponse)
    async def get_scene(name: str) -> P.SceneResponse:
        return await in_pool(open_scene, name, builtins)

    @app.post("/api/open", response_model=P.SceneResponse)
    async def open_with_forces(body: P.OpenRequest) -> P.SceneResponse:
        return await in_pool(open_scene, body.name, known(body.forces))

    @app.put("/api/scenes/{name:path}", response_model=P.SaveResponse)
    async def put_scene(name: str, body: P.SaveRequest) -> P.SaveResponse:
        return await in_pool(save_scene, name, body)

    def save_scene(name: str, body: P.SaveRequest) -> P.SaveResponse:
        w = need_workspace()
        if not name.lower().endswith((".xml", ".json")):
            name = f"{name}.{body.format}"
        elif not name.lower().endswith("." + body.format):
            raise ApiError(400, [_problem(f"'{name}' does not end in .{body.format}, "
                                          f"the format asked for")])
        w.path(name)  # refuse unsafe names before anything else
        catalogue = known(body.forces)
        scene = _scene_or_problems(body.scene, catalogue)
        try:
            w.save(name, scene, overwrite=body.overwrite, base_version=body.base_version,
                   catalogue=catalogue)
        except SceneError as exc:
            raise ApiError(500, exc.problems) from None
        return P.SaveResponse(name=name, version=w.version(name))

    @app.post("/api/parse", response_model=P.ParseResponse)
    async def parse(body: P.ParseRequest) -> P.ParseResponse:
        return await in_pool(parse_text, body)

    def parse_text(body: P.ParseRequest) -> P.ParseResponse:
        filename = body.filename or f"scene.{body.format}"
        try:
            if body.format == "xml":
                scene = parse_scene(body.text, filename, catalogue=known(body.forces))
            else:
                scene = parse_scene_json(body.text, filename, known(body.forces))
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None
        return P.ParseResponse(scene=particles_only(scene, filename))

    @app.post("/api/export")
    async def export(body: P.ExportRequest) -> Response:
        return await in_pool(export_file, body)

    def export_file(body: P.ExportRequest) -> Response:
        scene = _scene_or_problems(body.scene, known(body.forces))
        media = "application/xml" if body.format == "xml" else "application/json"
        return Response(_file_text(scene, body.format), media_type=f"{media}; charset=utf-8",
                        headers={"Content-Disposition": f'attachment; filename="scene.{body.format}"'})

    @app.get("/api/code", response_model=P.CodeFilesResponse)
    def code_files() -> P.CodeFilesResponse:
        return P.CodeFilesResponse(files=need_workspace().names(CODE_SUFFIXES))

    @app.get("/api/code/{name:path}", response_model=P.CodeFile)
    async def get_code(name: str) -> P.CodeFile:
        return P.CodeFile(name=name, source=await in_pool(need_workspace().read_code, name))

    @app.put("/api/code/{name:path}", response_model=P.SaveResponse, response_model_exclude_none=True)
    async def put_code(name: str, body: P.CodeFile) -> P.SaveResponse:
        return await in_pool(save_code, name, body)

    def save_code(name: str, body: P.CodeFile) -> P.SaveResponse:
        w = need_workspace()
        if not name.lower().endswith(CODE_SUFFIXES):
            name += P.CODE_SUFFIX
        w.save_code(name, body.source, overwrite=body.overwrite)
        return P.SaveResponse(name=name)

    @app.post("/api/mesh", response_model=P.MeshResponse)
    async def make_mesh(request: Request) -> Response:
        try:
            body = await request.json()
        except (ValueError, RecursionError):
            raise ApiError(400, [_problem("the request body is not JSON")]) from None
        cancel = threading.Event()

        def work() -> bytes:
            with mesh.cancel_when(cancel):
                scene = body_scene(parse_request(body), max_particles=max_particles)
                return P.MeshResponse(scene=scene).model_dump_json().encode("utf-8")

        try:
            data = await _unless_client_leaves(request, work, mesh_threads, cancel)
        except SceneError as exc:
            raise ApiError(422, exc.problems) from None
        except (mesh.Cancelled, _ClientGone):
            return Response(status_code=499)  # nobody is listening; the work was stopped
        return Response(data, media_type="application/json")

    @app.websocket(P.WS_PATH)
    async def websocket(sock: WebSocket) -> None:
        await sock.accept()
        session = Session(sock.send_text, sock.send_bytes, builtins, pool, exercises)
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
