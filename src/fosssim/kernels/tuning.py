"""How many threads a split kernel runs on, chosen by measuring it (speed only).

A kernel split into blocks (``blocks.split``, ``allpairs_columns``) gives the same bits
on any number of threads: each block writes only its own particles. Whether the second
thread pays depends on the machine at the time: on two idle cores it nearly halves a big
step; on cores that other processes hold, the second thread waits for a time slice at
every step and the step runs several times slower than on one thread. So each split keeps
a :class:`ThreadTuner` that times its own calls: every ``PERIOD`` calls, a round of
``SAMPLES`` calls on each count in turn (alternating, so that both see the same load),
then the faster count (by the medians; more threads by a margin) until the next round.
The first round is followed by a second one soon (``EARLY`` calls in): the first calls of
a run also pay for loading the kernels, starting threads and touching fresh memory, which
can make either count look slower than it is for the next ``PERIOD`` calls.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["ThreadTuner", "numba_threads"]


class ThreadTuner:
    """The thread count for each call of one split kernel: ``most`` or 1, whichever the
    latest measuring round found faster (``most`` until then)."""

    SAMPLES = 3  # timed calls per count in a round: their median decides
    MARGIN = 0.1  # the share by which more threads must be faster to be chosen
    PERIOD = 256  # calls from one round's start to the next (a round costs 1 + 2 SAMPLES)
    EARLY = 32  # the second round's start (measured: a 90,000-triangle sheet's first round
    #             found one thread faster, 1.5 against 1.9 ms, and the later ones two, 0.7
    #             against 1.2)

    def __init__(self, most: int):
        self.most = max(1, int(most))
        self.calls = 0
        self.best = self.most
        self.used: dict[int, int] = {}  # calls made on each count (for the benchmarks)
        self._times: dict[int, list[float]] = {}

    def _phase(self) -> int:
        """Calls since the current round started (rounds at 0, EARLY, EARLY + PERIOD, ...)."""
        if self.calls < self.EARLY:
            return self.calls
        return (self.calls - self.EARLY) % self.PERIOD

    def threads(self) -> int:
        """The count to run this call on."""
        phase = self._phase()
        if self.most == 1 or phase == 0 or phase > 2 * self.SAMPLES:
            # call 0 of a round is not timed: the first one may compile or start threads
            return self.best
        return self.most if phase % 2 else 1

    def record(self, count: int, seconds: float) -> None:
        """The call just made ran on ``count`` threads for ``seconds``."""
        phase = self._phase()
        self.calls += 1
        self.used[count] = self.used.get(count, 0) + 1
        if self.most == 1 or not 1 <= phase <= 2 * self.SAMPLES:
            return
        self._times.setdefault(count, []).append(seconds)
        if phase == 2 * self.SAMPLES:
            # medians, not the least: on shared cores the second thread's time varies most,
            # and its luckiest call says little of the others; and more threads must win
            # by MARGIN, since where they lose they lose several times over
            one, more = _median(self._times[1]), _median(self._times[self.most])
            self.best = self.most if more < (1.0 - self.MARGIN) * one else 1
            self._times = {}

    def run(self, kernel: Callable[[int], None]) -> None:
        """Call ``kernel(threads)`` on the chosen count, timing it."""
        n = self.threads()
        start = time.perf_counter()
        kernel(n)
        self.record(n, time.perf_counter() - start)


def _median(times: list[float]) -> float:
    return sorted(times)[len(times) // 2]


@contextmanager
def numba_threads(n: int) -> Iterator[None]:
    """numba's thread count for the prange loops run inside (this thread's setting only)."""
    import numba

    before = numba.get_num_threads()
    if n == before:
        yield
        return
    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(before)
