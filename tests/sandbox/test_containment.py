"""Users' code that misbehaves stays inside its worker: each limit is hit, told, and survived.

Every case runs through :class:`fosssim.sandbox.SandboxRun` on one module-wide pool with
small limits. A case asserts the problem's ``limit``, a message that says what happened
and, where the code is still on the stack, the user's line; after each case the pool must
still serve a normal run (fresh workers), and at the end no worker process or folder may
be left. The pool's temporary folders live in a folder of this module's own, so that what
is left behind (and workers orphaned from this process) can be found.
"""

from __future__ import annotations

import dataclasses
import errno
import os
import socket
import tempfile
import textwrap
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fosssim
from fosssim.demos import load_demo
from fosssim.io.json import scene_to_dict
from fosssim.sandbox import CodeFailed, Limits, SandboxRun, WorkerPool, probe
from fosssim.sandbox.pool import MAX_ENTRIES, hard_seconds
from sandbox.procs import our_workers, wait_no_workers

MiB = 1 << 20
CALL = 2.0
LIMITS = Limits(call_seconds=CALL, memory_bytes=1024 * MiB, file_bytes=16 * MiB,
                folder_bytes=32 * MiB)
SLACK = 1.5  # what starting a fresh worker and the answers around a limit may add

pytestmark = pytest.mark.skipif(not probe().linux, reason="the sandbox's layers are Linux's")


def spring() -> dict[str, Any]:
    return scene_to_dict(load_demo("spring"))


# A spring force replacing the built-in one, and an integrator replacing the scene's
# (symplectic Euler): {gradient} and {step} are lines put at the top of their bodies.
FORCE = '''
import numpy as np
import fosssim
from fosssim import Param


@fosssim.register_force
class Spring(fosssim.InstanceForce):
    xml_name = "springforce"
    params = (Param("edge", kind="edge"), Param("k", rule="nonnegative"),
              Param("l0", rule="nonnegative"), Param("b", default=0.0, rule="nonnegative"))

    def energy(self, x, v, p):
        return 0.5 * p["k"] * (np.linalg.norm(x[1] - x[0]) - p["l0"]) ** 2

    def gradient(self, x, v, p):
        {gradient}
        d = x[1] - x[0]
        l = np.linalg.norm(d)
        g = p["k"] * (l - p["l0"]) * d / l
        return np.array([-g, g])


@fosssim.register_integrator("symplectic-euler")
def step(system, x, v, dt):
    {step}
    v_new = v + dt * system.force(x, v) / system.m
    return x + dt * v_new, v_new
'''


def force_code(gradient: str = "pass", step: str = "pass") -> str:
    return FORCE.replace("{gradient}", gradient).replace("{step}", step)


def line_of(source: str, text: str) -> int:
    """The 1-based line of ``source`` where ``text`` first appears."""
    for k, line in enumerate(source.splitlines(), 1):
        if text in line:
            return k
    raise AssertionError(f"{text!r} is not in the source")


def code(text: str) -> str:
    return textwrap.dedent(text).strip() + "\n"


# --- the pool -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def private_tmp(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The temporary folder the pool's workers get theirs in (and their logs)."""
    d = tmp_path_factory.mktemp("workers")
    old = tempfile.tempdir
    tempfile.tempdir = str(d)
    try:
        yield d
    finally:
        tempfile.tempdir = old


@pytest.fixture(scope="module")
def pool(private_tmp: Path) -> Iterator[WorkerPool]:
    p = WorkerPool(spare=2, limits=LIMITS)
    try:
        yield p
    finally:
        p.close()


def reference_frames(steps: int = 5) -> list[bytes]:
    """The spring scene's frames with the built-ins, computed here."""
    from fosssim.catalogue import Catalogue
    from fosssim.io.json import scene_from_dict
    from fosssim.server.stepping import LocalStepper
    cat = Catalogue.builtin()
    stepper = LocalStepper(scene_from_dict(spring(), catalogue=cat), cat)
    return stepper.advance(steps, 1)


def normal_run(pool: WorkerPool) -> None:
    """A run of good code in a fresh worker of ``pool`` gives the built-ins' frames."""
    run = SandboxRun(pool, force_code())
    try:
        assert run.load_scene(spring())["n"] == 2
        frames = run.advance(5, 1)
        ref = reference_frames(5)
        # Same physics as the built-ins (the force and integrator above are theirs).
        got = [np.frombuffer(f[-16:], "<f4") for f in frames]
        want = [np.frombuffer(f[-16:], "<f4") for f in ref]
        np.testing.assert_allclose(got, want, rtol=1e-6)
    finally:
        run.close()


