"""Starting ``fosssim serve`` and Debian's Chromium: shared by the browser tests and benchmarks."""

from __future__ import annotations

import contextlib
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1280, "height": 800}
START_TIMEOUT = 60.0  # s: the first start imports numpy/scipy from a cold disk


def wait_until_answers(proc: subprocess.Popen[Any], url: str, name: str,
                       output: Callable[[], str], stop: Callable[[], None],
                       timeout: float = START_TIMEOUT, poll: float = 0.1) -> None:
    """Return once GET ``url`` answers 200; RuntimeError with the server's ``output()``
    when ``proc`` exits first or nothing answers within ``timeout`` s (then ``stop()``)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"{name} exited with status {proc.returncode}:\n" + output())
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status == 200:
                    return
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            pass
        time.sleep(poll)
    stop()
    raise RuntimeError(f"{name} did not answer on {url} within {timeout:.0f} s:\n" + output())


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def fosssim_command() -> list[str]:
    """The installed ``fosssim`` script beside this Python, else the module through it."""
    script = Path(sys.executable).parent / "fosssim"
    if script.is_file():
        return [str(script)]
    found = shutil.which("fosssim")
    if found:
        return [found]
    return [sys.executable, "-c", "import sys; from fosssim.cli import main; sys.exit(main())"]


class Server:
    """A running ``fosssim serve``; ``url`` answers once it is up."""

    def __init__(self, workspace: Path | None, log: Path):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        cmd = fosssim_command() + ["serve", "--no-browser", "--port", str(self.port)]
        if workspace is not None:
            cmd.append(str(workspace))
        self.log = log
        self._log_file = open(log, "wb")
        self.proc = subprocess.Popen(cmd, stdout=self._log_file, stderr=subprocess.STDOUT)
        self._wait_until_up()

    def output(self) -> str:
        if not self._log_file.closed:
            self._log_file.flush()
        return self.log.read_text(errors="replace")

    def _wait_until_up(self) -> None:
        wait_until_answers(self.proc, self.url + "api/info", "fosssim serve", self.output,
                           self.stop)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._log_file.close()


@contextlib.contextmanager
def launch() -> Iterator[Any]:
    """A headless Debian Chromium driven by Playwright (never a downloaded browser)."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


# The browser decodes the PNG (no image library needed here) and hands back its RGBA bytes.
_DECODE_PNG = """async (png) => {
  const img = new Image();
  img.src = "data:image/png;base64," + png;
  await img.decode();
  const c = document.createElement("canvas");
  c.width = img.width; c.height = img.height;
  const g = c.getContext("2d");
  g.drawImage(img, 0, 0);
  const d = g.getImageData(0, 0, img.width, img.height).data;
  let s = "";
  for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode(...d.subarray(i, i + 0x8000));
  return [img.width, img.height, btoa(s)];
}"""


def decode_png(page: Any, png: bytes) -> Any:
    """The pixels of a screenshot as a numpy array of shape (height, width, 3), uint8 RGB."""
    import base64

    import numpy as np
    w, h, data = page.evaluate(_DECODE_PNG, base64.b64encode(png).decode())
    return np.frombuffer(base64.b64decode(data), dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
