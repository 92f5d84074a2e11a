"""gcpause.paused: the collector off within, back as it was after, however reads overlap."""

from __future__ import annotations

import gc
import threading

import pytest

from fosssim import gcpause


def test_the_collector_is_off_within_and_on_after() -> None:
    assert gc.isenabled()
    with gcpause.paused():
        assert not gc.isenabled()
        with gcpause.paused():  # a read within a read (a System built while reading)
            assert not gc.isenabled()
        assert not gc.isenabled()
    assert gc.isenabled()


def test_an_error_within_still_turns_it_back_on() -> None:
    with pytest.raises(ValueError):
        with gcpause.paused():
            raise ValueError("a bad scene")
    assert gc.isenabled()


def test_a_collector_that_was_off_stays_off() -> None:
    gc.disable()
    try:
        with gcpause.paused():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_overlapping_reads_in_threads_turn_it_on_when_the_last_ends() -> None:
    inside, release = threading.Barrier(3), threading.Event()
    seen: list[bool] = []

    def read() -> None:
        with gcpause.paused():
            inside.wait(timeout=10)
            release.wait(timeout=10)
        seen.append(True)

    threads = [threading.Thread(target=read) for _ in range(2)]
    for t in threads:
        t.start()
    inside.wait(timeout=10)  # both are inside
    assert not gc.isenabled()
    release.set()
    for t in threads:
        t.join(timeout=10)
    assert seen == [True, True] and gc.isenabled()


def test_as_a_decorator() -> None:
    @gcpause.paused()
    def read() -> bool:
        return gc.isenabled()

    assert read() is False and gc.isenabled()
