"""Worker processes, from the parent's side: starting them (pre-started, in a pool),
asking them things under a deadline, and telling why one ended.

The parent never trusts what a worker says: messages are JSON of bounded size
(:mod:`.wire`), and a worker that does not answer in time, or answers nonsense,
is killed. A worker serves one user's module; it is killed when that run ends
and a fresh one takes its place in the pool.
"""

from __future__ import annotations

import logging
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import deque
from pathlib import Path
from typing import Any

from fosssim import kernels
from fosssim.sandbox import wire
from fosssim.sandbox.limits import NOBODY, Limits
from fosssim.sandbox.probe import Capabilities, probe

__all__ = ["WorkerProcess", "WorkerPool", "WorkerGone", "worker_pids"]

log = logging.getLogger("fosssim.sandbox")
WORKER_MODULE = "fosssim.sandbox.worker"
_READY_SECONDS = 120.0  # importing numpy on a machine loaded by many starting workers
# The worker's folder, as the parent walks it (after each request, and while one runs):
# more entries or deeper nesting than this is a limit hit, so that the walk is always
# whole and quick (a path too long to lstat, or a tree deeper than Python's recursion,
# must not hide files from the size check or break the clean-up).
MAX_ENTRIES = 10_000
MAX_DEPTH = 32
_WATCH_SECONDS = 0.25
_DIR_FLAGS = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW
# JSON an answer may hold beyond what the request itself sent (a loaded scene comes back
# with its defaults filled in; output, tracebacks and force descriptions are small).
_REPLY_JSON = 16 << 20


class WorkerGone(Exception):
    """The worker ended or was ended; ``problem`` says why (``CodeProblem`` fields)."""

    def __init__(self, problem: dict[str, Any]):
        super().__init__(problem["message"])
        self.problem = problem


def _problem(message: str, limit: str | None) -> dict[str, Any]:
    return {"message": message, "line": None, "column": None, "traceback": [], "limit": limit,
            "during": ""}


def _mib(n: int) -> str:
    return f"{n / (1 << 20):g} MiB"


def _env() -> dict[str, str]:
    env = {"PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
           "PYTHONDONTWRITEBYTECODE": "1", "PYTHONNOUSERSITE": "1",
           "PYTHONUNBUFFERED": "1"}
    # Kept: which OpenBLAS kernel is safe on this processor, and where a test put fosssim.
    for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        if k in os.environ:
            env[k] = os.environ[k]
    if _pythonpath():
        env["PYTHONPATH"] = os.pathsep.join(_pythonpath())
    return env


def _pythonpath() -> list[str]:
    """$PYTHONPATH's entries made absolute: the worker starts in another folder, where a
    relative entry (``PYTHONPATH=src``) would name nothing, and bubblewrap mounts by path."""
    return [os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]


def hard_seconds(seconds: float) -> float:
    """When the parent kills a request of ``seconds``: the worker's own deadline comes first
    (it tells the user's line); this one is for code that does not give control back."""
    return seconds + max(1.0, 0.1 * seconds)


def folder_usage(root: str) -> tuple[int, int, bool]:
    """(bytes, entries, whether the walk stopped at a limit) of the folder ``root``.

    Without recursion and through directory descriptors: no symlink is followed, a long
    path never fails, and nothing is skipped. Stops at MAX_ENTRIES entries or MAX_DEPTH
    levels (the third value is then True): what is past them cannot be counted cheaply.
    """
    total = entries = 0
    try:
        top = os.open(root, _DIR_FLAGS)
    except OSError:
        return 0, 0, False
    stack: list[tuple[int, Any]] = [(top, os.scandir(top))]
    try:
        while stack:
            fd, it = stack[-1]
            entry = next(it, None)
            if entry is None:
                it.close()
                os.close(fd)
                stack.pop()
                continue
            entries += 1
            if entries > MAX_ENTRIES:
                return total, entries, True
            try:
                st = entry.stat(follow_symlinks=False)
            except OSError:
                continue
            total += st.st_size
            if entry.is_dir(follow_symlinks=False):
                if len(stack) >= MAX_DEPTH:
                    return total, entries, True
                try:
                    sub = os.open(entry.name, _DIR_FLAGS, dir_fd=fd)
                except OSError:  # replaced meanwhile, or unreadable: counted by its size
                    continue
                try:
                    stack.append((sub, os.scandir(sub)))
                except OSError:
                    os.close(sub)
    finally:
        for fd, it in stack:
            it.close()
            os.close(fd)
    return total, entries, False


