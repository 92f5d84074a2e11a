"""fosssim serve: the web app (player, scene builder, plots) on a local server."""

from __future__ import annotations

import argparse
import errno
import socket
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fosssim.sandbox import Limits

NAME = "serve"
HELP = "open the simulator in the browser"
DESCRIPTION = """Start a local web server and open the simulator in the browser: a gallery
of demo scenes (the first one plays at once), the scene builder, the player and plots,
and the code editor. With a folder, its .xml and .json scenes and .py modules are listed
too, and saving writes back there. Users' code runs in sandboxed worker processes; the
server says at start which protections this machine gives them."""
EXAMPLES = """examples:
  fosssim serve                      # the demos, on http://127.0.0.1:8765/
  fosssim serve my-scenes/           # also the scenes in my-scenes/ (saved back there)
  fosssim serve --port 9000 --no-browser
  fosssim serve --exercises my-exercises/   # my exercises beside the shipped ones
"""

DEFAULT_PORT = 8765
_TRIES = 10  # ports tried after the default one when it is busy


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("workspace", nargs="?", metavar="WORKSPACE_DIR",
                   help="a folder of .xml/.json scenes to list and save into")
    p.add_argument("--port", type=int, default=None,
                   help=f"port to listen on (default {DEFAULT_PORT}, or the next free one)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--spare-workers", type=int, default=2, metavar="N",
                   help="sandboxed workers kept started for users' code (default 2)")
    p.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                   help="wall time users' code may take for one request (default 10)")
    p.add_argument("--memory-limit", type=int, default=None, metavar="MIB",
                   help="memory of one worker, in MiB (default 2048)")
    p.add_argument("--max-body", type=int, default=None, metavar="MIB",
                   help="largest request body (a scene to save, parse or export), in MiB "
                   "(default 40)")
    p.add_argument("--exercises", action="append", default=[], metavar="DIR",
                   help="a folder of exercises (or one exercise folder) to offer beside the "
                   "shipped ones; may be given more than once")
    p.add_argument("--max-particles", type=int, default=None, metavar="N",
                   help="largest elastic body the scene builder's mesher makes (default 50,000)")


def _bind(host: str, port: int) -> socket.socket:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except BaseException:
        sock.close()
        raise
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def _listen(host: str, port: int | None) -> socket.socket:
    """A listening socket on ``port``, or on the first free one from the default port."""
    from fosssim.cli.common import CliError
    ports = [port] if port is not None else range(DEFAULT_PORT, DEFAULT_PORT + _TRIES + 1)
    last: OSError | None = None
    for p in ports:
        try:
            return _bind(host, p)
        except OSError as exc:
            last = exc
            if exc.errno != errno.EADDRINUSE:
                break
    assert last is not None
    if last.errno == errno.EADDRINUSE:
        if port is not None:
            raise CliError(f"port {port} is in use (another fosssim serve?); choose another "
                           "with --port, or stop what is using it")
        raise CliError(f"ports {DEFAULT_PORT}-{DEFAULT_PORT + _TRIES} are all in use; "
                       "choose one with --port")
    raise CliError(f"cannot listen on {host}:{ports[0]}: {last.strerror or last}")


