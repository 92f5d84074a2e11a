"""Build hook: build the web front end (npm ci && npm run build in web/) into the package.

Runs for wheels and editable installs. The built files land in
``src/fosssim/server/static/`` (git-ignored), where ``fosssim serve`` finds them
in an editable install, and are added to the wheel from there.

FOSSSIM_SKIP_WEB_BUILD=1 skips the build (the package then serves a page saying
the front end is not built).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

STATIC_REL = "src/fosssim/server/static"


class WebBuildError(RuntimeError):
    pass


def _npm() -> str:
    npm = shutil.which("npm")
    if npm is None:
        raise WebBuildError(
            "building fosssim needs npm (Node.js 20 or newer) to build the web front end, and "
            "npm was not found on PATH. Install Node.js and npm (Debian: apt-get install nodejs "
            "npm), or set FOSSSIM_SKIP_WEB_BUILD=1 to install without the web app.")
    return npm


def _run(cmd: list[str], cwd: Path) -> None:
    print(f"fosssim build: {' '.join(Path(cmd[0]).name if i == 0 else c for i, c in enumerate(cmd))}"
          f" (in {cwd.name}/)", flush=True)
    result = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    if result.returncode != 0:
        raise WebBuildError(f"'{' '.join(cmd[1:])}' failed in {cwd} (exit {result.returncode}):\n"
                            + result.stdout[-4000:])


def _deps_current(web: Path) -> bool:
    """Whether node_modules was installed from the current package-lock.json."""
    marker = web / "node_modules" / ".package-lock.json"
    lock = web / "package-lock.json"
    return marker.is_file() and lock.is_file() and marker.stat().st_mtime >= lock.stat().st_mtime


def build_web(root: Path) -> Path:
    """npm ci (when needed) and npm run build in ``root/web``; copy dist/ to the package."""
    web = root / "web"
    static = root / STATIC_REL
    if not (web / "package.json").is_file():
        if (static / "index.html").is_file():
            return static  # building from an sdist that carries the built files
        raise WebBuildError(f"{web}/package.json is missing: cannot build the web front end")
    npm = _npm()
    if not _deps_current(web):
        _run([npm, "ci", "--no-audit", "--no-fund"], web)
    _run([npm, "run", "build"], web)
    dist = web / "dist"
    if not (dist / "index.html").is_file():
        raise WebBuildError(f"'npm run build' left no {dist}/index.html")
    tmp = static.with_name(static.name + ".new")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(dist, tmp)
    shutil.rmtree(static, ignore_errors=True)
    tmp.rename(static)
    return static


class CustomBuildHook(BuildHookInterface):
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        if os.environ.get("FOSSSIM_SKIP_WEB_BUILD") == "1":
            return
        try:
            static = build_web(Path(self.root))
        except WebBuildError as exc:
            # Said first and alone: a traceback from the build backend would bury it under
            # pip's own report.
            print(f"\nfosssim build: error: {exc}\n", file=sys.stderr, flush=True)
            raise SystemExit(1) from None
        if self.target_name == "wheel" and version != "editable":
            build_data["force_include"][str(static)] = "fosssim/server/static"