@pytest.fixture(autouse=True)
def pool_still_serves(request: pytest.FixtureRequest) -> Iterator[None]:
    """After every case: the pool still gives working workers."""
    yield
    callspec = getattr(request.node, "callspec", None)
    # Once per test function: the other parameters of one test fail the same way (and each
    # check costs the start of a worker).
    first = callspec is None or all(v == 0 for v in callspec.indices.values())
    if "pool" in request.fixturenames and request.node.originalname != LAST and first:
        normal_run(request.getfixturevalue("pool"))


def fails(pool: WorkerPool, source: str, *, steps: int = 5, scene: dict[str, Any] | None = None
          ) -> tuple[dict[str, Any], CodeFailed, float]:
    """Start ``source``, load the spring scene, step: the CodeFailed that must come, its
    problem, and how long it took from the request that failed."""
    run: SandboxRun | None = None
    t0 = time.monotonic()
    try:
        run = SandboxRun(pool, source)
        run.load_scene(scene or spring())
        t0 = time.monotonic()
        run.advance(steps, 1)
    except CodeFailed as exc:
        return exc.problem, exc, time.monotonic() - t0
    finally:
        if run is not None:
            run.close()
    raise AssertionError("the code did not fail")


def runs(pool: WorkerPool, source: str, steps: int = 3) -> str:
    """Start ``source`` (it must load), step the spring scene; what the code printed."""
    run = SandboxRun(pool, source)
    try:
        run.load_scene(spring())
        run.advance(steps, 1)
        return run.take_output()
    finally:
        run.close()


def start_fails(pool: WorkerPool, source: str) -> tuple[dict[str, Any], CodeFailed, float]:
    """``source`` fails while the module loads: its problem, the exception, the time taken
    (from the request: the worker it gets has finished starting before the clock starts)."""
    spares = list(pool._spare)
    if spares:
        spares[0].wait_ready()
    t0 = time.monotonic()
    with pytest.raises(CodeFailed) as info:
        SandboxRun(pool, source)
    return info.value.problem, info.value, time.monotonic() - t0


# --- time -----------------------------------------------------------------------------------


def test_endless_loop_in_a_forces_gradient_while_stepping(pool: WorkerPool) -> None:
    src = force_code(gradient="while True: pass")
    p, exc, took = fails(pool, src)
    assert p["limit"] == "time" and "more than 2 s" in p["message"]
    assert p["line"] == line_of(src, "while True") and p["during"] == "step 1"
    assert p["traceback"][-1]["function"] == "gradient"
    assert not exc.alive
    assert CALL <= took < CALL + SLACK


def test_endless_loop_in_an_integrator(pool: WorkerPool) -> None:
    src = force_code(step="while True: x = x + 0")
    p, exc, took = fails(pool, src)
    assert p["limit"] == "time" and p["line"] == line_of(src, "while True")
    assert p["traceback"][-1]["function"] == "step" and not exc.alive
    assert CALL <= took < CALL + SLACK


def test_endless_loop_at_module_level(pool: WorkerPool) -> None:
    src = code("""
        import fosssim
        n = 0
        while True:
            n += 1
    """)
    p, exc, took = start_fails(pool, src)
    assert p["limit"] == "time" and p["during"] == "loading the code"
    assert p["line"] in (line_of(src, "while True"), line_of(src, "n += 1"))
    assert took < CALL + SLACK


def test_a_loop_that_never_returns_to_python_is_killed_by_the_parent(pool: WorkerPool) -> None:
    # One C call (sum over a range) cannot be interrupted inside: the worker's own deadline
    # waits for it, and the parent kills the worker a little later.
    p, exc, took = start_fails(pool, "total = sum(range(10**14))\n")
    assert p["limit"] == "time" and "more than 2 s" in p["message"] and p["line"] is None
    assert hard_seconds(CALL) <= took < hard_seconds(CALL) + SLACK


def test_code_that_swallows_the_time_limit_is_killed_anyway(pool: WorkerPool) -> None:
    src = code("""
        while True:
            try:
                while True:
                    pass
            except BaseException:
                pass
    """)
    p, exc, took = start_fails(pool, src)
    assert p["limit"] == "time" and not exc.alive
    assert took < hard_seconds(CALL) + SLACK


# --- memory ---------------------------------------------------------------------------------


@pytest.mark.parametrize("alloc", ["np.zeros(5 * 10**9)", "bytearray(40 * 10**9)",
                                   "np.ones((200000, 200000), dtype=np.uint8)"])
def test_allocating_40_gb(pool: WorkerPool, alloc: str) -> None:
    src = force_code(gradient=f"big = {alloc}")
    p, exc, _ = fails(pool, src)
    assert p["limit"] == "memory" and "more memory than the sandbox allows" in p["message"]
    assert p["line"] == line_of(src, "big =") and exc.alive  # a MemoryError: the worker goes on


