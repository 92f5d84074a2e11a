"""fosssim convert: XML <-> JSON."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from fosssim.cli.common import CliError, load

NAME = "convert"
HELP = "convert a scene between FOSSSim XML and JSON"
DESCRIPTION = """Convert a scene file; the formats are told by the names' extensions.
Every default is written out, so the result reads back as the same scene. The
output is written atomically: on any error an existing file is left as it was.
An existing target is replaced only with --force, and never when it is read-only."""
EXAMPLES = """examples:
  fosssim convert scene.xml scene.json
  fosssim convert scene.json scene.xml
  fosssim convert scene.json scene.xml --force   # replace scene.xml
"""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("source", help="scene to read (.xml or .json)")
    p.add_argument("target", help="scene to write (.xml or .json)")
    p.add_argument("--force", action="store_true", help="replace TARGET if it exists")


def main(args: argparse.Namespace) -> int:
    from fosssim.io import save_scene

    target = Path(args.target)
    if target.suffix.lower() not in (".xml", ".json"):
        raise CliError(f"cannot tell the format of '{target}': use a .xml or .json name")
    if target.is_dir():
        raise CliError(f"cannot write {target}: it is a folder")
    if target.exists():
        if not args.force:
            raise CliError(f"{target} exists; use --force to replace it")
        if not os.access(target, os.W_OK) or target.stat().st_mode & 0o222 == 0:
            raise CliError(f"cannot write {target}: the file is read-only; it was kept")
    if not target.parent.is_dir() and str(target.parent):
        raise CliError(f"cannot write {target}: the folder '{target.parent}' does not exist")
    scene = load(args.source)
    try:
        save_scene(scene, target)
    except OSError as exc:
        raise CliError(f"cannot write {target}: {exc.strerror}") from None
    print(f"wrote {target}")
    return 0
