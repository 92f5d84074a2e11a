"""fosssim run: a headless run, with a trajectory file if asked."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from fosssim.cli.common import CliError, load, progress_bar, warn

NAME = "run"
HELP = "run a scene headless and write its trajectory"
DESCRIPTION = """Run a scene from start to end without drawing, print a one-line summary,
and write the trajectory if -o is given: a .bin in the original program's format
(x, v per frame, impulses where the scene handles collisions), or a .npz with
time, x, v, energies and momentum per frame."""
EXAMPLES = """examples:
  fosssim run scene.xml
  fosssim run scene.xml -o out.bin          # the course's trajectory format
  fosssim run scene.json -o out.npz --duration 2.5
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.xml or .json)")
    p.add_argument("-o", "--output", metavar="OUT", help="trajectory to write: OUT.bin or OUT.npz")
    p.add_argument("--duration", type=float, metavar="T",
                   help="simulated time in seconds (default: the scene's duration)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from fosssim.io.trajectory import BinWriter, NpzWriter
    from fosssim.simulation import Simulation

    scene = load(args.scene)
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration >= 0):
            raise CliError(f"--duration must be a number >= 0, got {args.duration}")
        scene = scene.model_copy(update={"duration": args.duration})
    out = Path(args.output) if args.output else None
    if out is not None and out.suffix.lower() not in (".bin", ".npz"):
        raise CliError(f"cannot tell the format of '{out}': use a .bin or .npz name")
    sim = Simulation(scene)
    steps = sim.num_steps
    e0 = sim.kinetic_energy() + sim.potential_energy()
    bin_file = None
    npz = None
    if out is not None and out.suffix.lower() == ".bin":
        try:
            bin_file = open(out, "wb")
        except OSError as exc:
            raise CliError(f"cannot write {out}: {exc.strerror}") from None
        writer = BinWriter(bin_file, scene.records_impulses)
    elif out is not None:
        npz = NpzWriter(sim.dt, sim.system.n, scene.records_impulses)
    impulses = 0
    start = time.perf_counter()
    try:
        with progress_bar(steps, Path(args.scene).name, not args.quiet) as tick:
            for frame in sim.frames(steps, tick):
                impulses += len(frame.impulses)
                if bin_file is not None:
                    writer.write(frame.x, frame.v, frame.impulses)
                elif npz is not None:
                    npz.write(frame.t, frame.x, frame.v, sim.kinetic_energy(),
                              sim.potential_energy(), sim.momentum(), frame.impulses)
    finally:
        if bin_file is not None:
            bin_file.close()
    wall = time.perf_counter() - start
    if npz is not None:
        npz.save(out)  # type: ignore[arg-type]
    e1 = sim.kinetic_energy() + sim.potential_energy()
    rate = steps / wall if wall > 0 else float("inf")
    parts = [f"{Path(args.scene).name}: {steps} steps of {scene.integrator.type} "
             f"(dt {scene.integrator.dt:g}), {sim.system.n} particles, t = {sim.t:g} s",
             f"{wall:.2f} s ({rate:,.0f} steps/s)",
             f"energy {e0:.6g} -> {e1:.6g}"]
    if scene.records_impulses:
        parts.append(f"{impulses} impulses")
    if out is not None:
        parts.append(f"wrote {out}")
    print(", ".join(parts))
    if sim.diverged_at is not None:
        warn(f"the simulation blew up at step {sim.diverged_at} (t = {sim.diverged_at * sim.dt:g} s):"
             " positions or velocities stopped being finite numbers; try a smaller dt or an"
             " implicit integrator")
    return 0
