"""`fosssim serve`: the errors it gives before it starts."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

from fosssim.cli import main


def test_missing_folder(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["serve", "--no-browser", str(tmp_path / "nope")]) == 2
    assert "no such folder" in capsys.readouterr().err


def test_a_file_instead_of_a_folder(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text("<scene/>")
    assert main(["serve", "--no-browser", str(tmp_path / "a.xml")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err


def test_port_in_use(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        assert main(["serve", "--no-browser", "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"port {port} is in use" in err and "--port" in err and "Traceback" not in err


def test_help_lists_the_options(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["serve", "--help"])
    out = capsys.readouterr().out
    for opt in ("WORKSPACE_DIR", "--port", "--no-browser", "--host"):
        assert opt in out


def test_serve_prints_its_url_and_streams_without_compression(tmp_path: Path) -> None:
    import json

    from websockets.sync.client import connect

    from e2e.harness import Server
    from fosssim.demos import load_demo
    from fosssim.io.json import scene_to_dict
    from fosssim.server import protocol as P

    server = Server(tmp_path, tmp_path / "serve.log")
    try:
        assert f"serving {server.url}, workspace {tmp_path.resolve()}" in server.output()
        # The page's browser offers per-message deflate; the server must turn it down.
        with connect(server.url.replace("http", "ws", 1) + "ws", compression="deflate",
                     max_size=None) as ws:
            assert ws.response.headers.get("Sec-WebSocket-Extensions") is None
            ws.send(json.dumps({"type": "load", "scene": scene_to_dict(load_demo("spring"))}))
            assert json.loads(ws.recv(timeout=30))["type"] == "loaded"
            frame = ws.recv(timeout=30)
            assert isinstance(frame, bytes) and len(frame) == P.FRAME_HEADER_BYTES + 2 * 2 * 4
    finally:
        server.stop()
    assert server.proc.returncode is not None


@pytest.mark.parametrize("argv, words", [
    (["--max-body", "0"], "--max-body must be between 1 and 4096 MiB"),
    (["--max-particles", "0"], "--max-particles must be at least 1"),
])
def test_request_limits_are_checked(capsys: pytest.CaptureFixture[str], argv: list[str],
                                    words: str) -> None:
    assert main(["serve", "--no-browser", *argv]) == 2
    assert words in capsys.readouterr().err