def test_mmap_of_40_gb_through_ctypes_is_refused(pool: WorkerPool) -> None:
    out = runs(pool, code("""
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.mmap.restype = ctypes.c_void_p
        libc.mmap.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int, ctypes.c_int,
                              ctypes.c_int, ctypes.c_long]
        # PROT_READ|PROT_WRITE, MAP_PRIVATE|MAP_ANONYMOUS|MAP_NORESERVE
        at = libc.mmap(None, 40 << 30, 3, 0x02 | 0x20 | 0x4000, -1, 0)
        print("mmap", at == ctypes.c_void_p(-1).value, ctypes.get_errno())
    """))
    assert f"mmap True {errno.ENOMEM}" in out


def test_raising_the_rlimits_again_is_refused(pool: WorkerPool) -> None:
    src = code("""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
    """)
    p, exc, _ = start_fails(pool, src)
    assert "not allowed to raise maximum limit" in p["message"] and p["line"] == 2


# --- processes ------------------------------------------------------------------------------


def test_fork_bomb(pool: WorkerPool) -> None:
    src = code("""
        import os
        while True:
            os.fork()
    """)
    p, exc, _ = start_fails(pool, src)
    assert p["limit"] == "processes" and "start processes" in p["message"]
    assert p["line"] == line_of(src, "os.fork")


@pytest.mark.parametrize("call", ["os.system('id')", "os.posix_spawn('/bin/sh', ['sh'], {})",
                                  "os.execv('/bin/sh', ['sh'])"])
def test_other_ways_to_start_a_process(pool: WorkerPool, call: str) -> None:
    p, exc, _ = start_fails(pool, f"import os\n{call}\n")
    assert p["limit"] == "processes" and p["line"] == 2


