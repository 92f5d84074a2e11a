"""fosssim demo: run the built-in demo scenes headless and print a summary of each."""

from __future__ import annotations

import argparse
import time

NAME = "demo"
HELP = "run the built-in demo scenes headless"
DESCRIPTION = """Run each built-in demo scene (or the one named) to its end without
drawing and print what happened: steps, time taken, energy at start and end."""
EXAMPLES = """examples:
  fosssim demo            # every demo
  fosssim demo --list
  fosssim demo cloth
  fosssim demo rigid-box-stack   # the rigid-body page's demos run too
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", nargs="?", help="one demo to run (default: all)")
    p.add_argument("--list", action="store_true", help="list the demos and exit")


def main(args: argparse.Namespace) -> int:
    from fosssim.cli.common import CliError
    from fosssim.demos import demo_names, load_demo
    from fosssim.simulation import Simulation

    from fosssim.kinds.rigid.demos import RIGID_DEMOS

    names = demo_names()
    if args.list:
        for name in names:
            print(f"{name:<16} {load_demo(name).description}")
        for name, make in RIGID_DEMOS.items():
            print(f"{name:<16} {make().description}")
        return 0
    if args.name is not None and args.name not in names + list(RIGID_DEMOS):
        raise CliError(f"no demo '{args.name}'; the demos are: "
                       f"{', '.join(names + list(RIGID_DEMOS))}")
    for name in [args.name] if args.name else names + list(RIGID_DEMOS):
        if name in RIGID_DEMOS:
            _run_rigid(name)
            continue
        sim = Simulation(load_demo(name))
        e0 = sim.kinetic_energy() + sim.potential_energy()
        start = time.perf_counter()
        for _ in range(sim.num_steps):
            sim.step()
        wall = time.perf_counter() - start
        e1 = sim.kinetic_energy() + sim.potential_energy()
        print(f"{name:<16} {sim.system.n:>6} particles {len(sim.scene.forces):>6} forces  "
              f"{sim.num_steps:>5} steps of {sim.scene.integrator.type:<26} "
              f"{wall:6.2f} s   energy {e0:11.5g} -> {e1:11.5g}")
    return 0


def _run_rigid(name: str) -> None:
    """A rigid-body demo to its end, summarized like the others."""
    from fosssim.kinds.rigid import RigidSimulation
    from fosssim.kinds.rigid.demos import load_rigid_demo

    sim = RigidSimulation(load_rigid_demo(name))
    e0 = sum(sim.energies().values())
    start = time.perf_counter()
    for _ in range(sim.num_steps):
        sim.step()
    wall = time.perf_counter() - start
    e1 = sum(sim.energies().values())
    print(f"{name:<16} {sim.model.n:>6} bodies    {len(sim.scene.springs):>6} springs "
          f"{sim.num_steps:>5} steps of {sim.scene.integrator:<26} "
          f"{wall:6.2f} s   energy {e0:11.5g} -> {e1:11.5g}")
