"""The implicit integrators' sparse solve runs in a sandbox worker (CHOLMOD or qdldl, loaded
before the worker is confined) as in the server's process (PARDISO where MKL is installed)."""

from __future__ import annotations

import numpy as np
import pytest

from fosssim.demos import cloth
from fosssim.io.json import scene_to_dict
from fosssim.sandbox import SandboxRun, WorkerPool, probe
from fosssim.simulation import Simulation

pytestmark = pytest.mark.skipif(not probe().linux, reason="the sandbox's layers are Linux's")


@pytest.mark.parametrize("integrator", ["linearized-implicit-euler", "implicit-euler"])
def test_a_sparse_implicit_scene_steps_in_a_worker_as_here(integrator: str) -> None:
    scene = cloth(12, integrator=integrator, dt=0.01)  # 288 unknowns: the sparse path
    here = Simulation(scene)
    for _ in range(5):
        here.step()
    pool = WorkerPool(spare=0)
    try:
        run = SandboxRun(pool, "import numpy as np\n")
        try:
            run.load_scene(scene_to_dict(scene))
            last = run.advance_full(5)[-1]
            # another solver in the worker: the same to rounding
            np.testing.assert_allclose(last.x, here.x, rtol=0, atol=1e-12)
            np.testing.assert_allclose(last.v, here.v, rtol=0, atol=1e-10)
        finally:
            run.close()
    finally:
        pool.close()
