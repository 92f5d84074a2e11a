"""The course's stable-fluids scenes (../shared/oracle/t5m1) as pytest cases."""

from __future__ import annotations

import csv

import pytest

from oracle import oracle_dir

# The oracle keeps the first 10 steps (11 frames) of the original's 31: graded as 0.1 s runs.
ORACLE_DURATION = "0.1"
ORACLE_FRAMES = 11


def t5m1_cases() -> list:
    """pytest params (scene path relative to the oracle) of t5m1/MANIFEST.tsv."""
    d = oracle_dir()
    if d is None:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason="the course's oracle (../shared/oracle) is not here; set FOSSSIM_ORACLE_DIR"))]
    manifest = d / "t5m1" / "MANIFEST.tsv"
    if not manifest.is_file():
        return [pytest.param(f"<missing {manifest}>", id="oracle-missing")]
    with open(manifest, newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return [pytest.param(f"t5m1/{r['scene']}", id=r["scene"].removesuffix(".xml")) for r in rows]
