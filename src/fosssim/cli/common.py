"""What the subcommands share: loading with clear errors, progress bars."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from fosssim.scene import Scene, SceneError


class CliError(Exception):
    """A user-facing error: printed as 'fosssim: error: ...', exit status 2."""


@dataclass
class _Status:
    code: int = 0


@contextlib.contextmanager
def report_errors() -> Iterator[_Status]:
    """Turn the errors users cause into a message and an exit status, not a traceback."""
    from fosssim.integrators import NewtonDidNotConverge
    from fosssim.io.trajectory import TrajectoryError

    status = _Status()
    try:
        yield status
    except SceneError as exc:
        print("fosssim: error in scene:", file=sys.stderr)
        for p in exc.problems:
            print(f"  {p}", file=sys.stderr)
        status.code = 2
    except (CliError, TrajectoryError) as exc:
        print(f"fosssim: error: {exc}", file=sys.stderr)
        status.code = 2
    except NewtonDidNotConverge as exc:
        print(f"fosssim: error: {exc}", file=sys.stderr)
        status.code = 1
    except KeyboardInterrupt:
        print("fosssim: interrupted", file=sys.stderr)
        status.code = 130


def _is_terminal(stream: object) -> bool:
    try:
        return bool(stream.isatty())  # type: ignore[attr-defined]
    except (AttributeError, ValueError):  # no isatty, or closed
        return False


def warn(msg: str) -> None:
    print(f"fosssim: warning: {msg}", file=sys.stderr)


def load(path: str) -> Scene:
    from fosssim.io import load_scene
    p = Path(path)
    if not p.exists():
        raise CliError(f"no such scene file: {path}")
    return load_scene(p, warn)


@contextlib.contextmanager
def progress_bar(total: int, desc: str, enabled: bool = True) -> Iterator[Callable[[int], None]]:
    """A progress callback taking the number of steps done; the bar shows after 1 s.

    Only on a terminal: in a pipe or a log file its carriage returns would be noise.
    """
    if not enabled or not _is_terminal(sys.stderr):
        yield lambda done: None
        return
    from tqdm import tqdm
    bar = tqdm(total=total, desc=desc, unit="step", delay=1.0, file=sys.stderr,
               leave=False, dynamic_ncols=True, mininterval=0.2)
    last = 0

    def update(done: int) -> None:
        nonlocal last
        if done - last >= 64 or done == total:
            bar.update(done - last)
            last = done

    try:
        yield update
    finally:
        bar.close()