def main(args: argparse.Namespace) -> int:
    import uvicorn
    from threadpoolctl import threadpool_limits

    from fosssim.cli.common import CliError
    from fosssim.server.app import STATIC_DIR, create_app

    workspace = None
    if args.workspace is not None:
        workspace = Path(args.workspace)
        if not workspace.exists():
            raise CliError(f"no such folder: {args.workspace}")
        if not workspace.is_dir():
            raise CliError(f"{args.workspace} is a file, not a folder: give the folder that "
                           "holds your scenes")
    exercise_dirs = _exercise_dirs(args.exercises)
    if args.port is not None and not 0 <= args.port <= 65535:
        raise CliError(f"--port must be between 0 and 65535, got {args.port}")
    request_limits = _request_limits(args)
    sock = _listen(args.host, args.port)
    port = sock.getsockname()[1]
    shown_host = f"[{args.host}]" if ":" in args.host else args.host
    if args.host in ("0.0.0.0", "::"):
        shown_host = "127.0.0.1"
    url = f"http://{shown_host}:{port}/"

    # One BLAS thread: each tab's simulation has its own thread already, and on a busy
    # machine OpenBLAS's own threads spin against them (a 20,000-long dot product
    # took 5-7 ms instead of 4 us on two loaded cores).
    threadpool_limits(1, user_api="blas")
    limits = _limits(args)
    app = create_app(workspace, limits=limits, spare_workers=args.spare_workers, prestart=True,
                     exercise_dirs=exercise_dirs, **request_limits)
    # Per-message deflate off: compressing float32 frames costs far more than it saves.
    # Scenes arrive as one JSON message: allow big ones (a 10,000-particle cloth is ~4 MB).
    config = uvicorn.Config(app, log_level="warning", ws_per_message_deflate=False,
                            ws_max_size=256 * 2**20, lifespan="on")
    server = uvicorn.Server(config)
    if not (STATIC_DIR / "index.html").is_file():
        print(f"fosssim: warning: the front end is not built ({STATIC_DIR} is missing); "
              "run 'pip install -e .' to build it", file=sys.stderr)
    where = f", workspace {workspace.resolve()}" if workspace is not None else ", demo gallery"
    print(f"fosssim: serving {url}{where} (Ctrl-C stops)", flush=True)
    _report_sandbox()
    if not args.no_browser:
        threading.Thread(target=_open_when_ready, args=(server, url), daemon=True).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    return 0


def _exercise_dirs(dirs: list[str]) -> list[Path]:
    """The --exercises folders, each checked to be a folder that holds exercises."""
    from fosssim.cli.common import CliError
    from fosssim.exercises import ExerciseError, find_exercises
    out = []
    for d in dirs:
        path = Path(d)
        if not path.is_dir():
            raise CliError(f"--exercises {d}: " + ("is a file, not a folder of exercises"
                                                  if path.exists() else "no such folder"))
        out.append(path)
    try:
        find_exercises(out)  # a broken exercise folder is said now, not at the first page load
    except ExerciseError as exc:
        raise CliError(f"--exercises: {exc}") from None
    return out


def _limits(args: argparse.Namespace) -> Limits:
    from fosssim.cli.common import CliError
    from fosssim.sandbox import Limits
    changes: dict[str, object] = {}
    if args.spare_workers < 0 or args.spare_workers > 64:
        raise CliError(f"--spare-workers must be between 0 and 64, got {args.spare_workers}")
    if args.time_limit is not None:
        if not 0 < args.time_limit <= 3600:
            raise CliError(f"--time-limit must be between 0 and 3600 s, got {args.time_limit}")
        changes["call_seconds"] = args.time_limit
    if args.memory_limit is not None:
        if not 256 <= args.memory_limit <= 1 << 20:
            raise CliError(f"--memory-limit must be at least 256 MiB, got {args.memory_limit}")
        changes["memory_bytes"] = args.memory_limit << 20
    return Limits(**changes)  # type: ignore[arg-type]


def _request_limits(args: argparse.Namespace) -> dict[str, int]:
    """create_app's bounds on one request, from --max-body and --max-particles."""
    from fosssim.cli.common import CliError
    out: dict[str, int] = {}
    if args.max_body is not None:
        if not 1 <= args.max_body <= 4096:
            raise CliError(f"--max-body must be between 1 and 4096 MiB, got {args.max_body}")
        out["max_body"] = args.max_body << 20
    if args.max_particles is not None:
        if args.max_particles < 1:
            raise CliError(f"--max-particles must be at least 1, got {args.max_particles}")
        out["max_particles"] = args.max_particles
    return out


def _report_sandbox() -> None:
    from fosssim.sandbox import describe
    layers, missing = describe()
    print("fosssim: users' code runs sandboxed: " + "; ".join(layers), flush=True)
    for m in missing:
        print(f"fosssim: warning: sandbox without {m}", file=sys.stderr, flush=True)


def _open_when_ready(server: object, url: str) -> None:
    import webbrowser
    for _ in range(200):
        if getattr(server, "started", False):
            break
        time.sleep(0.05)
    try:
        if not webbrowser.open(url):
            print(f"fosssim: open {url} in your browser", file=sys.stderr)
    except Exception:
        print(f"fosssim: open {url} in your browser", file=sys.stderr)
