"""Reading and building a large scene with Python's cyclic garbage collector paused.

A 100,000-particle cloth is half a million small objects (particles, edges, forces, their
dicts). The collector runs every few hundred new objects, and its oldest generation, which
it scans whole, every time the objects alive grew by a quarter: reading such a scene spent
about 60 % of its time in collections that found nothing (the objects are a tree; no cycles
become garbage while a scene is read). :func:`paused` turns the collector off for the
duration of a read and back on after it (cycles made meanwhile are collected then).

The collector is the interpreter's, shared by every thread: a count of the reads under way
(behind a lock) turns it back on only when the last one ends, and only if it was on when
the first began.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["paused"]

_lock = threading.Lock()
_depth = 0
_was_enabled = False


@contextmanager
def paused() -> Iterator[None]:
    """The collector off within (a context manager, or a decorator of a function)."""
    global _depth, _was_enabled
    entered = False
    try:  # (counted within, so that an exception from a signal handler, a sandboxed run's
        # time limit, raised while the caller's work runs still ends the pause)
        with _lock:
            if _depth == 0:
                _was_enabled = gc.isenabled()
                gc.disable()
            _depth += 1
            entered = True
        yield
    finally:
        if entered:
            with _lock:
                _depth -= 1
                if _depth == 0 and _was_enabled:
                    gc.enable()
