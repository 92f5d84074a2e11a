"""Finding the course's reference trajectories (../shared/oracle) for tests.

FOSSSIM_ORACLE_DIR names the folder; without it, ../shared/oracle beside the
project is used. Where neither exists the oracle tests skip with a message; where
FOSSSIM_ORACLE_DIR names a folder that does not exist they fail.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def oracle_dir() -> Path | None:
    env = os.environ.get("FOSSSIM_ORACLE_DIR")
    if env:
        return Path(env)  # must exist: tests fail below if not
    default = ROOT.parent / "shared" / "oracle"
    return default if default.is_dir() else None


def oracle_cases(*milestones: str) -> list:
    """pytest params (scene path relative to the oracle) of the MANIFEST rows of ``milestones``."""
    d = oracle_dir()
    if d is None:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason="the course's oracle (../shared/oracle) is not here; set FOSSSIM_ORACLE_DIR"))]
    manifest = d / "MANIFEST.tsv"
    if not manifest.is_file():
        # Collected as a failing case, not silently skipped.
        return [pytest.param(f"<missing {manifest}>", id="oracle-missing")]
    with open(manifest, newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    out = []
    for row in rows:
        scene = row["scene"]
        if scene.split("/")[0] in milestones:
            out.append(pytest.param(scene, id=scene.removesuffix(".xml")))
    return out


def oracle_path(rel: str) -> Path:
    d = oracle_dir()
    assert d is not None
    p = d / rel
    assert p.exists(), f"oracle file {p} does not exist (FOSSSIM_ORACLE_DIR={d})"
    return p
