"""What ``fosssim run`` and ``fosssim grade`` do with a rigid-body scene.

The subcommands (``fosssim.cli.run``, ``fosssim.cli.grade``) read the scene and
hand a :class:`RigidScene` here; the options are theirs.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fosssim.cli.common import progress_bar
from fosssim.kinds.rigid.scene import RigidScene
from fosssim.kinds.running import (blowup_status, check_step_limit, grade_trajectory_file,
                                   print_summary, write_frames)

__all__ = ["run_rigid", "grade_rigid_file"]


def run_rigid(args: argparse.Namespace, scene: RigidScene, out: Path | None) -> int:
    """Run the scene headless; write every frame to ``out`` (.bin or .npz) if given.

    A contact response that cannot be computed ends the run with exit status 1; the
    frames computed before it are kept in ``OUT.partial``.
    """
    from fosssim.kinds.rigid.responses import ContactResponseError
    from fosssim.kinds.rigid.simulation import RigidSimulation
    from fosssim.kinds.rigid.trajectory import RigidBinWriter, RigidNpzWriter, file_bytes

    steps = scene.num_steps
    check_step_limit(args, steps, scene.duration, scene.dt, out,
                     lambda: file_bytes(len(scene.bodies), steps))
    sim = RigidSimulation(scene)
    e0 = sum(sim.energies().values())
    contacts = 0
    start = time.perf_counter()
    failure: str | None = None

    def loop(write: Callable[[object], None]) -> None:
        nonlocal contacts, failure
        with np.errstate(over="ignore", invalid="ignore"), \
                progress_bar(steps, Path(args.scene).name, not args.quiet) as tick:
            try:
                for state in sim.states(steps, tick):
                    write(state)
                    contacts += len(sim.contacts)
            except ContactResponseError as exc:
                failure = f"step {sim.step_index + 1} (t = {sim.t:g} s): {exc}"

    target = write_frames(out, lambda f: RigidBinWriter(f, sim.model).write,
                          lambda: RigidNpzWriter(sim.model), loop)
    if failure is not None:
        kept = ""
        if target is not None:
            kept = f"; the {sim.step_index + 1} frames computed are kept in {target.keep_partial()}"
        print(f"fosssim: error: the contact response failed at {failure}{kept}", file=sys.stderr)
        return 1
    if target is not None:
        target.commit()
    wall = time.perf_counter() - start
    e1 = sum(sim.energies().values())
    response = scene.collision.response if scene.collision is not None else "no contacts"
    print_summary(args, f"{steps} steps of {scene.integrator} (dt {scene.dt:g}), "
                  f"{len(scene.bodies)} rigid bodies, t = {sim.t:g} s", steps, wall,
                  [f"energy {e0:.6g} -> {e1:.6g}", f"{contacts} contacts ({response})"], out)
    s = sim.state
    if not (np.isfinite(s.X).all() and np.isfinite(s.V).all() and np.isfinite(s.omega).all()
            and np.isfinite(e1)):
        return blowup_status(args, "the bodies' state stopped being finite numbers; try a "
                             "smaller dt or softer springs")
    return 0


def grade_rigid_file(args: argparse.Namespace, scene: RigidScene, path: Path) -> int:
    """Grade the trajectory at ``path`` (.bin of the original or fosssim, or .npz)."""
    from fosssim.kinds.rigid.grading import grade_rigid
    from fosssim.kinds.rigid.model import compile_model
    from fosssim.kinds.rigid.scene import check_rigid_scene
    from fosssim.kinds.rigid.trajectory import read_rigid_trajectory
    from fosssim.scene import SceneError

    problems = check_rigid_scene(scene)
    if problems:
        raise SceneError(problems)
    traj = read_rigid_trajectory(path, len(scene.bodies))
    model = compile_model(scene)
    return grade_trajectory_file(
        args, path, traj.num_frames, scene.num_steps,
        lambda tick: grade_rigid(model, scene.num_steps, traj, progress=tick))
