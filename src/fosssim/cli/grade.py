"""fosssim grade: the course grader's per-step rule."""

from __future__ import annotations

import argparse
from pathlib import Path

from fosssim.cli.common import CliError, load, progress_bar

NAME = "grade"
HELP = "grade a trajectory against the reference implementation"
DESCRIPTION = """Grade a submitted trajectory the way the course's reference program does:
for every step k, load the submitted state k, take one reference step, compare with
the submitted state k+1. Prints accumulated and maximum residuals of positions and
velocities, the first failing step, and PASS or FAIL. Exit status 0 only on PASS.
The submission may be a .bin written by the course's C++ program or by fosssim, or
a fosssim .npz."""
EXAMPLES = """examples:
  fosssim grade scene.xml mine.bin
  fosssim grade scene.xml mine.bin && echo passed
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.xml or .json)")
    p.add_argument("submission", help="trajectory to grade (.bin or .npz)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from fosssim.grading import grade
    from fosssim.io.trajectory import read_bin, read_npz
    from fosssim.simulation import Simulation

    scene = load(args.scene)
    path = Path(args.submission)
    if not path.exists():
        raise CliError(f"no such trajectory file: {path}")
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
