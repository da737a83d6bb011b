"""Materials and the quantities every scene derives from them: bead masses, R* and the law.

:data:`MATERIALS` holds the named materials (``granwave materials`` lists them); the source and
condition of every value are in docs/materials.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from granwave.core.law import ContactLaw, effective_modulus


@dataclass(frozen=True)
class Material:
    """Elastic-perfectly-plastic bead material (SI units). Defaults: the paper's brass."""

    E: float = 115e9
    nu: float = 0.30
    sigma_y: float = 550e6
    rho: float = 8500.0

    def __post_init__(self) -> None:
        if not 0 < self.E < math.inf:
            raise ValueError(f"Young's modulus E must be > 0 (Pa), got {self.E}")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"Poisson's ratio nu must be in (-1, 0.5), got {self.nu}")
        if not 0 < self.sigma_y < math.inf:
            raise ValueError(f"yield strength sigma_y must be > 0 (Pa), got {self.sigma_y}")
        if not 0 < self.rho < math.inf:
            raise ValueError(f"density rho must be > 0 (kg/m^3), got {self.rho}")

    @property
    def estar(self) -> float:
        """Effective modulus of two beads of this material, E / (2 (1 - nu^2))."""
        return effective_modulus(self.E, self.nu)

    def law(self, model: str = "pag", pag_form: str = "printed",
            other: Material | None = None, thornton_pressure: str = "p_y") -> ContactLaw:
        """The ``gran/ep`` contact law of two beads of this material, or of one of it and one
        of ``other``: gran/ep's mixing rule (init_one), E* from both and the smaller sigma_y."""
        if other is None or other == self:
            return ContactLaw(model, E=self.E, nu=self.nu, sigma_y=self.sigma_y,
                              pag_form=pag_form, thornton_pressure=thornton_pressure)
        return ContactLaw(model, sigma_y=min(self.sigma_y, other.sigma_y), pag_form=pag_form,
                          thornton_pressure=thornton_pressure,
                          estar=effective_modulus(self.E, self.nu, other.E, other.nu))

    def bead_mass(self, radius: ArrayLike) -> NDArray[np.float64]:
        """Mass of spheres of this material, 4/3 pi r^3 rho (kg)."""
        return 4.0 / 3.0 * math.pi * np.asarray(radius, dtype=float) ** 3 * self.rho


BRASS = Material()

# the units of the data sheets quoted in US customary units, in SI (exact by definition)
_PSI = 0.45359237 * 9.80665 / 0.0254**2        # Pa
_LB_PER_IN3 = 0.45359237 / 0.0254**3            # kg/m^3

# The named materials; docs/materials.md gives the source and condition of every value.
MATERIALS: dict[str, Material] = {
    # the paper's brass (Sect. 3.2), the default of every scene
    "brass": BRASS,
    # through-hardened bearing balls (HRC 60-67), a ball maker's data sheet; nu from 0.27-0.30
    "chrome_steel_52100": Material(E=29.5e6 * _PSI, nu=0.29, sigma_y=295e3 * _PSI,
                                   rho=0.283 * _LB_PER_IN3),
    # annealed (ASTM A240 minimum yield), MatWeb's E, nu and density
    "stainless_302": Material(E=193e9, nu=0.25, sigma_y=30e3 * _PSI, rho=7860.0),
    # annealed bar, MatWeb
    "stainless_316": Material(E=193e9, nu=0.28, sigma_y=240e6, rho=8000.0),
    # T4 temper, MatWeb (Aluminum Association typical values)
    "aluminium_2017_t4": Material(E=72.4e9, nu=0.33, sigma_y=276e6, rho=2790.0),
    # T6 temper, MatWeb (Aluminum Association typical values)
    "aluminium_6061_t6": Material(E=68.9e9, nu=0.33, sigma_y=276e6, rho=2700.0),
    # Grade 5, annealed bar, MatWeb
    "ti6al4v": Material(E=114e9, nu=0.33, sigma_y=830e6, rho=4430.0),
}

DEFAULT_MATERIAL = "brass"
# the paper's bead radius, 3/16 inch (3/8 inch beads): every scene's default (m)
DEFAULT_RADIUS = 4.7625e-3


def material(name: str) -> Material:
    """The named material of :data:`MATERIALS`.

    Raises
    ------
    ValueError
        For a name not in :data:`MATERIALS`, naming it and listing the names.
    """
    try:
        return MATERIALS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown material {name!r}: expected one of "
                         f"{', '.join(MATERIALS)}") from None


def reduced(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """a b / (a + b): R* of two radii, or the reduced mass m* of two masses."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a * b / (a + b)
