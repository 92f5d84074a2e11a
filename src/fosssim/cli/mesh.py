"""fosssim mesh: write an elastic body (sheet or rod) as a ready-to-run scene."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fosssim.cli.common import CliError
from fosssim.scene import Problem, Scene, SceneError

NAME = "mesh"
HELP = "write an elastic sheet (rectangle, disc, polygon) or rod as a scene"
DESCRIPTION = """Build an elastic body and write it as a scene (.xml or .json by the name's
extension). Sheets are Delaunay-triangulated, one constant-strain-triangle force
(elasticbodycstforce) per triangle, with lumped masses; rods are polylines with
elasticbodyspringforce along the segments and elasticbodybendingforce at the joints.
The scene gets gravity (--gravity, default 9.81 down) and an integrator (--integrator,
default implicit-euler) and runs with 'fosssim run'. An existing file is not
overwritten unless --force is given."""
EXAMPLES = """examples:
  fosssim mesh rectangle --size 2x1 --cells 20x10 --fix left -o sheet.xml
  fosssim mesh rectangle --size 1x1 --cells 8x8 --youngs 500 --poisson 0.45 -o soft.json
  fosssim mesh disc --radius 0.5 --rings 6 --fix top -o disc.xml
  fosssim mesh polygon --points "0,0 3,0 3,2 2,2 2,1 1,1 1,2 0,2" --spacing 0.2 --fix bottom -o u.xml
  fosssim mesh rod --points "0,0 2,0" --segments 20 --bend 0.5 --fix 0 -o rod.xml
  fosssim run sheet.xml -o sheet.bin