def remove_tree(root: str) -> None:
    """Delete the folder ``root`` and everything in it, of any depth, following no symlink.

    Each folder's subfolders are first moved up into ``root``, so nesting never grows past
    two levels and nothing recurses (``shutil.rmtree`` recurses: a tree a few thousand
    folders deep made it raise RecursionError and leave everything behind).
    """
    try:
        top = os.open(root, _DIR_FLAGS)
    except OSError:
        return
    moved = 0
    try:
        while True:
            with os.scandir(top) as it:
                names = [(e.name, e.is_dir(follow_symlinks=False)) for e in it]
            if not names:
                break
            progress = False
            for name, is_dir in names:
                try:
                    if not is_dir:
                        os.unlink(name, dir_fd=top)
                        progress = True
                        continue
                    os.chmod(name, 0o700, dir_fd=top)  # the code may have taken our rights
                    sub = os.open(name, _DIR_FLAGS, dir_fd=top)
                    try:
                        with os.scandir(sub) as it:
                            inner = [(e.name, e.is_dir(follow_symlinks=False)) for e in it]
                        for child, child_is_dir in inner:
                            if child_is_dir:
                                moved += 1
                                os.rename(child, f".fosssim-rm-{moved}", src_dir_fd=sub,
                                          dst_dir_fd=top)
                            else:
                                os.unlink(child, dir_fd=sub)
                    finally:
                        os.close(sub)
                    os.rmdir(name, dir_fd=top)
                    progress = True
                except OSError:
                    continue
            if not progress:
                log.warning("could not remove everything in %s", root)
                break
    finally:
        os.close(top)
    try:
        os.rmdir(root)
    except OSError:
        pass


def _bwrap_argv(caps: Capabilities, tmpdir: str) -> list[str]:
    """bubblewrap's arguments: new namespaces, and a file system of only what Python needs."""
    import fosssim
    assert caps.bwrap is not None
    argv = [caps.bwrap, "--die-with-parent", "--new-session",
            "--unshare-net", "--unshare-pid", "--unshare-ipc", "--unshare-uts",
            "--unshare-cgroup-try"]
    if caps.root:
        # Real root, so that the worker can make its folder its root and become nobody.
        argv += ["--cap-add", "CAP_SYS_CHROOT", "--cap-add", "CAP_SETUID",
                 "--cap-add", "CAP_SETGID"]
    else:
        argv += ["--unshare-user"]
    ro: list[str] = []
    for p in ("/usr", "/bin", "/sbin", "/lib", "/lib64", "/lib32", "/libx32", "/etc/ld.so.cache"):
        if os.path.exists(p):
            ro.append(p)
    for p in {sys.prefix, sys.base_prefix, sys.exec_prefix,
              str(Path(fosssim.__file__).resolve().parent),
              *_pythonpath()}:
        if p and os.path.exists(p) and not any(p == r or p.startswith(r + "/") for r in ro):
            ro.append(p)
    for p in sorted(ro):
        kind = "--ro-bind" if not os.path.islink(p) else "--symlink"
        if kind == "--symlink":
            argv += [kind, os.readlink(p), p]
        else:
            argv += [kind, p, p]
    # The worker's folder appears as /tmp, unless Python or fosssim live under /tmp (a
    # virtual environment or a checkout there): mounted over them, it would hide them.
    inside = next(d for d in ("/tmp", "/sandbox", "/sandbox-" + os.urandom(4).hex())
                  if not any(r == d or r.startswith(d + "/") for r in ro))
    argv += ["--bind", tmpdir, inside, "--proc", "/proc", "--dev", "/dev", "--chdir", inside]
    return argv


