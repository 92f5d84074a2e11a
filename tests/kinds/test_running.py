"""The run/grade plumbing shared by the kinds: the step limit, the output written
atomically (kept as OUT.partial when interrupted), the summary line, the blow-up status."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import BinaryIO

import numpy as np
import pytest

from fosssim.cli.common import CliError
from fosssim.kinds.running import (blowup_status, check_step_limit, grade_trajectory_file,
                                   print_summary, write_frames)


def _args(**kw: object) -> argparse.Namespace:
    return argparse.Namespace(**{"scene": "dir/s.xml", "quiet": True, **kw})


def test_the_step_limit() -> None:
    check_step_limit(_args(max_steps=10), 10, 0.1, 0.01, None, lambda: 0.0)
    check_step_limit(_args(max_steps=10, no_step_limit=True), 11, 0.11, 0.01, None, lambda: 0.0)
    with pytest.raises(CliError) as info:
        check_step_limit(_args(max_steps=10), 2_000, 20.0, 0.01, Path("o.bin"), lambda: 3.5e6)
    assert str(info.value) == ("s.xml: the run would take 2,000 steps (duration 20 s / dt 0.01), "
                               "writing 3.5 MB to o.bin; the limit is 10 steps: --max-steps N "
                               "changes it, --no-step-limit lifts it")


class _Npz:
    def __init__(self) -> None:
        self.frames: list[float] = []

    def write(self, state: float) -> None:
        self.frames.append(state)

    def save(self, path: str | Path) -> None:
        with open(path, "wb") as f:
            np.savez(f, x=np.array(self.frames))


def _bin(f: BinaryIO):  # type: ignore[no-untyped-def]
    return lambda state: f.write(np.float64(state).tobytes())


@pytest.mark.parametrize("suffix", [".bin", ".npz"])
def test_frames_go_to_the_file_only_when_committed(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"o{suffix}"
    out.write_bytes(b"previous")

    def loop(write):  # type: ignore[no-untyped-def]
        for k in range(4):
            write(float(k))

    target = write_frames(out, _bin, _Npz, loop)
    assert target is not None and out.read_bytes() == b"previous"
    target.commit()
    x = np.frombuffer(out.read_bytes(), "<f8") if suffix == ".bin" else np.load(out)["x"]
    assert list(x) == [0.0, 1.0, 2.0, 3.0]
    assert write_frames(None, _bin, _Npz, loop) is None   # no file: frames are dropped


def test_an_interrupted_run_keeps_what_it_wrote(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o.bin"
    out.write_bytes(b"previous")

    def loop(write):  # type: ignore[no-untyped-def]
        write(1.0)
        write(2.0)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_frames(out, _bin, _Npz, loop)
    assert out.read_bytes() == b"previous"
    partial = tmp_path / "o.bin.partial"
    assert list(np.frombuffer(partial.read_bytes(), "<f8")) == [1.0, 2.0]
    assert f"kept in {partial}; {out} was left as it was" in capsys.readouterr().err
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_write_error_is_a_clear_error(tmp_path: Path) -> None:
    def loop(write):  # type: ignore[no-untyped-def]
        raise OSError(28, "No space left on device")

    with pytest.raises(CliError, match="cannot write .*o.npz: No space left on device"):
        write_frames(tmp_path / "o.npz", _bin, _Npz, loop)
    assert (tmp_path / "o.npz.partial").exists()


def test_summary_and_blowup(capsys: pytest.CaptureFixture[str]) -> None:
    print_summary(_args(), "4 steps of x", 4, 2.0, ["energy 1 -> 2"], Path("o.npz"))
    assert capsys.readouterr().out == ("s.xml: 4 steps of x, 2.00 s (2 steps/s), "
                                       "energy 1 -> 2, wrote o.npz\n")
    assert blowup_status(_args(), "it blew up") == 1
    assert capsys.readouterr().err == "fosssim: error: it blew up\n"
    assert blowup_status(_args(allow_blowup=True), "it blew up") == 0
    assert "it blew up" in capsys.readouterr().err


class _Report:
    def __init__(self, passed: bool) -> None:
        self.passed = passed

    def summary(self) -> str:
        return "PASS" if self.passed else "FAIL"


def test_grading_a_file(capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[int] = []

    def grade(tick):  # type: ignore[no-untyped-def]
        tick(1)
        seen.append(1)
        return _Report(passed=False)

    assert grade_trajectory_file(_args(), Path("t/o.bin"), 3, 5, grade) == 1
    assert seen == [1] and capsys.readouterr().out == "s.xml vs o.bin: FAIL\n"
    assert grade_trajectory_file(_args(), Path("o.bin"), 3, 5, lambda tick: _Report(True)) == 0