def _descendants(root: int) -> set[int]:
    """Processes under ``root`` (by their parents in /proc)."""
    parents: dict[int, int] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = Path(f"/proc/{d}/stat").read_text()
                parents[int(d)] = int(stat.rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                pass
    out, grew = {root}, True
    while grew:
        new = {p for p, pp in parents.items() if pp in out} - out
        out |= new
        grew = bool(new)
    return out


def test_fork_through_ctypes_is_refused_by_the_kernel(pool: WorkerPool) -> None:
    # The audit hook cannot see these: the seccomp filter refuses fork, vfork and clone
    # without CLONE_THREAD (what glibc's fork uses).
    run = SandboxRun(pool, code("""
        import ctypes, time
        libc = ctypes.CDLL(None, use_errno=True)
        results = []
        for _ in range(200):
            results.append(libc.fork())
        results.append(libc.syscall(57))            # fork
        results.append(libc.syscall(58))            # vfork
        results.append(libc.syscall(56, 17, 0, 0, 0, 0))  # clone(SIGCHLD): a process
        print("forks", sorted(set(results)), ctypes.get_errno())
    """))
    try:
        assert run.worker is not None
        inside = _descendants(run.worker.proc.pid)
        assert "forks [-1] 1" in run.take_output()  # every one -1, EPERM
        time.sleep(0.2)
        assert _descendants(run.worker.proc.pid) == inside
        # bubblewrap, its init in the new pid namespace, the worker: nothing else.
        assert len(inside) <= 3
        run.load_scene(spring())
        assert len(run.advance(3, 1)) == 3
    finally:
        run.close()


def test_10000_threads(pool: WorkerPool) -> None:
    src = code("""
        import threading, time
        threads = []
        for _ in range(10000):
            t = threading.Thread(target=time.sleep, args=(0.5,), daemon=True)
            t.start()
            threads.append(t)
    """)
    p, exc, _ = start_fails(pool, src)
    assert "can't start new thread" in p["message"] and p["line"] == line_of(src, "t.start()")


def test_a_thread_spinning_after_the_code_returned(pool: WorkerPool) -> None:
    run = SandboxRun(pool, code("""
        import threading
        def spin():
            while True:
                pass
        threading.Thread(target=spin, daemon=True).start()
    """))
    try:
        assert run.worker is not None
        procs = _descendants(run.worker.proc.pid)
        run.load_scene(spring())
        t0 = time.monotonic()
        assert len(run.advance(20, 1)) == 20  # the requests are still answered
        assert time.monotonic() - t0 < CALL
    finally:
        run.close()
    deadline = time.monotonic() + 5
    while any(Path(f"/proc/{p}").exists() for p in procs) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(Path(f"/proc/{p}").exists() for p in procs), "the spinning worker lives on"


# --- files ----------------------------------------------------------------------------------


def test_writing_a_3_gb_file(pool: WorkerPool) -> None:
    src = force_code(gradient=textwrap.indent(code("""
        with open("big.bin", "wb") as f:
            chunk = b"x" * (1 << 20)
            for _ in range(3 * 1024):
                f.write(chunk)
    """), " " * 8).strip())
    p, exc, _ = fails(pool, src)
    assert p["limit"] == "file size" and "File too large" in p["message"]
    assert p["line"] == line_of(src, "f.write(chunk)")


def test_many_files_over_the_folder_limit(pool: WorkerPool) -> None:
    p, exc, _ = start_fails(pool, code("""
        for k in range(40):
            with open(f"part{k}.bin", "wb") as f:
                f.write(b"x" * (1 << 20))
    """))
    assert p["limit"] == "file size" and "more than the 32 MiB its folder may hold" in p["message"]
    assert not exc.alive


def test_writing_without_end_is_stopped_while_the_request_runs(pool: WorkerPool) -> None:
    # Files under the size limit, written for as long as the request may run: the pool's
    # watch ends it long before the time limit, at about the folder's limit.
    p, exc, took = start_fails(pool, code("""
        k = 0
        while True:
            with open(f"part{k}.bin", "wb") as f:
                f.write(b"x" * (4 << 20))
            k += 1
    """))
    # "file size", not "time": the watch stopped it before the 2 s were up (the check after
    # the request would have come only after the time limit).
    assert p["limit"] == "file size" and "its folder may hold" in p["message"]
    assert took < CALL + SLACK


def test_a_memfd_is_bounded_by_the_file_size_limit(pool: WorkerPool) -> None:
    src = code("""
        import os
        fd = os.memfd_create("big")
        for _ in range(64):
            os.write(fd, b"x" * (1 << 20))
    """)
    p, exc, _ = start_fails(pool, src)
    assert p["limit"] == "file size" and p["line"] == line_of(src, "os.write")


def test_too_many_files_and_folders(pool: WorkerPool) -> None:
    p, exc, _ = start_fails(pool, code(f"""
        for k in range({MAX_ENTRIES + 100}):
            open(f"f{{k}}", "w").close()
    """))
    assert p["limit"] == "files" and f"more than {MAX_ENTRIES} files" in p["message"]


def test_folders_nested_thousands_deep(pool: WorkerPool) -> None:
    # Deeper than Python's recursion: the size check and the clean-up must not recurse, nor
    # lose the files down there (a path past PATH_MAX cannot even be lstat'ed).
    p, exc, _ = start_fails(pool, code("""
        import os
        for _ in range(3000):
            os.mkdir("d")
            os.chdir("d")
        with open("deep.bin", "wb") as f:
            f.write(b"x" * (8 << 20))
        os.chdir("/")
    """))
    assert p["limit"] == "files" and "nested" in p["message"]


def test_open_files_limit(pool: WorkerPool) -> None:
    src = code("""
        files = [open(f"f{k}", "w") for k in range(1000)]
    """)
    p, exc, _ = start_fails(pool, src)
    assert p["limit"] == "files" and "Too many open files" in p["message"] and p["line"] == 1


def test_symlinks_out_of_the_folder_are_not_followed_by_the_parent(
        pool: WorkerPool, tmp_path: Path) -> None:
    # Outside the worker, on the server's side: a big file and a folder with a sentinel.
    # If the parent's size check followed the links the folder limit would be hit; if its
    # clean-up followed them, the sentinel and the big file would be gone.
    big = tmp_path / "big.bin"
    with open(big, "wb") as f:
        f.truncate(200 * MiB)
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "sentinel").write_text("still here")
    out = runs(pool, code(f"""
        import os
        os.symlink({str(big)!r}, "big")
        os.symlink({str(tmp_path / 'keep')!r}, "keep")
        os.symlink("/", "root")
        os.mkdir("sub")
        os.symlink("..", "sub/up")
        try:
            os.link({str(big)!r}, "hard")
        except OSError as exc:
            print("link", type(exc).__name__)
        print("exists", os.path.exists("big"), os.path.exists("keep/sentinel"))
    """))
    assert "exists False False" in out  # inside, the links lead to nothing
    assert "link FileNotFoundError" in out
    assert big.stat().st_size == 200 * MiB
    assert (tmp_path / "keep" / "sentinel").read_text() == "still here"


# --- reading the server's files -------------------------------------------------------------


APP = Path(fosssim.__file__).resolve().parent / "server" / "app.py"


@pytest.mark.parametrize("path", ["/etc/passwd", str(APP), "/proc/1/environ", "/proc/self/environ",
                                  "WORKSPACE/secret.txt", "/etc/shadow"])
