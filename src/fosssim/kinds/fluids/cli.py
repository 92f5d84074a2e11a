"""What ``fosssim run`` and ``fosssim grade`` do with a stable-fluids scene.

The subcommands (``fosssim.cli.run``, ``fosssim.cli.grade``) read the scene and
hand a :class:`FluidScene` here; the options are theirs.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fosssim.cli.common import progress_bar
from fosssim.kinds.fluids.scene import FluidScene
from fosssim.kinds.running import (blowup_status, check_step_limit, grade_trajectory_file,
                                   print_summary, write_frames)

__all__ = ["run_fluid", "grade_fluid_file"]


def run_fluid(args: argparse.Namespace, scene: FluidScene, out: Path | None) -> int:
    """Run the scene headless; write every frame to ``out`` (.bin or .npz) if given."""
    from fosssim.kinds.fluids.simulation import FluidSimulation
    from fosssim.kinds.fluids.trajectory import FluidBinWriter, FluidNpzWriter, frame_bytes

    steps = scene.num_steps
    check_step_limit(args, steps, scene.duration, scene.dt, out,
                     lambda: (steps + 1) * frame_bytes(scene.n))
    sim = FluidSimulation(scene)
    e0 = sim.kinetic_energy()
    start = time.perf_counter()

    def loop(write: Callable[[object], None]) -> None:
        with progress_bar(steps, Path(args.scene).name, not args.quiet) as tick:
            for state in sim.states(steps, tick):
                write(state)

    target = write_frames(out, lambda f: FluidBinWriter(f, scene.diff, scene.visc).write,
                          lambda: FluidNpzWriter(scene.dt, scene.n, scene.diff, scene.visc), loop)
    if target is not None:
        target.commit()
    print_summary(args, f"{steps} steps of stable fluids ({scene.n}x{scene.n}, dt {scene.dt:g}), "
                  f"t = {sim.t:g} s", steps, time.perf_counter() - start,
                  [f"kinetic energy {e0:.6g} -> {sim.kinetic_energy():.6g}",
                   f"max divergence {sim.max_divergence():.3g}"], out)
    if sim.diverged_at is not None:
        return blowup_status(args, f"the fluid blew up at step {sim.diverged_at} (t = "
                             f"{sim.diverged_at * scene.dt:g} s): velocities stopped being "
                             "finite numbers; try a smaller dt")
    return 0


def grade_fluid_file(args: argparse.Namespace, scene: FluidScene, path: Path) -> int:
    """Grade the trajectory at ``path`` (.bin of the original or fosssim, or .npz)."""
    from fosssim.kinds.fluids.grading import FluidGradeReport, grade_fluid
    from fosssim.kinds.fluids.model import compile_model
    from fosssim.kinds.fluids.trajectory import read_fluid_trajectory

    traj = read_fluid_trajectory(path, scene.n)
    model = compile_model(scene)

    def grade(tick: Callable[[int], None]) -> FluidGradeReport:
        with np.errstate(over="ignore", invalid="ignore"):
            return grade_fluid(model, scene.num_steps, traj, progress=tick)

    return grade_trajectory_file(args, path, traj.num_frames, scene.num_steps, grade)
