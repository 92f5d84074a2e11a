"""fosssim grade: the course grader's per-step rule."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from fosssim.cli.common import CliError, load, progress_bar

NAME = "grade"
HELP = "grade a trajectory against the reference implementation"
DESCRIPTION = """Grade a submitted trajectory the way the course's reference program does:
for every step k, load the submitted state k, take one reference step, compare with
the submitted state k+1. Prints accumulated and maximum residuals of positions and
velocities, the first failing step, and PASS or FAIL. Exit status 0 only on PASS.
The submission may be a .bin written by the course's C++ program or by fosssim, or
a fosssim .npz. Stable-fluids scenes are graded by their own rule: per step, the L1
and maximum residuals of the velocity fields u and v. Rigid-body scenes too: per
step, the residuals of every body's X, theta, V and omega, and the file's masses,
inertias, momenta and energies checked against its own states."""
EXAMPLES = """examples:
  fosssim grade scene.xml mine.bin
  fosssim grade scene.xml mine.bin && echo passed
  fosssim grade fluid.xml first10steps.bin --duration 0.1
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.xml or .json)")
    p.add_argument("submission", help="trajectory to grade (.bin or .npz)")
    p.add_argument("--duration", type=float, metavar="T",
                   help="grade as a run of T seconds (default: the scene's duration)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from fosssim.grading import grade
    from fosssim.io.trajectory import read_bin, read_npz
    from fosssim.simulation import Simulation

    scene = load(args.scene)
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration >= 0):
            raise CliError(f"--duration must be a number >= 0, got {args.duration}")
        scene = scene.model_copy(update={"duration": args.duration})
    path = Path(args.submission)
    if not path.exists():
        raise CliError(f"no such trajectory file: {path}")
    if scene.simtype == "stable-fluids":  # another kind of simulation: its own rule
        from fosssim.kinds.fluids.cli import grade_fluid_file
        return grade_fluid_file(args, scene, path)  # type: ignore[arg-type]
    if scene.simtype == "rigid-body":
        from fosssim.kinds.rigid.cli import grade_rigid_file
        return grade_rigid_file(args, scene, path)  # type: ignore[arg-type]
    n = len(scene.particles)
    if path.suffix.lower() == ".npz":
        traj = read_npz(path)
    else:
        traj = read_bin(path, n, scene.records_impulses)
    sim = Simulation(scene)
    with progress_bar(max(traj.num_frames - 1, 0), f"grading {path.name}",
                      not args.quiet) as tick:
        report = grade(sim, traj, progress=tick)
    print(f"{Path(args.scene).name} vs {path.name}: {report.summary()}")
    return 0 if report.passed else 1