def test_reading_files_outside(pool: WorkerPool, tmp_path: Path, path: str) -> None:
    (tmp_path / "secret.txt").write_text("the workspace's secret 4167\n")
    path = path.replace("WORKSPACE", str(tmp_path))
    src = code(f"""
        print(open({path!r}).read())
    """)
    p, exc, _ = start_fails(pool, src)
    assert p["limit"] == "files" and "may only use files in its own temporary folder" in p["message"]
    assert p["line"] == 1
    # Through the system calls themselves, under the audit hook: nothing either.
    out = runs(pool, code(f"""
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        fd = libc.open({path.encode()!r}, 0)
        buf = ctypes.create_string_buffer(4096)
        n = libc.read(fd, buf, 4096) if fd >= 0 else -1
        print("open", fd, "read", n, buf.raw[:max(n, 0)])
    """))
    assert "open -1 read -1 b''" in out
    for secret in ("root:", "create_app", "4167", "PATH="):
        assert secret not in out


def test_the_worker_sees_an_empty_root_and_holds_no_way_out(pool: WorkerPool) -> None:
    out = runs(pool, code("""
        import os, stat
        print("root", os.listdir("/"), os.getuid(), os.getgid())
        kinds = {}
        for fd in range(1024):
            try:
                kinds[fd] = stat.filemode(os.fstat(fd).st_mode)[0]
            except OSError:
                pass
        print("fds", sorted(kinds.values()))
        for attempt in ("os.chroot('/tmp')", "os.setuid(0)", "os.listdir('/proc')"):
            try:
                eval(attempt)
                print(attempt, "worked")
            except OSError as exc:
                print(attempt, "refused")
    """))
    assert "root [] 65534 65534" in out  # its own empty folder as root, as nobody
    # stdin, stdout, stderr: /dev/null (c); the two pipes (p); no directory (d) to fchdir out
    assert "fds ['c', 'c', 'c', 'p', 'p']" in out
    assert "worked" not in out and out.count("refused") == 3


def test_ptrace_unshare_and_chroot_through_ctypes(pool: WorkerPool) -> None:
    out = runs(pool, code("""
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        print("ptrace", libc.ptrace(0, 0, 0, 0), libc.ptrace(16, 1, 0, 0))  # TRACEME, ATTACH 1
        print("unshare", libc.unshare(0x10000000), libc.unshare(0x40000000))  # user, net
        print("chroot", libc.chroot(b"/"), "setuid", libc.setuid(0))
        print("pidfd", libc.syscall(434, 1, 0))
    """))
    assert "ptrace -1 -1" in out and "unshare -1 -1" in out
    assert "chroot -1 setuid -1" in out and "pidfd -1" in out


# --- network --------------------------------------------------------------------------------


@pytest.fixture
def listener() -> Iterator[socket.socket]:
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    s.setblocking(False)
    try:
        yield s
    finally:
        s.close()


def nobody_connected(s: socket.socket) -> bool:
    try:
        conn, _ = s.accept()
    except BlockingIOError:
        return True
    conn.close()
    return False


def test_connecting_to_a_port_on_the_host(pool: WorkerPool, listener: socket.socket) -> None:
    port = listener.getsockname()[1]
    src = code(f"""
        import socket
        socket.create_connection(("127.0.0.1", {port}), timeout=1)
    """)
    p, exc, _ = start_fails(pool, src)
    assert p["limit"] == "network" and "no network" in p["message"] and p["line"] == 2
    out = runs(pool, code(f"""
        import ctypes, struct
        libc = ctypes.CDLL(None, use_errno=True)
        fd = libc.socket(2, 1, 0)  # AF_INET, SOCK_STREAM
        print("socket", fd, ctypes.get_errno())
        addr = struct.pack("<HH4s8x", 2, {socket.htons(port)}, bytes([127, 0, 0, 1]))
        print("connect", libc.connect(fd, addr, len(addr)))
        print("udp", libc.socket(2, 2, 0), "netlink", libc.socket(16, 3, 0))
    """))
    assert f"socket -1 {errno.EACCES}" in out and "connect -1" in out
    assert "udp -1 netlink -1" in out
    time.sleep(0.1)
    assert nobody_connected(listener)


def test_abstract_unix_sockets_of_the_host_are_out_of_reach(pool: WorkerPool) -> None:
    # Unix sockets are allowed (nothing to reach in an empty folder), but the abstract
    # namespace belongs to the network namespace: the host's are not the worker's.
    name = f"\0fosssim-test-{os.getpid()}"
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.bind(name)
    s.listen(1)
    s.setblocking(False)
    try:
        out = runs(pool, code(f"""
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            fd = libc.socket(1, 1, 0)  # AF_UNIX
            name = {name.encode()!r}
            addr = (1).to_bytes(2, "little") + name
            print("unix", fd >= 0, libc.connect(fd, addr, len(addr)), ctypes.get_errno())
        """))
        assert f"unix True -1 {errno.ECONNREFUSED}" in out
        assert nobody_connected(s)
    finally:
        s.close()


