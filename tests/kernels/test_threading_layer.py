"""numba's threads are OpenMP's (or numba's own work queue), not TBB's, even where TBB is
installed (the mkl wheel brings it): the kernels' split and its measurements are OpenMP's."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from helpers import PARALLEL_SUM

pytest.importorskip("numba")

PROBE = "import fosssim.kernels\n" + PARALLEL_SUM + """
assert total(np.ones(1000)) == 1000.0
print(numba.threading_layer())
"""


def test_numba_threads_are_not_tbbs() -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    assert out.stdout.split()[-1] in ("omp", "workqueue"), out.stdout
