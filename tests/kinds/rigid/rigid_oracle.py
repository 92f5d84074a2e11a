"""The rigid-body scenes of the oracle (../shared/oracle/t3) as pytest cases."""

from __future__ import annotations

import csv

import pytest

from oracle import oracle_dir

NO_ORACLE = "the course's oracle (../shared/oracle) is not here; set FOSSSIM_ORACLE_DIR"

# For the tests that read one oracle file by name: skipped where the oracle is absent, failing
# where FOSSSIM_ORACLE_DIR names a folder that does not exist (oracle_dir() is not None then).
needs_oracle = pytest.mark.skipif(oracle_dir() is None, reason=NO_ORACLE)


def t3_cases() -> list:
    """pytest params (scene path relative to the oracle) of t3/MANIFEST.tsv."""
    d = oracle_dir()
    if d is None:
        return [pytest.param(None, 0, 0, 0, marks=pytest.mark.skip(reason=NO_ORACLE))]
    manifest = d / "t3" / "MANIFEST.tsv"
    if not manifest.is_file():
        # collected as a failing case, not silently skipped
        return [pytest.param(f"<missing {manifest}>", 0, 0, 0, id="oracle-missing")]
    with open(manifest, newline="") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return [pytest.param(f"t3/{r['scene']}", int(r["bodies"]), int(r["steps"]), int(r["bytes"]),
                         id=r["scene"].removesuffix(".xml")) for r in rows]
