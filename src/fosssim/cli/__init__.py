"""The ``fosssim`` command line. Each subcommand lives in its own module with
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``main(args) -> int``."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from fosssim.cli.common import CliError, report_errors

# Subcommand modules, in the order --help lists them.
COMMANDS = ["run", "grade", "convert", "demo", "mesh", "study", "serve", "check",
            "grade_all"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fosssim",
        description="FOSSSim: run, grade, convert, build and play (in the browser) 2D particle-system scenes.",
        epilog="Run 'fosssim COMMAND --help' for a command's options and examples.",
    )
    from fosssim import __version__
    parser.add_argument("--version", action="version", version=f"fosssim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        mod = importlib.import_module(f"fosssim.cli.{name}")
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.DESCRIPTION,
                           epilog=mod.EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(_main=mod.main)
        _remember_parsers(p)
    return parser


def _remember_parsers(p: argparse.ArgumentParser) -> None:
    """Each (sub)command's parser, in its namespace: a bad option shows that one's usage."""
    p.set_defaults(_parser=p)
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                _remember_parsers(child)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        # argparse would print the top-level usage; the command's own is the useful one.
        getattr(args, "_parser", parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "_main", None):
        parser.print_help()
        return 2
    with report_errors() as status:
        status.code = args._main(args)
    return status.code


__all__ = ["main", "build_parser", "CliError"]

if __name__ == "__main__":
    sys.exit(main())
