"""The paper's normalisations (Eqs. 22-24) and its chain dissipation laws (Eqs. 27-32).

Units: SI throughout. ``x~ = x / R*`` is the position along the chain, ``I~`` the normalised
impulse, ``F~ = F / F_y`` and ``E~ = E / (F_y alpha_y)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def intrinsic_time(rho: float, rstar: float, estar: float) -> float:
    """tau = sqrt(pi rho R*^2 / (4 E*)), Eq. 24 (s)."""
    for name, value in (("rho", rho), ("rstar", rstar), ("estar", estar)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value}")
    return math.sqrt(math.pi * rho * rstar**2 / (4.0 * estar))


def impulse(p: float, t: float) -> float:
    """Impulse of the half-sine pulse P sin(pi t / T) on [0, T]: I = 2 P T / pi (N s)."""
    return 2.0 * p * t / math.pi


def impulse_tilde(i: float, estar: float, rstar: float, tau: float) -> float:
    """I~ = I / (E* R*^2 tau), Eq. 23."""
    return i / (estar * rstar**2 * tau)


def velocity_tilde(v: ArrayLike, tau: float, rstar: float) -> NDArray[np.float64]:
    """v~ = v tau / R*, Eq. 22."""
    return np.asarray(v, dtype=float) * tau / rstar


def peak_force_tilde(f: ArrayLike, estar: float, rstar: float, i_tilde: float) -> NDArray:
    """F_max / (E* R*^2 I~), the left-hand side of Eqs. 25-26."""
    return np.asarray(f, dtype=float) / (estar * rstar**2 * i_tilde)


def dissipation_quadratic(f_tilde: ArrayLike, d0: float, d1: float, d2: float) -> NDArray:
    """E~_dis = d0 + d1 F~ + d2 F~^2, Eq. 27."""
    f = np.asarray(f_tilde, dtype=float)
    return d0 + d1 * f + d2 * f * f


def total_dissipation(
    x_tilde: ArrayLike, x1: float, xt: float, i_tilde: float, a: float, b: float, c: float,
    d0: float, d1: float, d2: float, force_scale: float = 1.0,
) -> NDArray[np.float64]:
    """4 E_tot / (F_y alpha_y) up to ``x_tilde``: the integral of Eqs. 28-29 (Eq. 30).

    This is the exact integral of the paper's Eqs. 28 (for x~ < x~_t) and 29 (beyond), which
    the printed Eq. 32 gets wrong in its first-regime terms (see :func:`total_dissipation_eq32`).
    The factor 4 is R*/(2R)'s inverse for equal beads (contacts 2R = 4R* apart).

    Eqs. 25-26 give F_max / (E* R*^2 I~), so F~ = F_max / F_y = force_scale a I~ exp(-b x~) with
    ``force_scale = E* R*^2 / F_y``; Eqs. 28-29 as printed use F~ = a I~ exp(-b x~), i.e.
    ``force_scale = 1`` (the default, the printed form).
    """
    x = np.asarray(x_tilde, dtype=float)
    ai = force_scale * a * i_tilde
    ci = force_scale * c * i_tilde

    def first(u: NDArray) -> NDArray:
        return (d0 * (u - x1) + d1 * ai * (np.exp(-b * x1) - np.exp(-b * u)) / b
                + d2 * ai**2 * (np.exp(-2 * b * x1) - np.exp(-2 * b * u)) / (2 * b))

    def second(u: NDArray) -> NDArray:
        return d0 * (u - xt) + d1 * ci * np.log(u / xt) - d2 * ci**2 * (1.0 / u - 1.0 / xt)

    return np.where(x < xt, first(np.minimum(x, xt)), first(np.asarray(xt)) + second(
        np.maximum(x, xt)))


def total_dissipation_eq32(
    x_tilde: ArrayLike, x1: float, xt: float, i_tilde: float, a: float, b: float, c: float,
    d0: float, d1: float, d2: float, force_scale: float = 1.0,
) -> NDArray[np.float64]:
    """Eq. 32 exactly as printed (first-regime terms multiplied by b and 2 b, not divided)."""
    x = np.asarray(x_tilde, dtype=float)
    ai = force_scale * a * i_tilde
    ci = force_scale * c * i_tilde

    def first(u: NDArray) -> NDArray:
        return (d0 * (u - x1) + d1 * ai * b * (np.exp(-b * x1) - np.exp(-b * u))
                + 2 * d2 * ai**2 * b * (np.exp(-2 * b * x1) - np.exp(-2 * b * u)))

    e_t = first(np.asarray(xt))
    second = (d0 * (np.maximum(x, xt) - xt) + d1 * ci * np.log(np.maximum(x, xt) / xt)
              - d2 * ci**2 * (1.0 / np.maximum(x, xt) - 1.0 / xt))
    return np.where(x < xt, first(np.minimum(x, xt)), e_t + second)
