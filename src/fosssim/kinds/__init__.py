"""Kinds of simulation beside the particle system, one package each.

A scene's ``<simtype type=...>`` chooses its kind. Particle systems (the
course's Themes 1, 2 and 4) live in the top-level modules (``scene``,
``system``, ``simulation``...); the other kinds are packages here, each with
the same parts: a scene part (pydantic), a model compiled from it (static
arrays and constants), a state, a pure ``step(model, state)``, read-outs, the
course's trajectory format and its grading rule.

- :mod:`fosssim.kinds.fluids`: stable fluids (Theme 5), ``simtype="stable-fluids"``.
- :mod:`fosssim.kinds.rigid`: rigid bodies (Theme 3), ``simtype="rigid-body"``.

What every kind does the same way sits beside the packages: :mod:`~fosssim.kinds.reading`
(the XML reader's shared parts), :mod:`~fosssim.kinds.stepping` (the step loop's
bookkeeping), :mod:`~fosssim.kinds.running` (the ``run`` / ``grade`` plumbing).
"""

from __future__ import annotations

__all__ = ["FLUIDS", "RIGID"]

FLUIDS = "stable-fluids"
RIGID = "rigid-body"
