"""The compiled kernels load from the disk cache, also where the package is read-only (the
sandbox's workers), and the sandboxed run of a user's module uses them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fosssim
from fosssim import kernels

PROBE = r"""
import numba
from fosssim import kernels
kernels.warm()
from fosssim.kernels import pairs_numba as P
misses = {name: dict(d.stats.cache_misses) for name, d in vars(P).items()
          if isinstance(d, numba.core.registry.CPUDispatcher) and d.stats.cache_misses}
hits = sum(sum(d.stats.cache_hits.values()) for d in vars(P).values()
           if isinstance(d, numba.core.registry.CPUDispatcher))
print("cache", numba.config.CACHE_DIR or "in-tree", "hits", hits, "misses", misses)
"""


@pytest.mark.skipif(shutil.which("bwrap") is None, reason="needs bubblewrap for a read-only mount")
def test_kernels_load_from_the_cache_in_a_read_only_tree() -> None:
    kernels.warm()  # fills the in-tree cache, as the sandbox's pool does before its workers
    src = str(Path(fosssim.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": src}
    env.pop("NUMBA_CACHE_DIR", None)
    # A fresh /tmp (where the copy must go); a checkout or a Python that lives under /tmp is
    # mounted back over it, read-only like the rest.
    back = sorted({q for q in (src, sys.prefix, sys.base_prefix) if q.startswith("/tmp/")})
    out = subprocess.run(["bwrap", "--ro-bind", "/", "/", "--tmpfs", "/tmp",
                          *[a for q in back for a in ("--ro-bind", q, q)], "--dev", "/dev",
                          "--proc", "/proc", sys.executable, "-c", PROBE],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    line = out.stdout.strip().splitlines()[-1]
    assert line.startswith("cache /tmp/fosssim-numba-cache")  # the copy, not the tree
    assert "misses {}" in line and " hits 0 " not in line  # nothing compiled: all loaded


WIND = """
import numpy as np
import fosssim
from fosssim import Param


@fosssim.register_force
class Wind(fosssim.Force):
    \"\"\"A push (fx, fy) on every particle, written in numpy.\"\"\"

    xml_name = "wind"
    order = 3
    has_hess_x = False
    params = (Param("fx"), Param("fy"))

    def __init__(self, instances, system):
        super().__init__(instances, system)
        self.f = np.array([[p["fx"], p["fy"]] for p in instances])

    def add_gradient(self, x, v, grad):
        for f in self.f:
            grad -= np.tile(f, len(x) // 2)
"""


def test_a_sandboxed_users_force_runs_beside_the_compiled_springs(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A user's numpy force next to built-in springs: the sandboxed run is the in-process
    run, compiled or not (FOSSSIM_KERNELS=numpy), bit for bit."""
    from fosssim.cli import main
    from fosssim.io.trajectory import read_npz

    g = 8
    parts = ['<scene><duration time="0.05"/><integrator type="symplectic-euler" dt="0.001"/>']
    parts += [f'<particle m="1" px="{c * 0.1}" py="{-r * 0.1}" vx="0" vy="0" '
              f'fixed="{1 if r == 0 else 0}"/>' for r in range(g) for c in range(g)]
    pairs = [(p, q) for p in range(g * g)
             for q in ([p + 1] if (p % g) + 1 < g else []) + ([p + g] if p + g < g * g else [])]
    parts += [f'<edge i="{p}" j="{q}"/>' for p, q in pairs]
    parts += [f'<springforce edge="{e}" k="200" l0="0.1" b="0.5"/>' for e in range(len(pairs))]
    parts += ['<simplegravity fx="0" fy="-9.81"/>', '<wind fx="1.5" fy="0.25"/>', "</scene>"]
    scene = tmp_path / "cloth.xml"
    scene.write_text("\n".join(parts))
    module = tmp_path / "wind.py"
    module.write_text(WIND)
    runs = []
    for mode, env in (([], "auto"), (["--no-sandbox"], "auto"), (["--no-sandbox"], "numpy")):
        monkeypatch.setenv("FOSSSIM_KERNELS", env)
        out = tmp_path / f"run{len(runs)}.npz"
        assert main(["run", str(scene), "--code", str(module), "-o", str(out), "--quiet",
                     *mode]) == 0
        runs.append(read_npz(out))
    for r in runs[1:]:
        assert np.array_equal(runs[0].x, r.x) and np.array_equal(runs[0].v, r.v)
    assert runs[0].x.shape[0] == 51 and not np.array_equal(runs[0].x[0], runs[0].x[-1])
