"""A server's OpenMP threads sleep between parallel regions rather than spin: it steps at
its pages' pace, and threads spinning through the pauses take a core from the browser and
from the other sessions (``fosssim/server/__init__.py``)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from helpers import PARALLEL_SUM

pytest.importorskip("numba")

PROBE = "import os, time\nimport fosssim.server\nimport fosssim.kernels\n" + PARALLEL_SUM + """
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
def test_a_servers_idle_openmp_threads_sleep_between_regions() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("GOMP_SPINCOUNT", "OMP_WAIT_POLICY")}
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                         check=True, timeout=120)
    spin, busy = out.stdout.split()[-2:]
    assert spin == "10000"
    # Spinning, the second thread keeps most of a core through every 15 ms pause (0.66-1.0
    # measured with OpenMP's default); sleeping, 0.08 of one.
    assert float(busy) < 0.35, out.stdout