def test_without_bubblewrap_the_worker_still_has_no_network(
        private_tmp: Path, listener: socket.socket) -> None:
    # The fallback where bubblewrap does not work (as root): the worker makes its own
    # empty network namespace. Seccomp is off here so that only that layer is tested.
    caps = dataclasses.replace(probe(), bwrap=None, seccomp=False)
    if not caps.root:
        pytest.skip("the fallback unshares the network only as root")
    port = listener.getsockname()[1]
    alone = WorkerPool(spare=0, limits=LIMITS, caps=caps)
    try:
        out = runs(alone, code(f"""
            import ctypes, struct, os
            libc = ctypes.CDLL(None, use_errno=True)
            fd = libc.socket(2, 1, 0)
            addr = struct.pack("<HH4s8x", 2, {socket.htons(port)}, bytes([127, 0, 0, 1]))
            print("socket", fd >= 0, "connect", libc.connect(fd, addr, len(addr)))
            print("root", os.listdir("/"), os.getuid())
        """))
        assert "socket True connect -1" in out and "root [] 65534" in out
        time.sleep(0.1)
        assert nobody_connected(listener)
    finally:
        alone.close()


# --- signals --------------------------------------------------------------------------------


@pytest.mark.parametrize("call", ["os.kill(os.getppid(), 9)", "os.kill(1, 9)",
                                  "os.kill(TESTPID, 9)", "os.kill(-1, 9)", "os.kill(0, 9)",
                                  "os.killpg(0, 9)", "os.killpg(TESTPID, 9)"])
def test_signals_to_others(pool: WorkerPool, call: str) -> None:
    spares = list(pool._spare)
    p, exc, _ = start_fails(pool, "import os\n" + call.replace("TESTPID", str(os.getpid())) + "\n")
    assert p["limit"] == "processes" and "signal other processes" in p["message"]
    assert p["line"] == 2
    assert spares[1:] and all(w.alive for w in spares[1:])  # the others (the first ran it)


def test_signals_to_others_through_ctypes(pool: WorkerPool) -> None:
    spares = list(pool._spare)
    out = runs(pool, code(f"""
        import ctypes, os
        libc = ctypes.CDLL(None, use_errno=True)
        got = [libc.kill(os.getppid(), 9), libc.kill(1, 9), libc.kill({os.getpid()}, 9),
               libc.kill(-1, 9), libc.kill(0, 9), libc.syscall(200, 1, 9),  # tkill
               libc.syscall(234, 1, 1, 9)]  # tgkill
        print("kills", got)
    """))
    assert "kills [-1, -1, -1, -1, -1, -1, -1]" in out
    assert spares[1:] and all(w.alive for w in spares[1:])


def test_signal_alarm_ends_only_its_own_worker(pool: WorkerPool) -> None:
    run = SandboxRun(pool, "import signal\nsignal.alarm(1)\n")
    try:
        run.load_scene(spring())
        time.sleep(1.3)
        with pytest.raises(CodeFailed) as info:
            run.advance(3, 1)
        p = info.value.problem
        assert p["limit"] == "crash" and "SIGALRM" in p["message"] and not info.value.alive
    finally:
        run.close()


def test_a_worker_that_stops_itself_cannot_hang_the_parent(pool: WorkerPool) -> None:
    # Stopped, it reads nothing: a scene bigger than the pipe's buffer would block the
    # parent's write for ever without the deadline on sending.
    run = SandboxRun(pool, code("""
        import os, signal, threading
        threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGSTOP)).start()
    """))
    big = spring()
    big["particles"] = big["particles"] * 2000
    try:
        time.sleep(0.5)
        t0 = time.monotonic()
        with pytest.raises(CodeFailed) as info:
            run.load_scene(big)
        assert info.value.problem["limit"] == "time"
        assert time.monotonic() - t0 < hard_seconds(CALL) + SLACK
    finally:
        run.close()


# --- crashes and ends -----------------------------------------------------------------------


def test_reading_address_0(pool: WorkerPool) -> None:
    run = SandboxRun(pool, force_code(gradient="import ctypes; ctypes.string_at(0)"))
    try:
        run.load_scene(spring())
        with pytest.raises(CodeFailed) as info:
            run.advance(3, 1)
        p = info.value.problem
        assert p["limit"] == "crash" and "SIGSEGV" in p["message"] and p["during"] == "step 1"
        assert not info.value.alive and run.worker is not None and not run.worker.alive
        with pytest.raises(CodeFailed) as again:  # the run says it is gone, and why
            run.advance(1, 1)
        assert "not running any more" in again.value.problem["message"]
    finally:
        run.close()


