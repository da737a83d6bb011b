"""Contacts between two rows of beads of a lattice, for the reference solver's "rows of beads"
(:mod:`granwave.chain.reference`, module docstring; :mod:`granwave.packing.strip`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RowGeometry:
    """Contacts between two rows of beads offset by ``s`` across and ``h`` along the wave.

    A bead of one row touches ``z`` beads of the next, each at centre distance
    ``r = sqrt(s^2 + (h - Delta)^2)`` when the rows have approached by ``Delta``; the contact's
    overlap is ``d - r`` (module docstring, "Rows of beads"). Hexagonal rows: ``s = a/2``,
    ``h = sqrt(3)/2 a``, ``z = 2``; square rows (a chain per column): ``s = 0``, ``h = a``,
    ``z = 1``, with ``a`` the lattice constant (just over ``d``).

    Parameters
    ----------
    s, h : float
        Offsets across and along the wave of the centres of touching beads at rest (m).
    d : float
        Sum of the two radii: the centre distance at first touch (m).
    z : int
        Contacts of a bead with the next row.
    small_strain : bool
        Freeze the contact angle at its rest value: ``alpha = d - r0 + Delta h / r0`` and
        ``c = h / r0``, the linearised mapping (``alpha = Delta cos 30`` for hexagonal rows),
        kept to show what the exact geometry changes.
    """

    s: float
    h: float
    d: float
    z: int = 1
    small_strain: bool = False

    def __post_init__(self) -> None:
        if not (0 <= self.s < self.d and self.h > 0 and self.d > 0):
            raise ValueError(f"need 0 <= s < d (beads that can touch), h > 0, d > 0, got "
                             f"s = {self.s}, h = {self.h}, d = {self.d}")
        if isinstance(self.z, bool) or not isinstance(self.z, int) or self.z < 1:
            raise ValueError(f"z must be an integer >= 1, got {self.z!r}")
        # just touching (a = d) may round to a distance an ulp or two below d
        if not math.hypot(self.s, self.h) >= self.d * (1.0 - 1e-14):
            raise ValueError(f"rows overlap at rest: centre distance {math.hypot(self.s, self.h)}"
                             f" < d = {self.d}")

    @property
    def rest(self) -> float:
        """Centre distance at rest, ``sqrt(s^2 + h^2)`` (m)."""
        return math.hypot(self.s, self.h)

    def touch(self) -> float:
        """The approach at which the beads first touch (``alpha = 0``; m)."""
        r0 = self.rest
        if self.small_strain:
            return (r0 - self.d) * r0 / self.h
        # h - sqrt(d^2 - s^2), free of cancellation
        return (r0 - self.d) * (r0 + self.d) / (self.h + math.sqrt(self.d**2 - self.s**2))

    def distance(self, delta: FloatArray) -> FloatArray:
        """Centre distance at approach ``delta`` (m)."""
        return np.hypot(self.s, self.h - delta)

    def overlap(self, delta: FloatArray) -> FloatArray:
        """Overlap ``d - r`` at approach ``delta`` (m).

        Written as ``(d - r0) + Delta (2 h - Delta) / (r0 + r)`` (``r0^2 - r^2`` factored), free
        of the cancellation of ``d - r`` for overlaps far below ``d``.
        """
        r0 = self.rest
        if self.small_strain:
            return (self.d - r0) + delta * (self.h / r0)
        return (self.d - r0) + delta * (2.0 * self.h - delta) / (r0 + self.distance(delta))

    def slope(self, delta: FloatArray) -> FloatArray:
        """``d alpha / d Delta = (h - Delta) / r``: the cosine of the contact's angle."""
        if self.small_strain:
            return np.full_like(np.asarray(delta, dtype=float), self.h / self.rest)
        return (self.h - delta) / self.distance(delta)

    def curvature(self, delta: FloatArray) -> FloatArray:
        """``d^2 alpha / d Delta^2 = -s^2 / r^3`` (1/m)."""
        if self.small_strain:
            return np.zeros_like(np.asarray(delta, dtype=float))
        return -self.s**2 / self.distance(delta) ** 3
