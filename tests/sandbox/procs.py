"""Which sandbox workers belong to this test process (other test runs may share the machine)."""

from __future__ import annotations

import os
import time

from fosssim.sandbox import worker_pids


def _parent(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return 0


def descends_from(pid: int, ancestor: int) -> bool:
    """Whether ``pid`` is ``ancestor`` or one of its descendants."""
    seen = 0
    while pid > 1 and seen < 64:
        if pid == ancestor:
            return True
        pid, seen = _parent(pid), seen + 1
    return False


def our_workers(marker: str | None = None) -> list[int]:
    """Worker processes started from this process, or whose command line names ``marker``
    (the private temporary folder their pool used: that catches a worker orphaned from us)."""
    me = os.getpid()
    out = []
    for pid in worker_pids():
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().decode("utf-8", "replace")
        except OSError:
            continue
        if descends_from(pid, me) or (marker is not None and marker in cmd):
            out.append(pid)
    return out


def wait_no_workers(marker: str | None = None, seconds: float = 5.0) -> list[int]:
    """Our workers left after ``seconds`` (the processes inside bubblewrap end just after it)."""
    end = time.monotonic() + seconds
    while True:
        left = our_workers(marker)
        if not left or time.monotonic() > end:
            return left
        time.sleep(0.05)
