"""Running users' code safely: each run in a worker process of its own, under limits.

- :mod:`.probe`: what this machine allows (bubblewrap, seccomp, root), found once.
- :mod:`.limits`: the limits, and how a worker puts them on itself.
- :mod:`.wire`: the messages on the pipe between parent and worker (JSON + bytes).
- :mod:`.worker`: the worker's side (runs the module; ``python -m fosssim.sandbox.worker``).
- :mod:`.pool`: the parent's side: pre-started workers, deadlines, why a worker ended.
- :mod:`.run`: :class:`SandboxRun`, a user's module in a worker, as a stepper.

The server never imports users' code: it only talks to workers.
"""

from fosssim.sandbox.limits import Limits
from fosssim.sandbox.pool import WorkerGone, WorkerPool, worker_pids
from fosssim.sandbox.probe import Capabilities, describe, probe
from fosssim.sandbox.run import CodeFailed, FullFrame, SandboxRun

__all__ = ["Limits", "WorkerPool", "WorkerGone", "worker_pids", "Capabilities", "describe",
           "probe", "CodeFailed", "FullFrame", "SandboxRun"]
