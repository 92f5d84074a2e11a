"""fosssim grade-all: a folder of submissions against an exercise, on Dask, into a CSV."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fosssim.cli.common import CliError, _is_terminal

NAME = "grade-all"
HELP = "grade a folder of submissions (one .py per student) into a CSV, on Dask"
DESCRIPTION = """Grade every submission of a folder (one .py per student; the student is the
file's name without .py) against an exercise, each in the sandbox with the same rule as
fosssim check, and write one CSV row per student and scene: student, scene, pass,
max_position_residual, max_velocity_residual, accumulated_position_residual,
accumulated_velocity_residual, first_failing_step, error. Prints a summary per student.
Runs on a local Dask cluster of --workers processes by default, or on the Dask cluster
whose scheduler is at --scheduler. A submission that crashes, loops or hits a limit is a
failed row with the reason. Exit status 0 when every row was graded (whether it passed or
not), 2 for a usage error."""
EXAMPLES = """examples:
  fosssim grade-all t1-explicit-euler submissions/ -o results.csv
  fosssim grade-all t1-explicit-euler submissions/ -o results.csv --workers 4 --time-limit 5
  fosssim grade-all ./week3 submissions/ -o results.csv --scheduler tcp://10.0.0.5:8786
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("exercise", help="exercise name or folder")
    p.add_argument("submissions", help="folder with one .py per student")
    p.add_argument("-o", "--output", required=True, metavar="RESULTS.csv", help="the CSV to write")
    p.add_argument("--exercises", action="append", default=[], metavar="DIR",
                   help="a folder of exercise folders (or one exercise folder); repeatable")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 (default: a "
                        "local cluster)")
    p.add_argument("--workers", type=int, default=2, metavar="N",
                   help="processes of the local cluster (default 2)")
    p.add_argument("--time-limit", type=float, default=10.0, metavar="S",
                   help="seconds each request to the sandbox may take (default 10)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    from fosssim.exercises import ExerciseError, resolve_exercise
    from fosssim.exercises.batch import (collect_submissions, grade_all, summary_lines,
                                         write_csv)
    if args.workers < 1:
        raise CliError(f"--workers must be at least 1, got {args.workers}")
    if not (args.time_limit > 0):
        raise CliError(f"--time-limit must be a number of seconds > 0, got {args.time_limit}")
    out = Path(args.output)
    if not out.parent.is_dir():
        raise CliError(f"cannot write {out}: the folder {out.parent} does not exist")
    try:
        exercise = resolve_exercise(args.exercise, [Path(d) for d in args.exercises])
        submissions = collect_submissions(Path(args.submissions))
        bar = None
        if not args.quiet and _is_terminal(sys.stderr):
            from tqdm import tqdm
            bar = tqdm(total=len(submissions), desc=f"grading {exercise.name}",
                       unit="submission", file=sys.stderr, leave=False, dynamic_ncols=True)

        def progress(done: int) -> None:
            if bar is not None:
                bar.update(done - bar.n)

        try:
            result = grade_all(exercise, submissions, scheduler=args.scheduler,
                               workers=args.workers, time_limit=args.time_limit,
                               progress=progress)
        finally:
            if bar is not None:
                bar.close()
    except ExerciseError as exc:
        raise CliError(str(exc)) from None
    try:
        write_csv(result.rows, out)
    except OSError as exc:
        raise CliError(f"cannot write {out}: {exc.strerror or exc}") from None
    for line in summary_lines(result.rows):
        print(line)
    print(f"graded {len(submissions)} submissions in {result.seconds:.1f} s on "
          f"{result.where}; wrote {out}")
    return 0