class WorkerProcess:
    """The parent's handle on one worker process."""

    def __init__(self, limits: Limits, caps: Capabilities):
        self.limits = limits
        self.caps = caps
        self.tmpdir = tempfile.mkdtemp(prefix="fosssim-worker-")
        if caps.root:
            os.chown(self.tmpdir, NOBODY, NOBODY)  # the worker writes here as nobody
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        self._stderr = open(os.path.join(tempfile.gettempdir(),
                                         f"{os.path.basename(self.tmpdir)}.log"), "w+b")
        argv = [sys.executable, "-m", WORKER_MODULE, str(to_child_r), str(from_child_w)]
        if caps.bwrap:
            argv = _bwrap_argv(caps, self.tmpdir) + ["--"] + argv
        self.proc = subprocess.Popen(argv, pass_fds=(to_child_r, from_child_w), cwd=self.tmpdir,
                                     env=_env(), stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=self._stderr,
                                     start_new_session=True)
        os.close(to_child_r)
        os.close(from_child_w)
        os.set_blocking(self._to_child, False)  # written with a deadline (wire.send)
        self.ready = False
        self.pid: int | None = None  # the worker's own pid, in its namespace
        self.killed_for: dict[str, Any] | None = None
        self.busy_since: float | None = None
        """``time.monotonic()`` when the request in progress was sent (None: idle)."""
        self._lock = threading.Lock()  # held by the one request in progress
        self._cleanup_pending = False
        self._cleaned = False

    # --- talking ---------------------------------------------------------------------
    def wait_ready(self, timeout: float = _READY_SECONDS) -> None:
        if self.ready:
            return
        try:
            msg, _ = wire.receive(self._from_child, time.monotonic() + timeout)
        except wire.WireError as exc:
            self.kill()
            raise WorkerGone(_problem(f"the sandbox's worker did not start: {exc}. "
                                      + self._start_log(), "crash")) from None
        if msg.get("type") != "ready":
            self.kill()
            raise WorkerGone(_problem("the sandbox's worker did not start", "crash"))
        self.ready = True
        self.pid = msg.get("pid")

    def _start_log(self) -> str:
        try:
            self._stderr.seek(0)
            text = self._stderr.read()[-2000:].decode("utf-8", "replace").strip()
        except (OSError, ValueError):
            text = ""
        return f"It said: {text}" if text else ""

    def request(self, message: dict[str, Any], timeout: float | None = None, *,
                max_binary: int = wire.MAX_BINARY) -> tuple[dict[str, Any], bytes]:
        """Send ``message``; the answer, or WorkerGone (the worker is then dead).

        ``max_binary``: the most bytes of frames the answer may carry (the caller knows how
        many frames of what size it asked for); more is an answer that makes no sense.
        """
        with self._lock:
            try:
                return self._request(message, timeout, max_binary)
            finally:
                self.busy_since = None
                if self._cleanup_pending:  # killed from another thread meanwhile
                    self._cleanup()

    def _request(self, message: dict[str, Any], timeout: float | None,
                 max_binary: int) -> tuple[dict[str, Any], bytes]:
        """The body of :meth:`request`, under its lock."""
        if self.proc.poll() is not None or self.killed_for is not None:
            raise WorkerGone(self.why_gone())
        seconds = self.limits.call_seconds if timeout is None else timeout
        try:
            self.busy_since = time.monotonic()
            deadline = self.busy_since + hard_seconds(seconds)
            sent = wire.send(self._to_child, message, deadline=deadline)
            reply, payload = wire.receive(self._from_child, deadline,
                                          max_json=_REPLY_JSON + 4 * sent, max_binary=max_binary)
        except wire.WireTimeout:
            self.kill(_problem(f"time: the code ran for more than {seconds:g} s without "
                               "finishing (an endless loop?); the sandbox stopped it", "time"))
            raise WorkerGone(self.why_gone()) from None
        except wire.WireError as exc:
            if isinstance(exc, wire.WireClosed):
                try:  # a closed pipe is a worker that is ending: learn how it ended
                    self.proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    pass
            if self.proc.poll() is None and self.killed_for is None:
                self.kill(_problem(f"crash: the worker sent something that is not an "
                                   f"answer ({exc})", "crash"))
            self.why_gone()
            self.kill()
            raise WorkerGone(self.why_gone()) from None
        self._check_folder()
        return reply, payload

    def folder_problem(self) -> dict[str, Any] | None:
        """The limit the worker's folder is over, if any (the folder is walked whole)."""
        total, entries, stopped = folder_usage(self.tmpdir)
        if stopped:
            return _problem(f"files: the code's folder holds more than {MAX_ENTRIES} files "
                            f"and folders, or folders nested more than {MAX_DEPTH} deep",
                            "files")
        if total > self.limits.folder_bytes:
            return _problem(f"file size: the code's files take {_mib(total)}, more than the "
                            f"{_mib(self.limits.folder_bytes)} its folder may hold", "file size")
        return None

    def _check_folder(self) -> None:
        problem = self.folder_problem()
        if problem is not None:
            self.kill(problem)
            raise WorkerGone(self.why_gone())

    def terminate(self, reason: dict[str, Any]) -> None:
        """End the process now, from any thread; the thread of the request in progress
        (which then reads the end of the pipe) tells ``reason`` and cleans up."""
        if self.killed_for is None:
            self.killed_for = reason
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                self.proc.kill()

    # --- ending ----------------------------------------------------------------------
    def kill(self, reason: dict[str, Any] | None = None) -> None:
        """End the worker; ``reason`` is what :meth:`why_gone` will say."""
        if self.killed_for is None:
            if reason is not None:
                self.killed_for = reason
            elif self.proc.poll() is not None:
                self.why_gone()  # it ended by itself: keep why, before the kill below
            else:
                self.killed_for = _problem("the run was closed", None)
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                self.proc.kill()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:  # pragma: no cover - SIGKILL is not refused
            log.warning("worker %d did not end", self.proc.pid)
        # The pipes are closed only by the thread that uses them: closed under a request
        # in progress in another thread, their numbers could be reused by the next worker's
        # pipes, and that request would read another session's answers.
        if self._lock.acquire(blocking=False):
            try:
                self._cleanup()
            finally:
                self._lock.release()
        else:
            self._cleanup_pending = True

    def _cleanup(self) -> None:
        """Close the pipes, delete the folder and the log (once; the process is dead)."""
        if self._cleaned:
            return
        self._cleaned = True
        for fd in (self._to_child, self._from_child):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._to_child = self._from_child = -1
        remove_tree(self.tmpdir)
        try:
            self._stderr.close()
            os.unlink(self._stderr.name)
        except OSError:
            pass

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None and self.killed_for is None

    def why_gone(self) -> dict[str, Any]:
        """Why the worker is not there any more, in the page's words."""
        if self.killed_for is not None:
            return self.killed_for
        rc = self.proc.poll()
        if rc is None:
            return _problem("the worker stopped answering", "crash")
        sig = -rc if rc < 0 else (rc - 128 if self.caps.bwrap and rc > 128 else 0)
        if sig == signal.SIGXCPU:
            p = _problem(f"time: the code used more than {self.limits.cpu_seconds} s of CPU "
                         "time, the sandbox's limit", "time")
        elif sig == signal.SIGKILL:
            p = _problem(f"memory: the worker was killed, most likely for using more memory "
                         f"than the machine could give (limit {_mib(self.limits.memory_bytes)})",
                         "memory")
        elif sig == signal.SIGXFSZ:
            p = _problem(f"file size: the code wrote a file larger than "
                         f"{_mib(self.limits.file_bytes)}", "file size")
        elif sig:
            name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else str(sig)
            p = _problem(f"crash: the worker died of {name} (the code crashed Python, e.g. "
                         "through ctypes or a bad memory access)", "crash")
        else:
            p = _problem(f"crash: the worker ended with exit status {rc} (the code ended the "
                         "process, e.g. with os._exit)", "crash")
        self.killed_for = p
        return p


