"""Worked examples of users' modules: each is shown in the docs and run by the tests.

``stub.py`` is the module the web app's code editor starts with; ``spring.py`` (a force
written one instance at a time), ``wind.py`` (a force over all its instances at once) and
``explicit_euler.py`` (an integrator) are one of each plug-in kind.
"""

from pathlib import Path

__all__ = ["source", "FOLDER"]

FOLDER = Path(__file__).resolve().parent


def source(name: str) -> str:
    """The text of the example module ``name`` (e.g. ``"spring.py"``)."""
    return (FOLDER / name).read_text(encoding="utf-8")
