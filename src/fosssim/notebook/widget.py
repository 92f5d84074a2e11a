"""The player in a notebook: an anywidget whose Python side steps a Simulation in the
kernel and whose browser side (``player.js``, a small self-contained ES module) draws
the frames on a canvas, with play, pause, a scrubbing slider, a time read-out and the
energy plot.

The browser asks for frames (``{"type": "frames", "from": k, "to": m}``, a custom
message); the Python side computes them on demand, keeps them (every view of the
widget can scrub back through all of them) and answers with one message of two binary
buffers: float32 positions (count x 2N) and float64 (t, kinetic, potential) per frame
(count x 3). What to draw (radii, colours, edges, halfplanes, the view) is sent once,
as the ``drawing`` trait. Computing on demand keeps the kernel free between requests:
they are handled while no cell runs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

try:
    import anywidget
    import traitlets
except ImportError:  # pragma: no cover - depends on the environment
    raise ImportError("fosssim.widget needs anywidget, which is not installed: "
                      "pip install 'fosssim[notebook]' (or pip install anywidget)") from None

from fosssim.catalogue import Catalogue
from fosssim.scene import Scene, SceneError
from fosssim.simulation import Simulation

__all__ = ["PlayerWidget", "widget", "MAX_FRAMES", "BATCH_FRAMES"]

# Frames kept of one run at most: longer runs send every k-th step (``steps_per_frame``).
MAX_FRAMES = 5000
# Frames computed and sent per request at most, so one request never holds the kernel long.
BATCH_FRAMES = 240

_PARTICLE = (0.651, 0.294, 0.0)   # the course's default colours (as the web page draws them)
_EDGE = (0.0, 0.388, 0.388)
_HALFPLANE = (0.0, 0.0, 0.0)
_BACKGROUND = (1.0, 1.0, 1.0)


def _hex(rgb: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{max(0, min(255, round(255 * c))):02x}" for c in rgb)


def drawing_of(scene: Scene) -> dict[str, Any]:
    """What the browser side draws: radii (N,), colours (N,) as #rrggbb, edges (E, 2),
    edge colours, halfplanes (px, py, nx, ny, colour), background, and the view (cx, cy,
    half: half the canvas's smaller side, in scene units), from the viewport or the
    particles' bounding box with a 10% margin."""
    n = len(scene.particles)
    colors = [_PARTICLE] * n
    for c in scene.particlecolors:
        if 0 <= c.i < n:
            colors[c.i] = (c.r, c.g, c.b)
    edge_colors = [_EDGE] * len(scene.edges)
    for c in scene.edgecolors:
        if 0 <= c.i < len(edge_colors):
            edge_colors[c.i] = (c.r, c.g, c.b)
    hp_colors = [_HALFPLANE] * len(scene.halfplanes)
    for c in scene.halfplanecolors:
        if 0 <= c.i < len(hp_colors):
            hp_colors[c.i] = (c.r, c.g, c.b)
    if scene.viewport is not None and scene.viewport.size > 0:
        view = {"cx": scene.viewport.cx, "cy": scene.viewport.cy, "half": scene.viewport.size}
    elif n:
        xy = np.array([[p.px, p.py] for p in scene.particles])
        r = max(p.radius for p in scene.particles)
        lo, hi = xy.min(axis=0) - r, xy.max(axis=0) + r
        view = {"cx": float((lo[0] + hi[0]) / 2), "cy": float((lo[1] + hi[1]) / 2),
                "half": float(max(0.55 * (hi - lo).max(), 1e-3))}
    else:
        view = {"cx": 0.0, "cy": 0.0, "half": 5.0}
    bg = scene.backgroundcolor
    return {
        "n": n,
        "radii": [p.radius for p in scene.particles],
        "colors": [_hex(c) for c in colors],
        "edges": [[e.i, e.j] for e in scene.edges],
        "edge_colors": [_hex(c) for c in edge_colors],
        "halfplanes": [[h.px, h.py, h.nx, h.ny, _hex(c)]
                       for h, c in zip(scene.halfplanes, hp_colors)],
        "background": _hex((bg.r, bg.g, bg.b) if bg is not None else _BACKGROUND),
        "view": view,
    }


class PlayerWidget(anywidget.AnyWidget):  # type: ignore[misc]
    """A scene's player; ``simulation`` is the Simulation it steps (from its state at start)."""

    _esm = Path(__file__).with_name("player.js")
    drawing = traitlets.Dict().tag(sync=True)
    title = traitlets.Unicode("").tag(sync=True)
    dt = traitlets.Float(0.0).tag(sync=True)
    steps_per_frame = traitlets.Int(1).tag(sync=True)
    num_frames = traitlets.Int(1).tag(sync=True)     # frames the run will have in all
    computed = traitlets.Int(0).tag(sync=True)       # frames computed so far
    error = traitlets.Unicode("").tag(sync=True)     # why the run stopped early, if it did
    width = traitlets.Int(480).tag(sync=True)
    height = traitlets.Int(360).tag(sync=True)

    def __init__(self, simulation: Simulation, *, steps_per_frame: int | None = None,
                 width: int = 480, height: int = 360, title: str = ""):
        steps = max(0, simulation.num_steps - simulation.step_index)
        spf = steps_per_frame or max(1, math.ceil(steps / (MAX_FRAMES - 1)))
        if not (isinstance(spf, int) and spf >= 1):
            raise ValueError(f"steps_per_frame must be a whole number >= 1, got {steps_per_frame!r}")
        if math.ceil(steps / spf) + 1 > MAX_FRAMES:
            raise ValueError(f"{steps} steps at {spf} steps a frame make more than {MAX_FRAMES} "
                             f"frames; use steps_per_frame >= {math.ceil(steps / (MAX_FRAMES - 1))}")
        super().__init__(drawing=drawing_of(simulation.scene), title=title, dt=simulation.dt,
                         steps_per_frame=spf, num_frames=math.ceil(steps / spf) + 1,
                         width=int(width), height=int(height))
        self.simulation = simulation
        self._end_step = simulation.step_index + steps
        n = simulation.system.n
        self._positions = np.empty((self.num_frames, 2 * n), dtype="<f4")
        self._scalars = np.empty((self.num_frames, 3), dtype="<f8")  # t, kinetic, potential
        self._record(0)
        self.on_msg(self._on_message)

    # --- frames ------------------------------------------------------------------------
    def _record(self, k: int) -> None:
        sim = self.simulation
        with np.errstate(over="ignore", invalid="ignore"):
            self._positions[k] = sim.x
        self._scalars[k] = (sim.t, sim.kinetic_energy(), sim.potential_energy())
        self.computed = k + 1

    def compute(self, upto: int) -> int:
        """Compute frames up to (not including) ``upto``; returns the frames computed now."""
        upto = min(upto, self.num_frames)
        sim = self.simulation
        while self.computed < upto and not self.error:
            steps = min(self.steps_per_frame, self._end_step - sim.step_index)
            try:
                for _ in range(steps):
                    sim.step()
            except SceneError:
                raise
            except Exception as exc:  # an integrator's failure ends the run, told on the page
                self._stop(f"step {sim.step_index + 1} failed: {exc}")
                break
            if sim.diverged_at is not None:
                self._stop(f"the state became infinite or NaN at step {sim.diverged_at}")
                break
            self._record(self.computed)
        return self.computed

    def _stop(self, why: str) -> None:
        self.error = why
        self.num_frames = self.computed

    def frames(self, first: int, last: int) -> tuple[dict[str, Any], list[bytes]]:
        """The message and buffers of frames [first, last) (computed as needed)."""
        last = min(self.compute(last), last)
        first = max(0, min(first, last))
        count = last - first
        return ({"type": "frames", "from": first, "count": count, "n": self.drawing["n"],
                 "num_frames": self.num_frames, "error": self.error},
                [self._positions[first:last].tobytes(), self._scalars[first:last].tobytes()])

    def _on_message(self, _widget: Any, content: Any, buffers: list[bytes]) -> None:
        if not isinstance(content, dict) or content.get("type") != "frames":
            return
        try:
            first = int(content.get("from", 0))
            last = min(int(content.get("to", first + BATCH_FRAMES)), first + BATCH_FRAMES)
        except (TypeError, ValueError):
            return
        msg, bufs = self.frames(first, last)
        self.send(msg, bufs)


def _scene_of(scene: Scene | str | Path, catalogue: Catalogue | None) -> tuple[Scene, str]:
    from fosssim.demos import demo_names, load_demo
    from fosssim.io import load_scene
    if isinstance(scene, Scene):
        return scene, scene.description[:60]
    if isinstance(scene, (str, Path)):
        path = Path(scene)
        if path.is_file():
            loaded = load_scene(path, catalogue=catalogue)
            if not isinstance(loaded, Scene):
                raise ValueError(f"{path} is a stable-fluids scene; the notebook player draws "
                                 "particle systems")
            return loaded, path.name
        if isinstance(scene, str) and scene in demo_names():
            return load_demo(scene), f"demo: {scene}"
        raise ValueError(f"{scene!r} is neither a scene file nor a demo; the demos are: "
                         f"{', '.join(demo_names())}")
    raise TypeError(f"widget takes a Scene, a scene file's path or a demo's name, got "
                    f"{type(scene).__name__}")


def widget(scene: Scene | str | Path, catalogue: Catalogue | None = None, *,
           steps_per_frame: int | None = None, width: int = 480,
           height: int = 360) -> PlayerWidget:
    """A player of ``scene`` (a Scene, a .xml/.json path, or a demo name such as "spring").

    The run covers the scene's duration, at most ``MAX_FRAMES`` frames (``steps_per_frame``
    steps each; by default as few as fit). ``widget.simulation`` is the Simulation stepped.
    """
    s, title = _scene_of(scene, catalogue)
    return PlayerWidget(Simulation(s, catalogue), steps_per_frame=steps_per_frame,
                        width=width, height=height, title=title)
