"""fosssim study: measured convergence orders (and stable dt) of integrators on a scene."""

from __future__ import annotations

import argparse
import csv
import io
import math
from pathlib import Path
from typing import TYPE_CHECKING

from fosssim.cli.common import CliError, load, progress_bar

if TYPE_CHECKING:
    from fosssim.study import ConvergenceResult, StabilityResult

NAME = "study"
HELP = "measure integrators' convergence order (and largest stable dt) on a scene"
DESCRIPTION = """Run the scene to its end time at dt, dt/2, dt/4, ... (--levels of them) with each
integrator, measure the error at the end time against a fine reference (the largest
position error over particles; the reference is classical RK4 at half the finest dt,
or with collisions the same integrator 16 times finer), and fit the order: the
least-squares slope of log(error) against log(dt) over the 3 finest dts.
Writes FILE.csv (integrator, dt, steps, error, order, largest_stable_dt: one row per
integrator and dt) and FILE.png beside it (log-log error against dt, the orders in
the legend), and prints one row per integrator with its order.

With --stability, also finds each integrator's largest stable dt by bisection, with
this blow-up criterion: within the scene's whole duration (not --end-time, which is
where errors are measured), x or v becomes non-finite, the integrator fails, or the
total energy moves from its start by more than --energy-factor (100) times the
start's energy scale K(0) + |U(0)|."""
EXAMPLES = """examples:
  fosssim study spring.xml -o spring.csv
  fosssim study spring.xml -o s.csv --integrators explicit-euler,symplectic-euler --levels 4
  fosssim study orbit.xml -o orbit.csv --end-time 2 --stability
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.xml or .json)")
    p.add_argument("-o", "--output", metavar="FILE.csv", required=True,
                   help="the CSV to write; the plot goes to FILE.png beside it")
    p.add_argument("--integrators", metavar="A,B,...",
                   help="integrators to study, comma-separated (default: the scene's)")
    p.add_argument("--levels", type=int, default=5, metavar="N",
                   help="time steps in the sweep: dt, dt/2, ... dt/2^(N-1) (default 5, 2..12)")
    p.add_argument("--end-time", type=float, metavar="T",
                   help="time at which errors are measured, s (default: the scene's duration)")
    p.add_argument("--reference", choices=("auto", "rk4", "fine"), default="auto",
                   help="rk4: RK4 at half the finest dt; fine: the same integrator 16x finer; "
                        "auto (default): rk4 unless the scene handles collisions")
    p.add_argument("--stability", action="store_true",
                   help="also find each integrator's largest stable dt by bisection")
    p.add_argument("--dt-lo", type=float, metavar="DT",
                   help="with --stability: smallest dt tried, must be stable (default: dt/8)")
    p.add_argument("--dt-hi", type=float, metavar="DT",
                   help="with --stability: largest dt tried (default: the scene's duration)")
    p.add_argument("--energy-factor", type=float, default=100.0, metavar="K",
                   help="with --stability: the energy drift that counts as blowing up (default 100)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from fosssim.catalogue import Catalogue
    from fosssim.cli.run import check_output
    from fosssim.study import StudyError, convergence, stability

    out = Path(args.output)
    if out.suffix.lower() != ".csv":
        raise CliError(f"-o {args.output}: the output must be a .csv file (the plot goes "
                       "beside it as .png)")
    png = out.with_suffix(".png")
    check_output(out)
    check_output(png)
    scene = load(args.scene)
    if getattr(scene, "simtype", "") == "stable-fluids":
        raise CliError(f"{args.scene} is a stable-fluids scene; studies of integrators are for "
                       "particle-system scenes")
    catalogue = Catalogue.builtin()
    names = ([n.strip() for n in args.integrators.split(",") if n.strip()]
             if args.integrators is not None else [scene.integrator.type])
    if not names:
        raise CliError("--integrators names no integrator; give e.g. explicit-euler,symplectic-euler")
    if len(set(names)) != len(names):
        raise CliError(f"--integrators names an integrator twice: {args.integrators}")
    try:
        with progress_bar(1000, "convergence", enabled=not args.quiet) as bar:
            conv = convergence(scene, catalogue, names, levels=args.levels,
                               end_time=args.end_time, reference=args.reference,
                               progress=lambda done, stage: bar(int(1000 * done)))
        stab: dict[str, StabilityResult] = {}
        if args.stability:
            for name in names:
                with progress_bar(1000, f"stability of {name}", enabled=not args.quiet) as bar:
                    stab[name] = stability(scene, catalogue, name, args.dt_lo, args.dt_hi,
                                           energy_factor=args.energy_factor,
                                           progress=lambda done, stage: bar(int(1000 * done)))
    except StudyError as exc:
        raise CliError(str(exc)) from None

    from fosssim.io.files import write_atomic
    write_atomic(out, csv_text(conv, stab).encode())
    write_atomic(png, plot_png(conv, stab, title=Path(args.scene).name))
    print(table(conv, stab))
    print(f"error: {conv.norm}; reference: {conv.reference}; order: {conv.fit_rule}")
    if stab:
        print(f"stability: {next(iter(stab.values())).criterion}")
    print(f"wrote {out} and {png}")
    return 0


def _num(x: float | None) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else repr(float(x))


def csv_text(conv: ConvergenceResult, stab: dict[str, StabilityResult]) -> str:
    """One row per integrator and dt: integrator, dt, steps, error, order, largest_stable_dt
    (empty where not measured; an error that blew up is 'nan')."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["integrator", "dt", "steps", "error", "order", "largest_stable_dt"])
    for ic in conv.integrators:
        st = stab.get(ic.integrator)
        for p in ic.points:
            w.writerow([ic.integrator, repr(p.dt), p.steps,
                        "nan" if math.isnan(p.error) else repr(p.error), _num(ic.order),
                        _num(st.largest_stable_dt) if st else ""])
    return buf.getvalue()