"""


def _pair(kind: Callable[[str], Any]) -> Callable[[str], tuple[Any, Any]]:
    """An argparse type for 'AxB' pairs of ``kind``."""

    def parse(text: str) -> tuple[Any, Any]:
        parts = text.lower().split("x")
        try:
            if len(parts) != 2:
                raise ValueError
            a, b = kind(parts[0]), kind(parts[1])
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected two numbers like 2x1, got '{text}'") from None
        return a, b
    return parse


def _points(text: str) -> list[tuple[float, float]]:
    out = []
    for item in text.replace(";", " ").split():
        try:
            x, y = (float(c) for c in item.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected points as 'x,y x,y ...', got '{item}' in '{text}'") from None
        out.append((x, y))
    return out


def _fix(text: str) -> list[str | int]:
    items: list[str | int] = []
    for item in text.split(","):
        item = item.strip()
        items.append(int(item) if item.isdigit() else item)
    return items


def _common(p: argparse.ArgumentParser, sheet: bool) -> None:
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="scene file to write: OUT.xml or OUT.json")
    p.add_argument("--force", action="store_true", help="overwrite OUT if it exists")
    p.add_argument("--max-particles", type=int, default=None, metavar="N",
                   help="refuse a body of more than N particles (default "
                   f"{_max_default():,}; the size is estimated before any work)")
    p.add_argument("--fix", type=_fix, metavar="WHAT",
                   help="particles to fix: sides (left, right, top, bottom) and/or particle "
                   "indices, comma-separated, e.g. 'left' or 'left,right' or '0'")
    if sheet:
        p.add_argument("--youngs", type=float, default=1000.0, metavar="E",
                       help="Young's modulus (default 1000)")
        p.add_argument("--poisson", type=float, default=0.3, metavar="NU",
                       help="Poisson ratio in (-1, 1) (default 0.3)")
        p.add_argument("--density", type=float, default=1.0, help="mass per area (default 1)")
        p.add_argument("--edges", choices=("boundary", "all", "none"), default="boundary",
                       help="which triangle edges to add as <edge> elements (default boundary)")
    p.add_argument("--gravity", type=float, default=9.81, metavar="G",
                   help="downward acceleration, 0 for none (default 9.81)")
    p.add_argument("--integrator", default="implicit-euler",
                   help="integrator type (default implicit-euler)")
    p.add_argument("--dt", type=float, default=0.01, help="time step (default 0.01)")
    p.add_argument("--duration", type=float, default=5.0, help="simulated time (default 5)")


def _max_default() -> int:
    from fosssim.mesh import MAX_PARTICLES
    return MAX_PARTICLES


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="shape", metavar="SHAPE", required=True)
    r = sub.add_parser("rectangle", help="a rectangular sheet of nx x ny cells")
    r.add_argument("--size", type=_pair(float), default=(2.0, 1.0), metavar="WxH",
                   help="width x height (default 2x1)")
    r.add_argument("--cells", type=_pair(int), default=(20, 10), metavar="NXxNY",
                   help="cells across x down (default 20x10)")
    r.add_argument("--center", type=_points, default=[(0.0, 0.0)], metavar="X,Y")
    _common(r, sheet=True)
    d = sub.add_parser("disc", help="a disc of concentric rings")
    d.add_argument("--radius", type=float, default=1.0, help="radius (default 1)")
    d.add_argument("--rings", type=int, default=8, help="rings of particles (default 8)")
    d.add_argument("--center", type=_points, default=[(0.0, 0.0)], metavar="X,Y")
    _common(d, sheet=True)
    g = sub.add_parser("polygon", help="the inside of a simple polygon")
    g.add_argument("--points", type=_points, required=True, metavar="'X,Y X,Y ...'",
                   help="the corners in order")
    g.add_argument("--spacing", type=float, required=True, help="distance between particles")
    _common(g, sheet=True)
    rd = sub.add_parser("rod", help="a rod along a polyline, with bending")
    rd.add_argument("--points", type=_points, required=True, metavar="'X,Y X,Y ...'",
                    help="the polyline's points in order")
    rd.add_argument("--segments", type=int, help="resample into this many equal segments")
    rd.add_argument("--stretch", type=float, default=100.0,
                    help="the springs' alpha (default 100)")
    rd.add_argument("--bend", type=float, default=1.0, help="the hinges' alpha (default 1)")
    rd.add_argument("--density", type=float, default=1.0, help="mass per length (default 1)")
    rd.add_argument("--straight", action="store_true",
                    help="rest shape straight (rest angles 0) instead of the given shape")
    _common(rd, sheet=False)


def main(args: argparse.Namespace) -> int:
    from fosssim.io import save_scene

    out = Path(args.output)
    if out.suffix.lower() not in (".xml", ".json"):
        raise CliError(f"cannot tell the format of '{out}': use a .xml or .json name")
    if out.exists() and not args.force:
        raise CliError(f"{out} exists; use --force to overwrite it")
    for name in ("dt", "duration", "gravity"):
        if not math.isfinite(getattr(args, name)):
            raise CliError(f"--{name} must be a finite number")
    if args.max_particles is not None and args.max_particles < 1:
        raise CliError(f"--max-particles must be at least 1, got {args.max_particles}")
    try:
        scene = _build(args)
    except SceneError as exc:
        # Name the command-line option, not the function parameter.
        raise CliError("; ".join(_option_message(p) if p.kind == "mesh" else str(p)
                                 for p in exc.problems)) from None
    try:
        save_scene(scene, out)
    except OSError as exc:
        raise CliError(f"cannot write {out}: {exc.strerror}") from None
    cst = sum(f.type == "elasticbodycstforce" for f in scene.forces)
    what = f"{cst} triangles" if cst else f"{len(scene.edges)} segments"
    print(f"wrote {out}: {len(scene.particles)} particles, {what}, "
          f"{sum(p.fixed for p in scene.particles)} fixed")
    return 0


_OPTION = {"youngsmodulus": "youngs", "poissonratio": "poisson", "fixed": "fix"}


def _option_message(p: Problem) -> str:
    text = f"--{_OPTION.get(p.attribute or '', p.attribute)}: {p.message}"
    if "particles; the limit is" in p.message:
        text += " (--max-particles N changes the limit)"
    return text


def _build(args: argparse.Namespace) -> Scene:
    from fosssim import mesh

    setup = mesh.Setup(integrator=args.integrator, dt=args.dt, duration=args.duration,
                       gravity=args.gravity)
    fixed = args.fix
    limit = args.max_particles
    if args.shape == "rod":
        scene = mesh.rod(args.points, stretch=args.stretch, bend=args.bend,
                         density=args.density, segments=args.segments,
                         straight=args.straight, setup=setup, fixed=fixed, max_particles=limit)
    else:
        material = mesh.Material(youngsmodulus=args.youngs, poissonratio=args.poisson,
                                 density=args.density)
        common = dict(material=material, setup=setup, fixed=fixed, edges=args.edges,
                      max_particles=limit)
        if args.shape == "rectangle":
            scene = mesh.rectangle(args.size, args.cells, center=_one(args.center), **common)
        elif args.shape == "disc":
            scene = mesh.disc(args.radius, args.rings, center=_one(args.center), **common)
        else:
            scene = mesh.polygon(args.points, args.spacing, **common)
    return scene


def _one(points: list[tuple[float, float]]) -> tuple[float, float]:
    if len(points) != 1:
        raise CliError(f"--center takes one point X,Y, got {len(points)}")
    return points[0]
