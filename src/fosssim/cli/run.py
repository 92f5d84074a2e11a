"""fosssim run: a headless run, with a trajectory file if asked, and users' code if given."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import stat
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fosssim.cli.common import CliError, load, progress_bar, warn

if TYPE_CHECKING:
    from fosssim.catalogue import Catalogue
    from fosssim.impulse import Impulse
    from fosssim.sandbox import SandboxRun
    from fosssim.scene import Scene

NAME = "run"
HELP = "run a scene headless and write its trajectory"
DESCRIPTION = """Run a scene from start to end without drawing, print a one-line summary,
and write the trajectory if -o is given: a .bin in the original program's format
(x, v per frame, impulses where the scene handles collisions), or a .npz with
time, x, v, energies and momentum per frame.
A stable-fluids scene writes the original's fluid frames (the velocity after
diffusion, after advection and at the end of each step, the dye) or their .npz.
A rigid-body scene writes the original's rigid-body file (each body's X, theta,
V, omega, momenta and energies per step) or its .npz.

With --code, the forces and integrators of a Python module join the built-ins (and
replace those of the same name) for this run. The module runs in the same sandbox as
in the web app (a worker process with time, memory, file, process and network limits);
--no-sandbox runs it in this process, for code you trust. A failure of the code, or a
limit it hits, is reported at its line; the trajectory computed so far is kept and the
exit status is 1."""
EXAMPLES = """examples:
  fosssim run scene.xml
  fosssim run scene.xml -o out.bin          # the course's trajectory format
  fosssim run scene.json -o out.npz --duration 2.5
  fosssim run scene.xml --code my_forces.py -o out.bin
  fosssim run scene.xml --code my_forces.py --no-sandbox
"""

# A request to the sandbox takes at most this long by design, far inside its time limit.
_BATCH_SECONDS = 0.25
# Runs longer than this are refused before they start (the course's longest scene takes
# 50,000 steps); --max-steps changes it, --no-step-limit lifts it.
MAX_STEPS = 10_000_000


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.xml or .json)")
    p.add_argument("-o", "--output", metavar="OUT", help="trajectory to write: OUT.bin or OUT.npz")
    p.add_argument("--duration", type=float, metavar="T",
                   help="simulated time in seconds (default: the scene's duration)")
    p.add_argument("--code", metavar="MODULE.py",
                   help="a Python module whose forces and integrators this run uses")
    p.add_argument("--no-sandbox", action="store_true",
                   help="with --code: run the module in this process (trusted code only)")
    p.add_argument("--time-limit", type=float, default=10.0, metavar="SECONDS",
                   help="with --code: wall time the code may take for one step (default 10)")
    p.add_argument("--max-steps", type=int, default=MAX_STEPS, metavar="N",
                   help=f"refuse a run of more than N steps (default {MAX_STEPS:,})")
    p.add_argument("--no-step-limit", action="store_true",
                   help="run however many steps the scene and --duration ask for")
    p.add_argument("--allow-blowup", action="store_true",
                   help="exit 0 even when positions, velocities or energy stop being finite")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


@dataclass
class State:
    """One frame of a run, wherever it was computed."""

    step: int
    t: float
    x: Any
    v: Any
    kinetic: float
    potential: float
    momentum: Any
    impulses: list[Impulse]


class CodeError(Exception):
    """The user's code failed or hit a limit; ``problem`` has ``CodeProblem`` fields."""

    def __init__(self, problem: dict[str, Any]):
        super().__init__(problem["message"])
        self.problem = problem


def report_code_error(problem: dict[str, Any], filename: str) -> None:
    """``fosssim: error in code: FILE:LINE: message`` and the user's traceback lines."""
    where = f"{filename}:{problem['line']}: " if problem.get("line") else f"{filename}: "
    during = f" ({problem['during']})" if problem.get("during") else ""
    print(f"fosssim: error in code{during}: {where}{problem['message']}", file=sys.stderr)
    for e in problem.get("traceback", [])[:-1] if problem.get("line") else []:
        print(f"  {filename}:{e['line']}, in {e['function']}: {e['text']}", file=sys.stderr)


def main(args: argparse.Namespace) -> int:
    if args.no_sandbox and not args.code:
        raise CliError("--no-sandbox goes with --code")
    out = Path(args.output) if args.output else None
    if out is not None and out.suffix.lower() not in (".bin", ".npz"):
        raise CliError(f"cannot tell the format of '{out}': use a .bin or .npz name")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration >= 0):
        raise CliError(f"--duration must be a number >= 0, got {args.duration}")
    if not 0 < args.time_limit <= 3600:
        raise CliError(f"--time-limit must be between 0 and 3600 s, got {args.time_limit}")
    if args.max_steps < 0:
        raise CliError(f"--max-steps must be a number >= 0, got {args.max_steps}")
    if out is not None:
        check_output(out)
    with _terminate_as_interrupt():
        return _main(args, out)


@contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM (a kill) ends the run as Ctrl-C does: the output's previous file is kept."""
    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt
    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def check_output(out: Path) -> None:
    """Refuse, before any work, an output that cannot be written."""
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(f"cannot write {out}: the folder '{parent}' does not exist")
    if out.is_dir():
        raise CliError(f"cannot write {out}: it is a folder")
    if out.exists() and (not os.access(out, os.W_OK) or out.stat().st_mode & 0o222 == 0):
        raise CliError(f"cannot write {out}: the file is read-only; it was kept")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CliError(f"cannot write {out}: the folder '{parent}' is not writable")


def _main(args: argparse.Namespace, out: Path | None) -> int:
    if args.code is None:
        scene = _with_duration(load(args.scene), args.duration)
        if scene.simtype == "stable-fluids":  # another kind of simulation: its own loop
            from fosssim.kinds.fluids.cli import run_fluid
            return run_fluid(args, scene, out)  # type: ignore[arg-type]
        if scene.simtype == "rigid-body":
            from fosssim.kinds.rigid.cli import run_rigid
            return run_rigid(args, scene, out)  # type: ignore[arg-type]
        return _run(args, scene, _local_states(scene, None), out)
    from fosssim.kinds.fluids.xml import is_fluid_file
    from fosssim.kinds.rigid.xml import is_rigid_file
    if is_fluid_file(args.scene):
        raise CliError("--code adds forces and integrators to particle systems; "
                       f"{args.scene} is a stable-fluids scene")
    if is_rigid_file(args.scene):
        raise CliError("--code adds forces and integrators to particle systems; "
                       f"{args.scene} is a rigid-body scene")
    code_path = Path(args.code)
    source = _read_text(code_path, "code file")
    try:
        if args.no_sandbox:
            return _run_trusted(args, source, code_path.name, out)
        return _run_sandboxed(args, source, code_path.name, out)
    except CodeError as exc:
        report_code_error(exc.problem, code_path.name)
        return 1


def _read_text(path: Path, what: str) -> str:
    """A UTF-8 file's text; CliError naming ``what`` and the path when it cannot be read."""
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CliError(f"cannot read the {what} {path}: "
                       f"{getattr(exc, 'strerror', None) or exc}") from None


def _with_duration(scene: Scene, duration: float | None) -> Scene:
    return scene if duration is None else scene.model_copy(update={"duration": duration})


# --- where the frames come from -----------------------------------------------------------


def _local_states(scene: Scene, catalogue: Catalogue | None,
                  filename: str = "") -> Iterator[State]:
    from fosssim.simulation import Simulation
    from fosssim.usercode import problem_of
    sim = Simulation(scene, catalogue)
    steps = sim.num_steps
    try:
        for frame in sim.frames(steps):
            yield State(frame.step, frame.t, frame.x, frame.v, sim.kinetic_energy(),
                        sim.potential_energy(), sim.momentum(), frame.impulses)
    except Exception as exc:
        if catalogue is None:
            raise
        raise CodeError(problem_of(exc, filename, f"step {sim.step_index + 1}")) from None


def _run_trusted(args: argparse.Namespace, source: str, filename: str, out: Path | None) -> int:
    from fosssim.io import load_scene
    from fosssim.usercode import load_user_code, problem_of
    try:
        code = load_user_code(source, filename)
    except Exception as exc:  # noqa: BLE001 - the module's own failure, told at its line
        raise CodeError(problem_of(exc, filename, "loading the code")) from None
    if not Path(args.scene).exists():
        raise CliError(f"no such scene file: {args.scene}")
    scene = _with_duration(load_scene(args.scene, warn, code.catalogue), args.duration)
    return _run(args, scene, _local_states(scene, code.catalogue, filename), out)


