"""What the reference solver's chains of unlike beads are built from: materials, mixed laws,
a striker and a wall (:meth:`granwave.chain.reference.ChainModel.from_beads`).

A contact between beads of two materials takes gran/ep's mixing rule (``PairGranEP::init_one``):
``1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2`` (the pair style's own
:func:`~granwave.core.law.effective_modulus`, of one material exactly ``E / (2 (1 - nu^2))``)
and the smaller ``sigma_y``. A rigid wall has no compliance: ``E* = E / (1 - nu^2)`` of the
bead alone, and the bead's ``sigma_y``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from granwave.core.law import ContactLaw
from granwave.core.material import Material, material
from granwave.core.wall import RIGID, wall_law

# atom ID of the wall in :meth:`ChainModel.contact_pairs` (LAMMPS' atom IDs start at 1)
WALL_ID = 0


def as_material(value: Material | str) -> Material:
    """A :class:`Material`, given as one or by its name in :data:`MATERIALS`."""
    if isinstance(value, Material):
        return value
    if isinstance(value, str):
        return material(value)
    raise ValueError(f"expected a Material or a material name, got {value!r}")


def bead_materials(materials: Material | str | Sequence[Material | str], n: int
                   ) -> list[Material]:
    """One material per bead: one for all ``n``, or a list of ``n``."""
    if isinstance(materials, (Material, str)):
        return [as_material(materials)] * n
    mats = [as_material(m) for m in materials]
    if len(mats) != n:
        raise ValueError(f"materials must hold one material per bead ({n}), got {len(mats)}")
    return mats


@dataclass(frozen=True)
class Striker:
    """One more bead in front of bead 1, just touching it (the chain's gap), moving at ``v``
    along the chain, as ``inputs/chain.in -var load striker`` places atom N+1.

    Parameters
    ----------
    radius : float
        Its radius (m).
    material : Material or str
        Its material (or a name of :data:`~granwave.core.material.MATERIALS`).
    v : float
        Its speed toward bead 1 (m/s), > 0.
    """

    radius: float
    material: Material | str
    v: float

    def __post_init__(self) -> None:
        if isinstance(self.radius, bool) or not 0 < self.radius < math.inf:
            raise ValueError(f"striker radius must be > 0 (m), got {self.radius}")
        if not 0 < self.v < math.inf:
            raise ValueError(f"striker speed v must be > 0 (m/s), got {self.v}")
        object.__setattr__(self, "material", as_material(self.material))

    @property
    def mat(self) -> Material:
        """Its material."""
        assert isinstance(self.material, Material)
        return self.material


@dataclass(frozen=True)
class Wall:
    """A fixed flat wall behind the last bead, perpendicular to the chain.

    Parameters
    ----------
    material : Material or str, optional
        The wall's material; None: rigid (no compliance).
    gap : float, optional
        Gap between the last bead and the wall at rest (m); None: the chain's gap between
        neighbours.
    """

    material: Material | str | None = None
    gap: float | None = None

    def __post_init__(self) -> None:
        if self.material is not None:
            object.__setattr__(self, "material", as_material(self.material))
        if self.gap is not None and not 0 <= self.gap < math.inf:
            raise ValueError(f"wall gap must be >= 0 (m), got {self.gap}")

    @property
    def mat(self) -> Material | None:
        """Its material (None: rigid)."""
        assert self.material is None or isinstance(self.material, Material)
        return self.material


def mixed_law(a: Material, b: Material | None, model: str, pag_form: str = "printed",
              thornton_pressure: str = "p_y") -> ContactLaw:
    """The gran/ep law of a contact between materials ``a`` and ``b`` (None: a rigid wall):
    E* from both and the smaller sigma_y, as ``PairGranEP::init_one`` mixes unlike types
    (:meth:`~granwave.core.material.Material.law`, :func:`~granwave.core.wall.wall_law`)."""
    if b is None:
        return wall_law(a, RIGID, model, pag_form, thornton_pressure)
    return a.law(model, pag_form, other=b, thornton_pressure=thornton_pressure)


def law_key(law: ContactLaw) -> tuple[str, str, str, float, float]:
    """What makes two laws the same law: model, options, E* and sigma_y."""
    return (law.model, law.pag_form, law.thornton_pressure, law.estar, law.sigma_y)
