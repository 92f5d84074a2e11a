"""Numerical kernels of the particle simulator: pure functions over flat arrays.

Every kernel has a plain numpy form and a compiled twin that gives the same bits:

- ``pairs``: per-pair gradients of springs, gravitation and vortices, (K, 2) arrays (numpy).
- ``blocks``: a fixed split of the particles into contiguous blocks, each with the pairs
  (or triples) that touch it (how the compiled kernels use both cores without changing
  any sum's order).
- ``pairs_numba``: the compiled twins: pair gradients gathered per particle in pair
  order (the order of the numpy path's CSR scatter), the all-pairs gravitation using
  the pair symmetry, the fused symplectic Euler step of springs, uniform fields and drag,
  and the general path's update of v and x from a gradient.
- ``collisions_numba``: the compiled twins of collision handling (the grid broad phase,
  continuous-time and hybrid impulses, the penalty force), :func:`compiled_collisions`.
- ``hessians_numba``: the springs' local Hessians for the implicit integrators.
- ``elastic_numba``: the constant strain triangle's and the bending hinge's gradients and
  local Hessians, :func:`compiled_elastic`.
- ``tuning``: one thread or all for a kernel split into blocks, chosen by timing it.
- ``stream``: the STREAM triad, the machine's memory bandwidth as the benchmarks use it.

:func:`compiled` returns the compiled module, or None where numba is not installed or
``FOSSSIM_KERNELS=numpy`` asks for the plain path. The compiled kernels are cached on disk
(numba ``cache=True``, in ``__pycache__`` beside this package, or ``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import glob
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

__all__ = ["compiled", "compiled_collisions", "compiled_elastic", "threads", "threads_for", "warm"]

_loaded: list[ModuleType | None] = []
_copies: list[Path] = []  # cache folders copied by _prepare_cache


def compiled() -> ModuleType | None:
    """``fosssim.kernels.pairs_numba``, or None (no numba, or ``FOSSSIM_KERNELS=numpy``)."""
    if os.environ.get("FOSSSIM_KERNELS", "auto") == "numpy":
        return None
    if not _loaded:
        try:
            import numba  # noqa: F401
        except ImportError:  # numba missing: the numpy path gives the same numbers
            _loaded.append(None)
        else:
            _prepare_cache()
            from fosssim.kernels import pairs_numba

            _loaded.append(pairs_numba)
    return _loaded[0]


def _threading_layer() -> None:
    """numba's threads: OpenMP first, then numba's own work queue, TBB last (unless the
    environment chooses). numba prefers TBB where it is installed, and the ``mkl`` wheel of
    the fast extra brings TBB with it: the kernels' thread split and its measurements were
    made on OpenMP, which is what numba picks without TBB. Set before numba starts its
    threads (at its first parallel call, or ``numba.get_num_threads``)."""
    if "NUMBA_THREADING_LAYER" in os.environ or "NUMBA_THREADING_LAYER_PRIORITY" in os.environ:
        return
    order = ["omp", "workqueue", "tbb"]
    os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = " ".join(order)  # numba reads it at import
    numba = sys.modules.get("numba")
    if numba is not None:  # imported already: its configuration is read at the threads' start
        numba.config.THREADING_LAYER_PRIORITY = order


_threading_layer()


def compiled_collisions() -> ModuleType | None:
    """``fosssim.kernels.collisions_numba``, or None where :func:`compiled` is None."""
    if compiled() is None:
        return None
    from fosssim.kernels import collisions_numba

    return collisions_numba


def compiled_elastic() -> ModuleType | None:
    """``fosssim.kernels.elastic_numba``, or None where :func:`compiled` is None."""
    if compiled() is None:
        return None
    from fosssim.kernels import elastic_numba

    return elastic_numba


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _prepare_cache() -> None:
    """Where the compiled kernels' disk cache is: ``__pycache__`` beside this package when
    it is writable (numba's default), or ``NUMBA_CACHE_DIR`` when set. In a read-only tree
    (the sandbox's workers see the package through a read-only mount) numba would find no
    place at all and refuse to cache; the cached kernels are then copied into a folder of
    the temporary directory, which numba is pointed at, so they load instead of compiling.
    """
    import numba

    here = Path(__file__).resolve().parent
    if numba.config.CACHE_DIR or _writable(here / "__pycache__"):
        return
    folder = Path(tempfile.gettempdir()) / "fosssim-numba-cache"
    # numba's folder for this package's files under CACHE_DIR ("<dir>_<sha1 of path>")
    from numba.core.caching import _CacheLocator

    sub = folder / _CacheLocator.get_suitable_cache_subpath(str(here / "pairs_numba.py"))
    sub.mkdir(parents=True, exist_ok=True)
    for f in glob.glob(str(here / "__pycache__" / "*.nb[ic]")):
        target = sub / os.path.basename(f)
        if not target.exists():
            shutil.copyfile(f, target)
    numba.config.CACHE_DIR = str(folder)
    _copies.append(folder)


_serial_only: list[bool] = []


def threads() -> int:
    """How many threads the compiled kernels split their work for (numba's thread count,
    ``NUMBA_NUM_THREADS``); 1 without numba or after ``warm(parallel=False)``. Only speed
    depends on it."""
    if compiled() is None or _serial_only:
        return 1
    import numba

    return int(numba.get_num_threads())


def threads_for(work: int) -> int:
    """Threads worth using for ``work`` pairs + particles: 1 below the blocks' threshold
    (without asking numba, whose first thread count starts its threads: ~0.4 s)."""
    from fosssim.kernels.blocks import PARALLEL_THRESHOLD

    return threads() if work >= PARALLEL_THRESHOLD else 1


def warm(parallel: bool = True) -> None:
    """Compile (or load from the disk cache) every compiled kernel and start numba's threads.

    ``parallel=False``: the one-thread kernels only, and no threads from then on (the
    sandbox's workers: they call this before they lose their file system, after which a
    kernel can neither be read from the cache nor a thread layer loaded; and a worker's
    session has one core's share anyway); a cache copied into the temporary folder is
    removed once they are loaded.
    """
    if not parallel:
        _serial_only.append(True)
    mod = compiled()
    if mod is not None:
        mod.warm(parallel)
        compiled_collisions().warm(parallel)  # type: ignore[union-attr]
        from fosssim.kernels import hessians_numba

        hessians_numba.warm()
        compiled_elastic().warm(parallel)  # type: ignore[union-attr]
    if not parallel:
        # the kernels are in memory now: the copy would only be left in the worker's folder
        for folder in _copies:
            shutil.rmtree(folder, ignore_errors=True)