def table(conv: ConvergenceResult, stab: dict[str, StabilityResult]) -> str:
    """The printed table: one row per integrator, its order in the column ``order``."""
    head = ["integrator", "order", "error at dt", "error at finest dt"]
    if stab:
        head.append("largest stable dt")
    rows = []
    for ic in conv.integrators:
        first, last = ic.points[0], ic.points[-1]
        row = [ic.integrator, "-" if ic.order is None else f"{ic.order:.3f}",
               f"{first.error:.3e} ({first.dt:g})", f"{last.error:.3e} ({last.dt:g})"]
        if stab:
            st = stab[ic.integrator]
            row.append("none found" if st.largest_stable_dt is None else
                       (f">= {st.largest_stable_dt:.6g}" if st.smallest_unstable_dt is None
                        else f"{st.largest_stable_dt:.6g}"))
        rows.append(row)
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in [head, *rows]]
    return "\n".join(lines)


def plot_png(conv: ConvergenceResult, stab: dict[str, StabilityResult], title: str = "") -> bytes:
    """Log-log error against dt per integrator (order in the legend), as PNG bytes."""
    import matplotlib
    matplotlib.use("Agg")  # files only, never a window
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8), dpi=100)
    ax = fig.subplots()
    for ic in conv.integrators:
        pts = [p for p in ic.points if math.isfinite(p.error) and p.error > 0]
        order = "order -" if ic.order is None else f"order {ic.order:.2f}"
        label = f"{ic.integrator} ({order})"
        st = stab.get(ic.integrator)
        if st is not None and st.largest_stable_dt is not None:
            label += f", stable dt {'>= ' if st.smallest_unstable_dt is None else '<= '}" \
                     f"{st.largest_stable_dt:.3g}"
        line, = ax.loglog([p.dt for p in pts], [p.error for p in pts], "o-", label=label)
        if st is not None and st.largest_stable_dt is not None and st.smallest_unstable_dt:
            ax.axvline(st.largest_stable_dt, color=line.get_color(), linestyle=":", linewidth=1)
    ax.set_xlabel("dt (s)")
    ax.set_ylabel(f"error at t = {conv.end_time:g} s (max position error)")
    ax.set_title(f"Convergence{': ' + title if title else ''}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
