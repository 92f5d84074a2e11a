"""What `fosssim run`, `convert` and `grade` do with their files and exit statuses when
things go wrong: no file lost, nothing unbounded, no success claimed for a failure."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fosssim.cli import main
from fosssim.demos import load_demo
from fosssim.io import save_scene
from fosssim.io.trajectory import read_bin, write_bin

PREVIOUS = b"the previous trajectory, which must survive"


@pytest.fixture
def spring(tmp_path: Path) -> Path:
    p = tmp_path / "spring.xml"
    save_scene(load_demo("spring"), p)
    return p


def _start_run(spring: Path, out: Path) -> subprocess.Popen[str]:
    code = "import sys; from fosssim.cli import main; sys.exit(main())"
    return subprocess.Popen([sys.executable, "-c", code, "run", str(spring), "-o", str(out),
                             "--duration", "1e5", "--no-step-limit"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_frames(folder: Path, proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if any(p.stat().st_size > 100_000 for p in folder.glob(".*.tmp")):
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("the run wrote nothing")


def _wait_for_cpu(proc: subprocess.Popen[str], seconds: float) -> None:
    """Wait until the run has had ``seconds`` of processor time (imports, then steps):
    on a loaded machine wall time says nothing of how far it got."""
    tick = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:  # utime + stime
            return
        time.sleep(0.05)
    raise AssertionError(f"the run had not had {seconds} s of processor time after 120 s")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "kill"])
@pytest.mark.parametrize("suffix", [".bin", ".npz"])
def test_an_interrupted_run_keeps_the_previous_file(tmp_path: Path, spring: Path, sig: int,
                                                    suffix: str) -> None:
    out = tmp_path / f"x{suffix}"
    out.write_bytes(PREVIOUS)
    proc = _start_run(spring, out)
    if suffix == ".bin":
        _wait_for_frames(tmp_path, proc)
    else:
        _wait_for_cpu(proc, 3.0)  # .npz frames are kept in memory until the end
    proc.send_signal(sig)
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=20)
    assert time.monotonic() - t0 < 5, "the run did not answer the signal at once"
    assert proc.returncode == 130, err
    assert out.read_bytes() == PREVIOUS
    partial = tmp_path / f"x{suffix}.partial"
    assert f"kept in {partial}" in err and f"{out} was left as it was" in err
    assert "Traceback" not in err
    if suffix == ".bin":
        frames = read_bin(partial, 2, with_impulses=False).num_frames
        assert frames > 10
    else:
        assert np.load(partial)["x"].shape[0] > 10
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_finished_run_replaces_the_file_and_keeps_its_permissions(tmp_path: Path,
                                                                    spring: Path) -> None:
    out = tmp_path / "x.bin"
    out.write_bytes(PREVIOUS)
    out.chmod(0o640)
    assert main(["run", str(spring), "-o", str(out), "--duration", "0.1", "--quiet"]) == 0
    assert read_bin(out, 2, with_impulses=False).num_frames == 11
    assert out.stat().st_mode & 0o777 == 0o640
    assert not list(tmp_path.glob(".*.tmp")) and not list(tmp_path.glob("*.partial"))


@pytest.mark.parametrize("suffix", [".bin", ".npz"])
def test_a_full_disc_stops_the_run_and_keeps_what_it_wrote(
        tmp_path: Path, spring: Path, suffix: str, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    from fosssim.io import trajectory

    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    if suffix == ".bin":
        real = trajectory.BinWriter.write
        calls = {"n": 0}

        def write(self: trajectory.BinWriter, *args: object) -> None:
            calls["n"] += 1
            if calls["n"] > 5:
                full()
            real(self, *args)  # type: ignore[arg-type]
        monkeypatch.setattr(trajectory.BinWriter, "write", write)
    else:
        monkeypatch.setattr(trajectory.NpzWriter, "save", full)
    out = tmp_path / f"x{suffix}"
    out.write_bytes(PREVIOUS)
    assert main(["run", str(spring), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "the run stopped" in err
    assert f"kept in {out}.partial" in err
    assert out.read_bytes() == PREVIOUS
    if suffix == ".bin":
        assert read_bin(Path(f"{out}.partial"), 2, with_impulses=False).num_frames == 5


@pytest.mark.parametrize("suffix", [".bin", ".npz"])
@pytest.mark.parametrize("case", ["missing folder", "read-only file", "a folder"])
def test_outputs_are_checked_before_the_run(tmp_path: Path, spring: Path, suffix: str, case: str,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    if case == "missing folder":
        out = tmp_path / "nowhere" / f"x{suffix}"
    elif case == "read-only file":
        out = tmp_path / f"x{suffix}"
        out.write_bytes(PREVIOUS)
        out.chmod(0o444)
    else:
        out = tmp_path / f"x{suffix}"
        out.mkdir()
    t0 = time.perf_counter()
    # 10 million steps: a check after the run would take minutes.
    assert main(["run", str(spring), "-o", str(out), "--duration", "1e5", "--quiet"]) == 2
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err
    assert err.startswith(f"fosssim: error: cannot write {out}"), err
    assert {"missing folder": "does not exist", "read-only file": "read-only",
            "a folder": "is a folder"}[case] in err
    if case == "read-only file":
        assert out.read_bytes() == PREVIOUS


def test_a_run_too_long_is_refused_with_its_steps_and_file_size(
        tmp_path: Path, spring: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x.bin"
    t0 = time.perf_counter()
    assert main(["run", str(spring), "--duration", "1e12", "-o", str(out), "--quiet"]) == 2
    assert time.perf_counter() - t0 < 5
    err = capsys.readouterr().err
    assert "would take 100,000,000,000,000 steps" in err
    assert "writing at least 6.4 PB to" in err
    assert "the limit is 10,000,000 steps" in err and "--no-step-limit" in err
    assert not out.exists()
    assert main(["run", str(spring), "--duration", "0.1", "--max-steps", "5", "--quiet"]) == 2
    assert "would take 10 steps" in capsys.readouterr().err
    assert main(["run", str(spring), "--duration", "0.1", "--max-steps", "10", "--quiet"]) == 0


def test_an_overflowing_dt_is_a_blow_up(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "huge.xml"
    p.write_text('<scene><duration time="1e300"/><integrator type="explicit-euler" dt="1e300"/>'
                 '<particle m="1" px="0" py="0" vx="1" vy="0" fixed="0"/>'
                 '<particle m="1" px="1.5" py="0" vx="0" vy="0" fixed="0"/><edge i="0" j="1"/>'
                 '<springforce edge="0" k="1000" l0="1"/></scene>')
    assert main(["run", str(p), "--quiet"]) == 1
    captured = capsys.readouterr()
    assert "-> inf" in captured.out
    assert captured.err.strip().splitlines()[-1].startswith("fosssim: error: the simulation blew up")


def test_convert_refuses_to_replace_without_force(tmp_path: Path, spring: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "s.json"
    target.write_text("mine")
    assert main(["convert", str(spring), str(target)]) == 2
    assert "exists; use --force to replace it" in capsys.readouterr().err
    assert target.read_text() == "mine"
    target.chmod(0o444)
    assert main(["convert", str(spring), str(target), "--force"]) == 2
    assert "read-only; it was kept" in capsys.readouterr().err
    assert target.read_text() == "mine"
    target.chmod(0o644)
    assert main(["convert", str(spring), str(target), "--force"]) == 0
    assert target.read_text().startswith("{")
    assert main(["convert", str(spring), str(tmp_path / "no" / "s.xml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_grade_fails_nan_and_inf_and_says_so(tmp_path: Path, spring: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    ref = tmp_path / "ref.bin"
    assert main(["run", str(spring), "-o", str(ref), "--quiet"]) == 0
    t = read_bin(ref, 2, with_impulses=False)
    for k, bad in ((5, np.nan), (7, np.inf)):
        x = t.x.copy()
        x[k, 0] = bad
        sub = tmp_path / f"bad{k}.bin"
        write_bin(sub, x, t.v)
        with _no_warnings():
            assert main(["grade", str(spring), str(sub), "--quiet"]) == 1
        out = capsys.readouterr()
        assert "RuntimeWarning" not in out.err
        rows = {line.split()[1] + " " + line.split()[2]: line for line in out.out.splitlines()
                if line.strip().startswith(("ok", "FAIL")) and len(line.split()) > 3}
        for name in ("accumulated position", "maximum position"):
            assert rows[name].strip().startswith("FAIL"), out.out
            assert "nan" in rows[name] or "inf" in rows[name], out.out
        assert out.out.strip().endswith("FAIL")


class _no_warnings:
    """Fails if numpy (or anything) warns inside the block."""

    def __enter__(self) -> None:
        import warnings
        self._cm = warnings.catch_warnings()
        self._cm.__enter__()
        warnings.simplefilter("error")

    def __exit__(self, *exc: object) -> None:
        self._cm.__exit__(*exc)


def test_the_progress_bar_is_only_drawn_on_a_terminal(tmp_path: Path, spring: Path) -> None:
    code = "import sys; from fosssim.cli import main; sys.exit(main())"
    # about 2 s of steps: the bar would show after its 1 s delay
    r = subprocess.run([sys.executable, "-c", code, "run", str(spring), "--duration", "400"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr and "step/s" not in r.stderr


def test_a_step_count_too_large_for_a_float_is_refused(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "forever.xml"
    p.write_text('<scene><duration time="1e300"/><integrator type="explicit-euler" dt="1e-10"/>'
                 '</scene>')
    assert main(["run", str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "the limit is 10,000,000 steps" in err and "Traceback" not in err
