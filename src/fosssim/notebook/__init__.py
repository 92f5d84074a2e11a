"""fosssim in Jupyter: :func:`widget` shows a scene's player (play, pause, scrub, the
energy plot) in a notebook, fed by a :class:`~fosssim.simulation.Simulation` stepped
in the notebook's own kernel. Needs the ``notebook`` extra (anywidget)."""

from fosssim.notebook.widget import PlayerWidget, widget

__all__ = ["PlayerWidget", "widget"]
