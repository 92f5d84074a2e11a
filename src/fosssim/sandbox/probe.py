"""What this machine allows a sandbox to use, found out once at start.

``fosssim serve`` prints :func:`describe`'s lines, and the page shows them: the
protections in force, and for each one the machine cannot give, what is used
instead (on macOS, say, neither seccomp nor bubblewrap exists).
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass

__all__ = ["Capabilities", "probe", "describe"]


@dataclass(frozen=True)
class Capabilities:
    linux: bool
    root: bool
    bwrap: str | None = None
    """The bubblewrap binary, if it starts a sandbox here."""
    bwrap_problem: str = ""
    seccomp: bool = False
    seccomp_problem: str = ""


def _bwrap_works(path: str, root: bool) -> str:
    """'' if bubblewrap can start a process in new namespaces here, else why not."""
    argv = [path, "--unshare-all", "--die-with-parent", "--ro-bind", "/", "/", "--proc", "/proc",
            "--dev", "/dev"]
    if not root:
        argv += ["--unshare-user"]
    argv += ["--", sys.executable, "-c", "pass"]
    try:
        r = subprocess.run(argv, capture_output=True, timeout=20, check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return str(exc)
    if r.returncode != 0:
        return (r.stderr.decode("utf-8", "replace").strip().splitlines() or ["failed"])[-1]
    return ""


def _seccomp_works() -> str:
    try:
        import pyseccomp  # noqa: F401

        pyseccomp.SyscallFilter(defaction=pyseccomp.ALLOW)
    except Exception as exc:  # noqa: BLE001 - a missing library shows as several errors
        return f"{type(exc).__name__}: {exc}"
    return ""


@functools.cache
def probe() -> Capabilities:
    linux = sys.platform.startswith("linux")
    root = hasattr(os, "geteuid") and os.geteuid() == 0
    if not linux:
        return Capabilities(linux=False, root=root,
                            bwrap_problem="not Linux", seccomp_problem="not Linux")
    path = shutil.which("bwrap")
    problem = "bubblewrap (bwrap) is not installed" if path is None else _bwrap_works(path, root)
    sec = _seccomp_works()
    return Capabilities(linux=True, root=root, bwrap=path if not problem else None,
                        bwrap_problem=problem, seccomp=not sec, seccomp_problem=sec)


def describe(caps: Capabilities | None = None) -> tuple[list[str], list[str]]:
    """(the protections in force, the missing ones with what stands in for them)."""
    c = caps or probe()
    layers = ["a separate worker process per run; the server never imports users' code",
              "wall-time limit per request, enforced by the server (the worker is killed)",
              "resource limits: CPU time, memory, file size, open files"]
    missing: list[str] = []
    if c.bwrap:
        layers.append("bubblewrap: no network, own process ids, a file system of only Python, "
                      "fosssim and its own temporary folder")
    else:
        missing.append(f"bubblewrap: {c.bwrap_problem}; instead the worker "
                       + ("unshares its network and file system itself (as root)" if c.root
                          else "shares the machine's network and file system"))
    if c.root:
        layers.append("runs as the unprivileged user nobody, with its temporary folder as root")
    else:
        layers.append("runs as the server's own user (the server is not root)")
    if c.seccomp:
        layers.append("seccomp filter: no new processes, sockets, exec or signals to others")
    else:
        missing.append(f"seccomp: {c.seccomp_problem}; instead Python's audit hooks refuse "
                       "processes, sockets and files (a guard against mistakes, not attacks)")
    return layers, missing