def _run_sandboxed(args: argparse.Namespace, source: str, filename: str,
                   out: Path | None) -> int:
    from fosssim.sandbox import CodeFailed, Limits, SandboxRun, WorkerPool, describe
    from fosssim.scene import Scene
    path = Path(args.scene)
    text = _read_text(path, "scene file")
    for m in describe()[1]:
        warn(f"sandbox without {m}")
    pool = WorkerPool(spare=0, limits=Limits(call_seconds=args.time_limit))
    try:
        try:
            run = SandboxRun(pool, source, filename)
            if path.suffix.lower() == ".json":
                try:
                    data = json.loads(text)
                except ValueError as exc:
                    raise CliError(f"{args.scene}: malformed JSON: {exc}") from None
                if isinstance(data, dict) and args.duration is not None:
                    data["duration"] = args.duration
                reply = run.load_scene(data, file=str(path))
            else:
                reply = run.load_scene(xml=text, file=str(path))
        except CodeFailed as exc:
            _print_output(run if "run" in locals() else None)
            raise CodeError(exc.problem) from None
        scene = _with_duration(Scene.model_validate(reply["scene"]), args.duration)
        if args.duration is not None and path.suffix.lower() != ".json":
            run.load_scene(scene.model_dump(mode="json"), file=str(path))
        return _run(args, scene, _sandbox_states(run, scene.num_steps), out)
    finally:
        pool.close()


def _sandbox_states(run: SandboxRun, steps: int) -> Iterator[State]:
    """Every frame, asked for in batches that take about ``_BATCH_SECONDS`` each."""
    from fosssim.sandbox import CodeFailed
    from fosssim.server.stepping import SimulationFailed
    batch, done = 1, 0
    try:
        frames = run.advance_full(0)
        while True:
            for f in frames:
                yield State(f.step, f.t, f.x, f.v, f.kinetic, f.potential, f.momentum, f.impulses)
            _print_output(run)
            if done >= steps:
                return
            start = time.perf_counter()
            k = min(batch, steps - done)
            frames = run.advance_full(k)
            done += k
            took = time.perf_counter() - start
            batch = max(1, min(batch * 2, int(batch * _BATCH_SECONDS / max(took, 1e-6))))
    except SimulationFailed as exc:  # the state blew up: what came before it is kept
        for f in exc.frames:
            yield State(f.step, f.t, f.x, f.v, f.kinetic, f.potential, f.momentum, f.impulses)
        warn(str(exc))
    except CodeFailed as exc:
        for f in exc.frames:  # the states computed before the failure are written too
            yield State(f.step, f.t, f.x, f.v, f.kinetic, f.potential, f.momentum, f.impulses)
        _print_output(run)
        raise CodeError(exc.problem) from None


def _print_output(run: SandboxRun | None) -> None:
    if run is not None:
        text = run.take_output()
        if text:
            sys.stdout.write(text)
            sys.stdout.flush()


# --- where the frames go ------------------------------------------------------------------


class _WriteFailed(Exception):
    """Writing the trajectory failed (a full disc, a file size limit)."""

    def __init__(self, exc: OSError):
        super().__init__(exc.strerror or str(exc))


class AtomicOutput:
    """A trajectory written beside ``out`` under a temporary name, renamed over it at the end.

    Until then ``out``'s previous file is untouched: an interrupted run, a kill or a full
    disc never leaves a truncated trajectory in its place.
    """

    def __init__(self, out: Path):
        from fosssim.io.files import _umask
        self.out = out
        try:
            self.mode = stat.S_IMODE(out.stat().st_mode)
        except FileNotFoundError:
            self.mode = 0o666 & ~_umask()
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp",
                                       dir=out.parent if str(out.parent) else ".")
        except OSError as exc:
            raise CliError(f"cannot write {out}: {exc.strerror or exc}") from None
        os.close(fd)
        self.tmp = Path(tmp)

    def _move(self, to: Path) -> None:
        os.chmod(self.tmp, self.mode)
        os.replace(self.tmp, to)

    def commit(self) -> None:
        self._move(self.out)

    def keep_partial(self) -> Path:
        """The unfinished file under ``OUT.partial``; ``out`` keeps what it had."""
        partial = self.out.with_name(self.out.name + ".partial")
        self._move(partial)
        return partial


@contextmanager
def _sink(scene: Scene, out: Path | None, n: int) -> Iterator[Callable[[State], None]]:
    """A function that writes one frame to ``out`` (.bin as it goes, .npz at the end).

    The run ends one of three ways: it finishes, or the user's code fails (the frames
    computed are the result: renamed over ``out``), or it is interrupted or cannot write
    (they go to ``OUT.partial``, said on stderr, and ``out`` is left as it was).
    """
    if out is None:
        yield lambda s: None
        return
    target = AtomicOutput(out)
    frames = 0
    try:
        with _writer(scene, target.tmp, n, binary=out.suffix.lower() == ".bin") as write:
            def counted(s: State) -> None:
                nonlocal frames
                write(s)
                frames += 1
            yield counted
    except (KeyboardInterrupt, _WriteFailed) as exc:
        partial = target.keep_partial()
        why = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"cannot write {out}: {exc}"
        warn(f"{why}; the {frames:,} frames written are kept in {partial}; "
             f"{out} was left as it was")
        if isinstance(exc, _WriteFailed):
            raise CliError(f"the run stopped: cannot write {out}: {exc}") from None
        raise
    except BaseException:
        target.commit()  # the user's code failed: what it computed is the run's result
        raise
    target.commit()


