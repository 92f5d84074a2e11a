"""What ``fosssim run`` and ``fosssim grade`` do with a stable-fluids scene.

The subcommands (``fosssim.cli.run``, ``fosssim.cli.grade``) read the scene and
hand a :class:`FluidScene` here; the options are theirs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from fosssim.cli.common import CliError, progress_bar, warn
from fosssim.kinds.fluids.scene import FluidScene

__all__ = ["run_fluid", "grade_fluid_file"]


def run_fluid(args: argparse.Namespace, scene: FluidScene, out: Path | None) -> int:
    """Run the scene headless; write every frame to ``out`` (.bin or .npz) if given."""
    from fosssim.kinds.fluids.simulation import FluidSimulation
    from fosssim.kinds.fluids.trajectory import FluidBinWriter, FluidNpzWriter

    steps = scene.num_steps
    limit = getattr(args, "max_steps", None)
    if limit is not None and not getattr(args, "no_step_limit", False) and steps > limit:
        from fosssim.kinds.fluids.trajectory import frame_bytes
        size = (f", writing {(steps + 1) * frame_bytes(scene.n) / 1e6:,.1f} MB to {out}"
                if out is not None else "")
        raise CliError(f"{Path(args.scene).name}: the run would take {steps:,} steps "
                       f"(duration {scene.duration:g} s / dt {scene.dt:g}){size}; the limit is "
                       f"{limit:,} steps: --max-steps N changes it, --no-step-limit lifts it")
    sim = FluidSimulation(scene)
    e0 = sim.kinetic_energy()
    start = time.perf_counter()
    from fosssim.cli.run import AtomicOutput
    f = None
    npz = None
    # Written under a temporary name and renamed at the end: an interrupted run leaves the
    # previous file as it was (and what it wrote in OUT.partial).
    target = AtomicOutput(out) if out is not None else None
    if target is not None and out is not None and out.suffix.lower() == ".bin":
        f = open(target.tmp, "wb")
        writer = FluidBinWriter(f, scene.diff, scene.visc)
        write = writer.write
    elif out is not None:
        npz = FluidNpzWriter(scene.dt, scene.n, scene.diff, scene.visc)
        write = npz.write
    else:
        def write(state: object) -> None:
            return None
    try:
        with progress_bar(steps, Path(args.scene).name, not args.quiet) as tick:
            for state in sim.states(steps, tick):
                write(state)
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
    if target is not None:
        target.commit()
    wall = time.perf_counter() - start
    rate = steps / wall if wall > 0 else float("inf")
    parts = [f"{Path(args.scene).name}: {steps} steps of stable fluids ({scene.n}x{scene.n}, "
             f"dt {scene.dt:g}), t = {sim.t:g} s",
             f"{wall:.2f} s ({rate:,.0f} steps/s)",
             f"kinetic energy {e0:.6g} -> {sim.kinetic_energy():.6g}",
             f"max divergence {sim.max_divergence():.3g}"]
    if out is not None:
        parts.append(f"wrote {out}")
    print(", ".join(parts))
    if sim.diverged_at is not None:
        allowed = getattr(args, "allow_blowup", False)
        message = (f"the fluid blew up at step {sim.diverged_at} (t = "
                   f"{sim.diverged_at * scene.dt:g} s): velocities stopped being finite numbers;"
                   " try a smaller dt")
        if not allowed:
            print(f"fosssim: error: {message}", file=sys.stderr)
            return 1
        warn(message)
    return 0


def grade_fluid_file(args: argparse.Namespace, scene: FluidScene, path: Path) -> int:
    """Grade the trajectory at ``path`` (.bin of the original or fosssim, or .npz)."""
    from fosssim.kinds.fluids.grading import grade_fluid
    from fosssim.kinds.fluids.model import compile_model
    from fosssim.kinds.fluids.trajectory import read_fluid_trajectory

    traj = read_fluid_trajectory(path, scene.n)
    steps = scene.num_steps
    with progress_bar(min(max(traj.num_frames - 1, 0), steps), f"grading {path.name}",
                      not args.quiet) as tick:
        with np.errstate(over="ignore", invalid="ignore"):
            report = grade_fluid(compile_model(scene), steps, traj, progress=tick)
    print(f"{Path(args.scene).name} vs {path.name}: {report.summary()}")
    return 0 if report.passed else 1
