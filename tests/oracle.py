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


def oracle_reference(rel: str):  # type: ignore[no-untyped-def]
    """(scene, reference trajectory) of the oracle scene ``rel`` (e.g. "t2m1/.../test00.xml")."""
    from fosssim.io import load_scene
    from fosssim.io.trajectory import read_bin

    path = oracle_path(rel)
    scene = load_scene(path)
    return scene, read_bin(path.with_suffix(".bin"), len(scene.particles), scene.records_impulses)


def assert_reference_passes_grading(rel: str) -> None:
    """The course's reference trajectory of ``rel`` grades PASS over all its steps."""
    from fosssim.grading import grade
    from fosssim.simulation import Simulation

    scene, ref = oracle_reference(rel)
    report = grade(Simulation(scene), ref)
    assert report.passed, report.summary()
    assert report.steps == scene.num_steps


def run_oracle_scene(rel: str, out: Path, *args: str):  # type: ignore[no-untyped-def]
    """``fosssim run`` the oracle scene ``rel`` into ``out`` (.bin); the trajectory it wrote."""
    from fosssim.cli import main
    from fosssim.io import load_scene
    from fosssim.io.trajectory import read_bin

    path = oracle_path(rel)
    assert main(["run", str(path), "-o", str(out), "--quiet", *args]) == 0
    scene = load_scene(path)
    return read_bin(out, len(scene.particles), scene.records_impulses)
