"""The limits a worker runs under, and how the worker puts them on itself.

Layers, outermost first (each where the machine allows it; :mod:`.probe` finds out):

1. bubblewrap starts the worker in new namespaces: no network (its own empty
   network namespace), its own process ids (it cannot see or signal the
   server), and a file system that holds only the Python installation and the
   fosssim package (read-only) and its own temporary folder (``/tmp``, or
   ``/sandbox`` where Python or fosssim are installed under ``/tmp``).
2. When the server runs as root, the worker, once it has imported what it
   needs, makes its temporary folder its root (``chroot``) and becomes the
   unprivileged ``nobody`` user: nothing else of the machine is left to read.
3. Resource limits (``setrlimit``): CPU seconds, address space, size of any file
   written, open files; processes where the uid is not root's.
4. A seccomp filter: no new processes (threads only), no sockets but Unix ones,
   no signals to other processes, no exec, ptrace, mount, namespace or keyring
   calls. Its errors come back to Python as ``PermissionError``.

The wall-clock deadline of each request, the total size of the worker's files
and the end of the worker when a limit is hit are the parent's part
(:mod:`.pool`).
"""

from __future__ import annotations

import errno
import os
import resource
import signal
import socket
from dataclasses import asdict, dataclass, fields
from typing import Any

__all__ = ["Limits", "confine", "apply_rlimits", "install_seccomp", "NOBODY"]

NOBODY = 65534
MiB = 1 << 20


@dataclass(frozen=True)
class Limits:
    """What one worker may use. Sizes in bytes, times in seconds."""

    call_seconds: float = 10.0
    """Wall time of one request: loading the code, one batch of steps, one check."""
    cpu_seconds: int = 3600
    """CPU time over the worker's life (a session may play for long)."""
    memory_bytes: int = 2048 * MiB
    """Address space of the worker (numpy's import alone reserves a few hundred MiB)."""
    file_bytes: int = 64 * MiB
    """The largest file the code may write (in its temporary folder)."""
    folder_bytes: int = 256 * MiB
    """All files in its temporary folder together (checked by the parent after each request)."""
    open_files: int = 64
    """Open file descriptors."""
    output_chars: int = 100_000
    """What the code prints, kept per request (the rest is cut, and said so)."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Limits:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


def apply_rlimits(limits: Limits, *, processes: bool) -> None:
    """The kernel's resource limits on this process (and anything it could start)."""
    resource.setrlimit(resource.RLIMIT_CPU, (limits.cpu_seconds, limits.cpu_seconds + 5))
    resource.setrlimit(resource.RLIMIT_AS, (limits.memory_bytes, limits.memory_bytes))
    resource.setrlimit(resource.RLIMIT_FSIZE, (limits.file_bytes, limits.file_bytes))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(limits.open_files, hard),
                                                min(limits.open_files, hard)))
    if processes:  # binds only a uid that is not root's; counts threads of every worker
        resource.setrlimit(resource.RLIMIT_NPROC, (1024, 1024))
    # A file past the size limit then fails with EFBIG, said at the user's line, instead of
    # killing the worker with SIGXFSZ.
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def become_nobody(root: str) -> None:
    """As root: make ``root`` the file system's root and drop to the ``nobody`` user."""
    os.chroot(root)
    os.chdir("/")
    os.setgroups([])
    os.setgid(NOBODY)
    os.setuid(NOBODY)


_CLONE_THREAD = 0x00010000
_CLONE_NEWNET = 0x40000000
_F_SETOWN, _F_SETSIG, _F_SETOWN_EX = 8, 10, 15


def unshare_network() -> bool:
    """As root outside bubblewrap: a new, empty network namespace (only a down loopback).

    Inside bubblewrap the worker is in one already, and lacks the right to make another:
    False then, and nothing changed.
    """
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    return libc.unshare(_CLONE_NEWNET) == 0


def install_seccomp() -> None:
    """The system-call filter; raises ImportError/OSError where seccomp is not available."""
    import pyseccomp as sc

    f = sc.SyscallFilter(defaction=sc.ALLOW)
    deny = sc.ERRNO(errno.EPERM)
    me = os.getpid()
    # New processes: fork/vfork, and clone without CLONE_THREAD (threads are fine: numpy and
    # Python's own threads). clone3 passes its flags in memory the filter cannot read: it
    # answers ENOSYS, and the C library falls back to clone, which is checked.
    for call in ("fork", "vfork"):
        f.add_rule(deny, call)
    f.add_rule(deny, "clone", sc.Arg(0, sc.MASKED_EQ, _CLONE_THREAD, 0))
    f.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")
    for call in ("execve", "execveat"):
        f.add_rule(deny, call)
    # Network: only Unix sockets (nothing to reach in the worker's namespace anyway).
    f.add_rule(sc.ERRNO(errno.EACCES), "socket", sc.Arg(0, sc.NE, socket.AF_UNIX))
    # Signals to anyone but itself.
    f.add_rule(deny, "kill", sc.Arg(0, sc.NE, me))
    f.add_rule(deny, "tkill")
    f.add_rule(deny, "tgkill", sc.Arg(0, sc.NE, me))
    f.add_rule(deny, "rt_sigqueueinfo", sc.Arg(0, sc.NE, me))
    f.add_rule(deny, "rt_tgsigqueueinfo", sc.Arg(0, sc.NE, me))
    # ... nor through a pidfd, nor as SIGIO/SIGURG to an owner set with fcntl (kill's
    # permission rule would let these reach processes of the same user).
    for cmd in (_F_SETOWN, _F_SETSIG, _F_SETOWN_EX):
        f.add_rule(deny, "fcntl", sc.Arg(1, sc.EQ, cmd))
    for call in ("ptrace", "process_vm_readv", "process_vm_writev", "mount", "umount2",
                 "pivot_root", "chroot", "unshare", "setns", "keyctl", "add_key",
                 "request_key", "bpf", "perf_event_open", "userfaultfd", "reboot",
                 "kexec_load", "init_module", "finit_module", "delete_module", "swapon",
                 "swapoff", "setuid", "setgid", "setreuid", "setregid", "setresuid",
                 "setresgid", "setgroups", "personality", "io_uring_setup",
                 "pidfd_open", "pidfd_send_signal", "pidfd_getfd", "kcmp", "process_madvise",
                 "open_by_handle_at", "name_to_handle_at", "fsopen", "fsmount", "fsconfig",
                 "fspick", "open_tree", "move_mount", "mount_setattr", "quotactl", "acct",
                 "syslog", "ioperm", "iopl", "vhangup", "uselib", "lookup_dcookie"):
        try:
            f.add_rule(deny, call)
        except (ValueError, OSError):  # a call this kernel does not have
            pass
    f.load()


def confine(limits: Limits, tmpdir: str, *, as_root: bool, seccomp: bool) -> list[str]:
    """Put this process under the sandbox's limits; returns what could not be applied."""
    missing: list[str] = []
    if as_root:
        unshare_network()  # no-op (refused) inside bubblewrap, which has done it
        become_nobody(tmpdir)
    else:
        os.chdir(tmpdir)
    apply_rlimits(limits, processes=not as_root or os.getuid() != 0)
    if seccomp:
        try:
            install_seccomp()
        except Exception as exc:  # noqa: BLE001 - told to the parent, which reports it
            missing.append(f"seccomp filter: {exc}")
    return missing
