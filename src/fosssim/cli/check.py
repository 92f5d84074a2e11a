"""fosssim check: a user's module against an exercise, scene by scene."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fosssim.cli.common import CliError

NAME = "check"
HELP = "check your code against an exercise (the course's per-step rule)"
DESCRIPTION = """Check a module of yours against an exercise: for every scene of the exercise,
your code runs in the sandbox, starts each step from the reference's state, takes one step,
and is compared with the reference's next state (the course's grader's rule and tolerances:
1e-10 per step, 1e-6 accumulated, and the impulses). Prints a table of the scenes, what
differs at the first failing step, and PASS or FAIL. Exit status 0 only on PASS, 1 when the
check fails, 2 for a usage error (an unknown exercise, a missing file).
EXERCISE is the name of a shipped exercise (fosssim check --list), one in a folder given
with --exercises, or the path of an exercise folder."""
EXAMPLES = """examples:
  fosssim check --list
  fosssim check t1-explicit-euler --code my_euler.py
  fosssim check ./my-exercise --code solution.py --time-limit 20
  fosssim check week3 --exercises course/exercises --code solution.py --json
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("exercise", nargs="?", help="exercise name or folder")
    p.add_argument("--code", metavar="MODULE.py", help="your module (forces, integrators, hooks)")
    p.add_argument("--list", action="store_true", help="list the exercises and exit")
    p.add_argument("--exercises", action="append", default=[], metavar="DIR",
                   help="a folder of exercise folders (or one exercise folder); repeatable")
    p.add_argument("--time-limit", type=float, default=10.0, metavar="S",
                   help="seconds each request to the sandbox may take (default 10)")
    p.add_argument("--no-sandbox", action="store_true",
                   help="run the code in this process (code you trust only: no limits)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def main(args: argparse.Namespace) -> int:
    from fosssim.exercises import (ExerciseError, check_exercise, describe_report,
                                   find_exercises, resolve_exercise)
    extra = [Path(d) for d in args.exercises]
    try:
        if args.list:
            for ex in find_exercises(extra):
                print(f"{ex.name:<24} {ex.theme:<8} {ex.title}  ({len(ex.scenes)} scenes)")
            return 0
        if not args.exercise:
            raise CliError("name an exercise (fosssim check --list shows them) and give "
                           "--code MODULE.py")
        if not args.code:
            raise CliError("--code MODULE.py is needed: the module to check")
        if not (args.time_limit > 0):
            raise CliError(f"--time-limit must be a number of seconds > 0, got {args.time_limit}")
        exercise = resolve_exercise(args.exercise, extra)
        path = Path(args.code)
        if not path.is_file():
            raise CliError(f"no such file: {path}")
        try:
            source = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise CliError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") \
                from None
        report = check_exercise(exercise, source, time_limit=args.time_limit,
                                sandbox=not args.no_sandbox, filename=path.name)
    except ExerciseError as exc:
        raise CliError(str(exc)) from None
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print(describe_report(report))
    return 0 if report.passed else 1
