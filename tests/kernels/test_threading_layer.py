"""numba's threads are OpenMP's (or numba's own work queue), not TBB's, even where TBB is
installed (the mkl wheel brings it): the kernels' split and its measurements are OpenMP's.
Between parallel regions they sleep rather than spin (a server pacing its frames)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytest.importorskip("numba")

PROBE = """
import numba, numpy as np
import fosssim.kernels

@numba.njit(parallel=True)
def total(a):
    s = 0.0
    for i in numba.prange(a.size):
        s += a[i]
    return s

assert total(np.ones(1000)) == 1000.0
print(numba.threading_layer())
"""


def test_numba_threads_are_not_tbbs() -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    assert out.stdout.split()[-1] in ("omp", "workqueue"), out.stdout


IDLE_PROBE = """
import os, time
import numba, numpy as np
import fosssim.kernels

@numba.njit(parallel=True)
def total(a):
    s = 0.0
    for i in numba.prange(a.size):
        s += a[i]
    return s

a = np.ones(1_000_000)
total(a)
numba.set_num_threads(2)
c0, w0 = time.process_time(), time.perf_counter()
for _ in range(40):  # a region, then a pause: as a server paces its frames
    total(a)
    time.sleep(0.015)
print(os.environ.get("GOMP_SPINCOUNT"), (time.process_time() - c0) / (time.perf_counter() - w0))
"""


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: no second thread to spin")
def test_idle_openmp_threads_sleep_between_regions() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY")}
    out = subprocess.run([sys.executable, "-c", IDLE_PROBE], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    spin, busy = out.stdout.split()[-2:]
    assert spin == "10000"
    # Spinning, the second thread keeps most of a core through every 15 ms pause (0.66-1.0
    # measured with OpenMP's default); sleeping, 0.08 of one.
    assert float(busy) < 0.35, out.stdout