@contextmanager
def _writer(scene: Scene, path: Path, n: int,
            binary: bool) -> Iterator[Callable[[State], None]]:
    from fosssim.io.trajectory import BinWriter, NpzWriter
    if binary:
        with open(path, "wb") as f:
            writer = BinWriter(f, scene.records_impulses)

            def write(s: State) -> None:
                try:
                    writer.write(s.x, s.v, s.impulses)
                except OSError as exc:
                    raise _WriteFailed(exc) from None
            try:
                yield write
            finally:
                try:
                    f.flush()
                except OSError as exc:
                    raise _WriteFailed(exc) from None
        return
    npz = NpzWriter(scene.integrator.dt, n, scene.records_impulses)
    try:
        yield lambda s: npz.write(s.t, s.x, s.v, s.kinetic, s.potential, s.momentum, s.impulses)
    finally:
        try:
            npz.save(path)  # what was computed is kept, also when the code failed
        except OSError as exc:
            raise _WriteFailed(exc) from None



def _check_steps(args: argparse.Namespace, scene: Scene, out: Path | None) -> None:
    """Refuse up front a run longer than --max-steps, saying what it would have written."""
    steps = scene.num_steps
    if args.no_step_limit or steps <= args.max_steps:
        return
    n = len(scene.particles)
    frame = 32 * n + (4 if scene.records_impulses else 0)  # x and v as float64, a count
    size = f", writing at least {_size((steps + 1) * frame)} to {out}" if out is not None else ""
    raise CliError(f"{Path(args.scene).name}: the run would take {steps:,} steps "
                   f"(duration {scene.duration:g} s / dt {scene.integrator.dt:g}){size}; the "
                   f"limit is {args.max_steps:,} steps: --max-steps N changes it, "
                   "--no-step-limit lifts it")


def _size(nbytes: float) -> str:
    for unit in ("bytes", "kB", "MB", "GB", "TB", "PB"):
        if nbytes < 1000 or unit == "PB":
            return f"{nbytes:,.0f} {unit}" if unit == "bytes" else f"{nbytes:,.1f} {unit}"
        nbytes /= 1000
    return f"{nbytes:,.1f} PB"


def _run(args: argparse.Namespace, scene: Scene, states: Iterator[State], out: Path | None) -> int:
    import numpy as np
    _check_steps(args, scene, out)
    steps = scene.num_steps
    n = len(scene.particles)
    first: State | None = None
    last: State | None = None
    impulses = 0
    diverged: int | None = None
    start = time.perf_counter()
    # A state that blew up is told once at the end, not as numpy's warnings at every step.
    with np.errstate(all="ignore"), _sink(scene, out, n) as write, \
            progress_bar(steps, Path(args.scene).name, not args.quiet) as tick:
        for s in states:
            first = first or s
            last = s
            impulses += len(s.impulses)
            write(s)
            tick(s.step)
            if diverged is None and not (_finite(s.x) and _finite(s.v)
                                         and math.isfinite(s.kinetic + s.potential)):
                diverged = s.step
    wall = time.perf_counter() - start
    assert first is not None and last is not None
    e0, e1 = first.kinetic + first.potential, last.kinetic + last.potential
    rate = steps / wall if wall > 0 else float("inf")
    parts = [f"{Path(args.scene).name}: {steps} steps of {scene.integrator.type} "
             f"(dt {scene.integrator.dt:g}), {n} particles, t = {last.t:g} s",
             f"{wall:.2f} s ({rate:,.0f} steps/s)",
             f"energy {e0:.6g} -> {e1:.6g}"]
    if scene.records_impulses:
        parts.append(f"{impulses} impulses")
    if args.code:
        parts.append(f"code {Path(args.code).name}" + (" (not sandboxed)" if args.no_sandbox
                                                       else " (sandboxed)"))
    if out is not None:
        parts.append(f"wrote {out}")
    print(", ".join(parts), flush=True)
    if diverged is not None:
        what = "warning" if args.allow_blowup else "error"
        print(f"fosssim: {what}: the simulation blew up at step {diverged} "
              f"(t = {diverged * scene.integrator.dt:g} s): positions, velocities or energy "
              f"stopped being finite numbers (energy {e0:.6g} -> {e1:.6g}); try a smaller dt "
              "or an implicit integrator", file=sys.stderr)
        return 0 if args.allow_blowup else 1
    return 0


def _finite(a: Any) -> bool:
    import numpy as np
    with np.errstate(invalid="ignore"):
        return bool(np.isfinite(a).all())