class WorkerPool:
    """Pre-started workers (numpy and fosssim imported), so that Run answers quickly."""

    def __init__(self, spare: int = 2, limits: Limits | None = None,
                 caps: Capabilities | None = None):
        self.limits = limits or Limits()
        self.caps = caps or probe()
        self.spare_count = spare
        self._spare: deque[WorkerProcess] = deque()
        self._lock = threading.Lock()
        self.live: set[WorkerProcess] = set()
        self.closed = False
        # Fills the compiled kernels' disk cache (once a process), so that every worker,
        # which sees the package read-only, loads them instead of compiling them.
        kernels.warm()
        self._fill()
        threading.Thread(target=self._watch, name="fosssim-sandbox-watch", daemon=True).start()

    def _watch(self) -> None:
        """Walk the folders of workers busy with a request, a few times a second.

        The check after each request bounds what a folder keeps; this bounds what a single
        long request can write before it (else ``call_seconds`` of writing at disk speed,
        gigabytes, in files each under the size limit).
        """
        while not self.closed:
            time.sleep(_WATCH_SECONDS)
            with self._lock:
                busy = [w for w in self.live if w.busy_since is not None]
            for w in busy:
                try:
                    problem = w.folder_problem() if w.alive else None
                    if problem is not None:
                        w.terminate(problem)
                except Exception:  # noqa: BLE001 - a folder being deleted meanwhile
                    log.debug("watching a worker's folder failed", exc_info=True)

    def _start(self) -> WorkerProcess:
        w = WorkerProcess(self.limits, self.caps)
        with self._lock:
            self.live.add(w)
        return w

    def _fill(self) -> None:
        while not self.closed:
            with self._lock:
                if len(self._spare) >= self.spare_count:
                    return
            w = self._start()
            with self._lock:
                self._spare.append(w)

    def acquire(self) -> WorkerProcess:
        """A worker ready for a ``start`` (waits for its imports if it is still starting)."""
        with self._lock:
            w = self._spare.popleft() if self._spare else None
        if w is None or not w.alive:
            if w is not None:
                self.release(w)
            w = self._start()
        self._fill()
        # No user code has run in it yet: a worker lost while importing is the machine's
        # hiccup (a start-up killed under load), so a fresh one gets one more chance.
        for last in (False, True):
            try:
                w.wait_ready()
                return w
            except WorkerGone as exc:
                self.release(w)
                if last:
                    raise
                log.warning("a sandbox worker ended while starting (%s); starting another",
                            exc.problem.get("message", exc))
                w = self._start()
        raise AssertionError("unreachable")

    def release(self, w: WorkerProcess) -> None:
        w.kill()
        with self._lock:
            self.live.discard(w)

    def close(self) -> None:
        self.closed = True
        with self._lock:
            workers = list(self.live)
            self._spare.clear()
        for w in workers:
            try:
                self.release(w)
            except Exception:  # noqa: BLE001 - one worker's clean-up must not spare the others
                log.exception("ending a worker failed")


def worker_pids() -> list[int]:
    """Every process on the machine running a worker (for tests: none may be left)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{d}/cmdline").read_bytes()
        except OSError:
            continue
        if WORKER_MODULE.encode() in cmd:
            out.append(int(d))
    return out