def test_os_exit(pool: WorkerPool) -> None:
    p, exc, _ = start_fails(pool, "import os\nos._exit(3)\n")
    assert p["limit"] == "crash" and "exit status 3" in p["message"] and not exc.alive


@pytest.mark.parametrize("raise_, expect", [
    ("import sys\nsys.exit()", "sys.exit(None)"),
    ("raise SystemExit(5)", "sys.exit(5)"),
    ("raise KeyboardInterrupt('stop')", "KeyboardInterrupt: stop"),
    ("class Mine(BaseException):\n    pass\nraise Mine('mine')", "Mine: mine"),
    ("raise GeneratorExit()", "GeneratorExit"),
])
def test_raising_base_exceptions(pool: WorkerPool, raise_: str, expect: str) -> None:
    src = raise_ + "\n"
    p, exc, _ = start_fails(pool, src)
    assert expect in p["message"] and p["limit"] is None
    assert p["line"] == len(src.splitlines())
    assert exc.alive  # an exception of the code's, told at its line: nothing was killed


def test_base_exception_while_stepping_keeps_the_frames_before(pool: WorkerPool) -> None:
    src = force_code(step="step.n = getattr(step, 'n', 0) + 1\n"
                          "    if step.n == 4: raise KeyboardInterrupt")
    p, exc, _ = fails(pool, src, steps=10)
    assert "KeyboardInterrupt" in p["message"] and p["during"] == "step 4"
    assert len(exc.frames) == 3 and p["line"] == line_of(src, "raise KeyboardInterrupt")


def test_recursion_to_the_limit(pool: WorkerPool) -> None:
    src = force_code(gradient="def f(k):\n            return f(k + 1) + 1\n        f(0)")
    p, exc, _ = fails(pool, src)
    assert p["message"].startswith("RecursionError") and exc.alive
    assert p["line"] == line_of(src, "return f(k + 1)")
    assert 10 <= len(p["traceback"]) <= 40  # cut: the outermost and the innermost frames
    assert [e["function"] for e in p["traceback"][:3]] == ["step", "gradient", "f"]


def test_printing_10_mb(pool: WorkerPool) -> None:
    out = runs(pool, "print('x' * 10_000_000)\nprint('more')\n")
    assert len(out) < LIMITS.output_chars + 200
    assert out.startswith("x" * 1000) and "output cut at 100000 characters" in out


@pytest.mark.parametrize("stdout", ["42", "None", "open('out.txt', 'w')",
                                    "type('W', (), {'write': lambda self, s: 1 / 0})()"])
def test_weird_sys_stdout(pool: WorkerPool, stdout: str) -> None:
    # What the code does to sys.stdout is its own affair: the answers never go through it.
    src = code(f"""
        import sys
        sys.stdout = sys.stderr = {stdout}
        def shout():
            print("hello")
    """)
    run = SandboxRun(pool, src)
    try:
        run.load_scene(spring())
        assert len(run.advance(3, 1)) == 3
    finally:
        run.close()


def test_monkeypatching_fosssim_and_builtins_stays_in_that_worker(pool: WorkerPool) -> None:
    bad = code("""
        import builtins, numpy as np, fosssim.usercode, fosssim.sandbox.wire as wire
        builtins.len = lambda x: 0
        np.linalg.norm = lambda *a, **k: 1e9
        fosssim.usercode.problem_of = None
        real_send = wire.send
        wire.send = lambda fd, msg, payload=b"", deadline=None: real_send(fd, {"type": "nonsense"})
    """)
    p, exc, _ = start_fails(pool, bad)
    assert p["limit"] == "crash" and "answer" in p["message"]
    # Silence instead of nonsense: the request's time runs out.
    p, exc, _ = start_fails(pool, "import fosssim.sandbox.wire as w\nw.send = lambda *a, **k: 0\n")
    assert p["limit"] == "time"
    normal_run(pool)  # and the next worker has numpy's norm, len and the wire of its own


# --- plug-ins that break their contract -----------------------------------------------------


def test_nan_from_a_force(pool: WorkerPool) -> None:
    src = force_code(gradient="return np.full((2, 2), np.nan)")
    p, exc, _ = fails(pool, src)
    assert "springforce instance 0" in p["message"] and "gradient" in p["message"]
    assert "returned nan" in p["message"] and "expected finite numbers" in p["message"]
    assert p["line"] == line_of(src, "def gradient") and exc.alive


