"""What every random packing shares, compressed (:mod:`granwave.packing.prepare`) or
deposited (:mod:`granwave.packing.deposit`): its radii and box width, the unit of its overlaps
(alpha_y of the smallest pair), and the minimisation that relaxes it before it is stored."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from granwave.packing.scene import PackingScene

# overlaps, in units of alpha_y of the smallest pair (the smallest alpha_y of the packing):
REST = 0.01         # stored: every overlap below this
# minimisation: stop when no force component exceeds the Hertz force at 1e-3 alpha_y
FTOL_OVERLAP = 1e-3
MIN_STEPS = 20000
# FIRE's first step: 0.1 / omega for the smallest pair at an overlap of 0.05 R* (far beyond what
# the compression reaches), FIRE grows it tenfold at most
DT_OVERLAP = 0.05


def radii_range(scene: PackingScene) -> tuple[float, float]:
    """Smallest and largest radius a random packing of the scene can hold (m)."""
    return scene.radius * (1.0 - scene.polydispersity), scene.radius * (1.0 + scene.polydispersity)


def box_width(scene: PackingScene) -> float:
    """Width of a random packing: ``across`` mean diameters (m)."""
    return scene.across * 2.0 * scene.radius


def smallest_alpha_y(scene: PackingScene) -> float:
    """alpha_y of two of the smallest beads (the material's yield, whatever the impact model)."""
    rmin, _ = radii_range(scene)
    return scene.material.law("pag", scene.pag_form).alpha_y(rmin / 2.0)


def hertz_stiffness(scene: PackingScene, alpha: float) -> float:
    """dF/dalpha of the Hertz law of two of the smallest beads at overlap alpha (N/m)."""
    rmin, _ = radii_range(scene)
    return 2.0 * scene.material.estar * math.sqrt(rmin / 2.0 * alpha)


def relaxation_variables(scene: PackingScene) -> dict[str, Any]:
    """The material, FIRE's first step, the tolerance and the rest criterion of the
    minimisations (``-var`` values of both preparation inputs)."""
    m = scene.material
    rmin, _ = radii_range(scene)
    rstar, mstar = rmin / 2.0, float(m.bead_mass(rmin)) / 2.0
    alpha_y = smallest_alpha_y(scene)
    ftol = 4.0 / 3.0 * m.estar * math.sqrt(rstar) * (FTOL_OVERLAP * alpha_y) ** 1.5
    return {"rho": m.rho, "E": m.E, "nu": m.nu,
            "dt": 0.1 / math.sqrt(hertz_stiffness(scene, DT_OVERLAP * rstar) / mstar),
            "overlap_rest": REST * alpha_y, "ftol": ftol, "min_steps": MIN_STEPS}


def as_variables(values: dict[str, Any]) -> dict[str, str]:
    """``-var`` strings: floats exactly (repr), the rest as str."""
    return {k: repr(v) if isinstance(v, float) else str(v) for k, v in values.items()}
