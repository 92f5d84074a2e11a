"""What ``fosssim run`` and ``fosssim grade`` do the same way for every kind's scene.

A kind's ``cli`` module (``fosssim.kinds.<kind>.cli``) says how to make its
writers, what one step loop is and what its summary and blow-up messages say;
this module holds the plumbing around them: the step limit (``--max-steps``,
``--no-step-limit``), the output written atomically (``OUT.partial`` when
interrupted), the summary line, the blow-up status (``--allow-blowup``) and the
grading of a trajectory file.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, Protocol

from fosssim.cli.common import CliError, progress_bar, warn

if TYPE_CHECKING:
    from fosssim.cli.run import AtomicOutput

__all__ = ["check_step_limit", "write_frames", "print_summary", "blowup_status",
           "grade_trajectory_file", "NpzWriter"]

Write = Callable[[Any], None]


class NpzWriter(Protocol):
    """A writer that collects frames and saves them as one .npz at the end."""

    def write(self, state: Any) -> None: ...

    def save(self, path: str | Path) -> None: ...


def check_step_limit(args: argparse.Namespace, steps: int, duration: float, dt: float,
                     out: Path | None, out_bytes: Callable[[], float]) -> None:
    """CliError when the run's ``steps`` pass ``--max-steps`` (unless ``--no-step-limit``);
    ``out_bytes()`` is the size (bytes) the run would write to ``out``."""
    limit = getattr(args, "max_steps", None)
    if limit is None or getattr(args, "no_step_limit", False) or steps <= limit:
        return
    size = f", writing {out_bytes() / 1e6:,.1f} MB to {out}" if out is not None else ""
    raise CliError(f"{Path(args.scene).name}: the run would take {steps:,} steps "
                   f"(duration {duration:g} s / dt {dt:g}){size}; the limit is "
                   f"{limit:,} steps: --max-steps N changes it, --no-step-limit lifts it")


def write_frames(out: Path | None, bin_writer: Callable[[BinaryIO], Write],
                 npz_writer: Callable[[], NpzWriter],
                 loop: Callable[[Write], None]) -> AtomicOutput | None:
    """Run ``loop(write)``, ``write`` sending each frame to ``out`` (.bin as it goes through
    ``bin_writer(file)``, anything else as .npz through ``npz_writer()`` at the end).

    The file is written under a temporary name: an interrupted run (Ctrl-C, a write error)
    leaves ``out``'s previous file as it was and what was written in ``OUT.partial``.
    Returns the pending output (None without ``out``); the caller commits it, or keeps it
    as partial when the run failed.
    """
    from fosssim.cli.run import AtomicOutput

    target = AtomicOutput(out) if out is not None else None
    f: BinaryIO | None = None
    npz: NpzWriter | None = None
    if target is not None and target.out.suffix.lower() == ".bin":
        f = open(target.tmp, "wb")
        write = bin_writer(f)
    elif target is not None:
        npz = npz_writer()
        write = npz.write
    else:
        def write(state: object) -> None:
            return None
    try:
        loop(write)
        if f is not None:
            f.close()
        if npz is not None and target is not None:
            npz.save(target.tmp)
    except (KeyboardInterrupt, OSError) as exc:
        if f is not None:
            f.close()
        if target is not None:
            partial = target.keep_partial()
            print(f"fosssim: warning: {'interrupted' if isinstance(exc, KeyboardInterrupt) else exc}; "
                  f"what was written is kept in {partial}; {out} was left as it was",
                  file=sys.stderr)
        if isinstance(exc, OSError):
            raise CliError(f"the run stopped: cannot write {out}: {exc.strerror or exc}") from None
        raise
    return target


def print_summary(args: argparse.Namespace, what: str, steps: int, wall: float,
                  readouts: list[str], out: Path | None) -> None:
    """The run's one line: ``SCENE: what``, wall time (s) and steps/s, the kind's read-outs,
    and the file written."""
    rate = steps / wall if wall > 0 else float("inf")
    parts = [f"{Path(args.scene).name}: {what}", f"{wall:.2f} s ({rate:,.0f} steps/s)",
             *readouts]
    if out is not None:
        parts.append(f"wrote {out}")
    print(", ".join(parts), flush=True)


def blowup_status(args: argparse.Namespace, message: str) -> int:
    """The exit status of a run whose state stopped being finite: 1 with ``message`` as an
    error, or 0 with it as a warning under ``--allow-blowup``."""
    if not getattr(args, "allow_blowup", False):
        print(f"fosssim: error: {message}", file=sys.stderr)
        return 1
    warn(message)
    return 0


def grade_trajectory_file(args: argparse.Namespace, path: Path, frames: int, steps: int,
                          grade: Callable[[Callable[[int], None]], Any]) -> int:
    """Print ``grade(progress)``'s report (it has ``summary()`` and ``passed``) under a
    progress bar over the steps graded (of ``frames`` frames, ``steps`` the scene's);
    exit status 0 when it passed."""
    with progress_bar(min(max(frames - 1, 0), steps), f"grading {path.name}",
                      not args.quiet) as tick:
        report = grade(tick)
    print(f"{Path(args.scene).name} vs {path.name}: {report.summary()}")
    return 0 if report.passed else 1
