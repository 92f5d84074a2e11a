"""Impulse records: what a collision response did, as the trajectory file stores it."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Impulse", "PP", "PE", "PH"]

PP, PE, PH = 0, 1, 2  # particle-particle, particle-edge, particle-halfplane


@dataclass(frozen=True)
class Impulse:
    """One collision response of a step.

    ``type`` is PP, PE or PH; ``i1`` the particle, ``i2`` the other particle,
    edge or halfplane index; ``n`` the (unnormalized) normal of the spec;
    ``time`` the fraction of the step at contact (0 for simple collisions).
    """

    type: int
    i1: int
    i2: int
    n: tuple[float, float]
    time: float = 0.0

    @property
    def key(self) -> tuple[int, int, int]:
        """What the grader compares: (type, i1, i2)."""
        return (self.type, self.i1, self.i2)