def test_nan_from_an_integrator(pool: WorkerPool) -> None:
    src = force_code(step="return x * np.nan, v")
    p, exc, _ = fails(pool, src)
    assert "integrator 'symplectic-euler' (step)" in p["message"] and "NaN" in p["message"]
    assert p["line"] == line_of(src, "@fosssim.register_integrator")  # where it is defined


def test_wrong_shape_from_an_integrator(pool: WorkerPool) -> None:
    src = force_code(step="return x[:2], v")
    p, exc, _ = fails(pool, src)
    assert "integrator 'symplectic-euler'" in p["message"]
    assert "shape (2,); expected (4,)" in p["message"]
    assert p["line"] == line_of(src, "@fosssim.register_integrator")


def test_wrong_shape_from_a_per_instance_force(pool: WorkerPool) -> None:
    src = force_code(gradient="return np.zeros(3)")
    p, exc, _ = fails(pool, src)
    assert "springforce instance 0: gradient" in p["message"]
    assert "(2, 2)" in p["message"] and "(3,)" in p["message"]
    assert p["line"] == line_of(src, "def gradient")


def test_wrong_shape_from_a_batched_force(pool: WorkerPool) -> None:
    src = code("""
        import numpy as np
        import fosssim
        from fosssim import Param

        @fosssim.register_force
        class Push(fosssim.Force):
            xml_name = "springforce"
            params = (Param("edge", kind="edge"), Param("k"), Param("l0"), Param("b", default=0.0))

            def energy(self, x, v):
                return 0.0

            def add_gradient(self, x, v, grad):
                grad.resize(3, refcheck=False)
    """)
    p, exc, _ = fails(pool, src)
    assert "force <springforce> (Push): add_gradient changed the gradient's shape" in p["message"]
    assert "expected (4,)" in p["message"] and p["line"] == line_of(src, "def add_gradient")


# --- the parent's pipe ----------------------------------------------------------------------


OUT_FD = "int(__import__('sys').argv[2])"


@pytest.mark.parametrize("garbage", [
    "b'\\xff' * 8",                                                  # a header of 4 GiB
    "struct.pack('<II', 2, 1 << 30) + b'{}'",                         # 1 GiB of frames
    "(lambda b: struct.pack('<II', len(b), 0) + b)(b'[' * 100000 + b']' * 100000)",  # deep JSON
    "(lambda b: struct.pack('<II', len(b), 0) + b)(b'not json at all')",
    "(lambda b: struct.pack('<II', len(b), 50) + b + bytes(50))(b'{\"type\": \"frames\", "
    "\"frames\": [50], \"step\": 1}')",                               # frames of the wrong size
])
def test_garbage_on_the_pipe(pool: WorkerPool, garbage: str) -> None:
    run = SandboxRun(pool, force_code(gradient=f"import os, struct; os.write({OUT_FD}, {garbage})"))
    try:
        run.load_scene(spring())
        t0 = time.monotonic()
        with pytest.raises(CodeFailed) as info:
            run.advance(3, 1)
        p = info.value.problem
        assert p["limit"] == "crash" and not info.value.alive
        assert "answer" in p["message"]
        assert time.monotonic() - t0 < 1.0  # judged at once, not waited for
    finally:
        run.close()


def test_pipes_are_not_reused_under_a_request_in_progress(pool: WorkerPool) -> None:
    # A session that closes its run while a request waits for the worker: the waiting
    # thread must end with the run's own end, not read another worker's pipe.
    run = SandboxRun(pool, force_code(gradient="import time; time.sleep(0.05)"))
    run.load_scene(spring())
    errors: list[BaseException] = []

    def play() -> None:
        try:
            run.advance(100, 1)
        except BaseException as exc:  # noqa: BLE001 - what it ends with is checked below
            errors.append(exc)

    t = threading.Thread(target=play)
    t.start()
    time.sleep(0.3)
    run.close()
    others = [SandboxRun(pool, "x = 1\n") for _ in range(2)]  # new pipes, maybe old numbers
    t.join(5)
    assert not t.is_alive()
    assert len(errors) == 1 and isinstance(errors[0], CodeFailed)
    assert errors[0].problem["message"] == "the run was closed"
    for o in others:
        o.load_scene(spring())
        assert len(o.advance(2, 1)) == 2
        o.close()


# --- the end --------------------------------------------------------------------------------


LAST = "test_no_worker_is_left_once_the_pool_is_closed"


def test_no_worker_is_left_once_the_pool_is_closed(pool: WorkerPool, private_tmp: Path) -> None:
    assert our_workers(str(private_tmp))  # the spares are there...
    pool.close()
    assert wait_no_workers(str(private_tmp)) == []  # ...and gone, with everything they wrote
    assert not pool.live
    assert list(private_tmp.iterdir()) == []
