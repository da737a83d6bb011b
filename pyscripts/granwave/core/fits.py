"""Least-squares fits of the paper's wave laws, each with its range and uncertainties.

All fits but the quadratic work on logarithms (relative errors), as the quantities they describe
span decades: peak force along the chain (Eqs. 25-26), leading-wave velocity (power law).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class Fit:
    """Result of one fit.

    Attributes
    ----------
    law : str
        The fitted formula, e.g. ``"y = a exp(-b x)"``.
    params : dict of str to float
        Best-fit parameters.
    stderr : dict of str to float
        One-sigma standard errors from the fit covariance (scaled by the residual variance).
    fit_range : tuple of float
        Smallest and largest x used.
    n_points : int
        Number of points used.
    rms_residual : float
        Root-mean-square residual (of log y for the log-space fits).
    """

    law: str
    params: dict[str, float]
    stderr: dict[str, float]
    fit_range: tuple[float, float]
    n_points: int
    rms_residual: float
    extra: dict[str, float] = field(default_factory=dict)

    def __getitem__(self, name: str) -> float:
        return self.params[name]


def _clean(x: ArrayLike, y: ArrayLike, positive: bool, min_points: int) -> tuple[NDArray, NDArray]:
    xa = np.asarray(x, dtype=float).ravel()
    ya = np.asarray(y, dtype=float).ravel()
    if xa.shape != ya.shape:
        raise ValueError(f"x and y differ in length: {xa.size} and {ya.size}")
    if not (np.all(np.isfinite(xa)) and np.all(np.isfinite(ya))):
        raise ValueError("x and y must be finite")
    if positive and np.any(ya <= 0):
        raise ValueError(f"y must be > 0 for a fit in log space; smallest y is {ya.min()}")
    if xa.size < min_points:
        raise ValueError(f"need at least {min_points} points, got {xa.size}")
    return xa, ya


def _linear(u: NDArray, v: NDArray) -> tuple[NDArray, NDArray, float]:
    """Fit v = p0 + p1 u; return parameters, their standard errors and the rms residual."""
    design = np.column_stack([np.ones_like(u), u])
    coef, _, _, _ = np.linalg.lstsq(design, v, rcond=None)
    resid = v - design @ coef
    dof = max(u.size - 2, 1)
    sigma2 = float(resid @ resid) / dof
    cov = sigma2 * np.linalg.inv(design.T @ design)
    return coef, np.sqrt(np.diag(cov)), float(np.sqrt(np.mean(resid**2)))


def fit_exponential(x: ArrayLike, y: ArrayLike) -> Fit:
    """Fit ``y = a exp(-b x)`` (the paper's Eq. 25) by least squares on ``log y``.

    Parameters
    ----------
    x, y : array_like
        Positions (e.g. x/R*) and positive values (e.g. normalised peak force).

    Returns
    -------
    Fit
        Parameters ``a`` and ``b``.

    Raises
    ------
    ValueError
        For fewer than 3 points, non-finite or non-positive values.
    """
    xa, ya = _clean(x, y, positive=True, min_points=3)
    coef, err, rms = _linear(xa, np.log(ya))
    a = float(np.exp(coef[0]))
    return Fit("y = a exp(-b x)", {"a": a, "b": float(-coef[1])},
               {"a": a * float(err[0]), "b": float(err[1])},
               (float(xa.min()), float(xa.max())), xa.size, rms)


def fit_inverse(x: ArrayLike, y: ArrayLike) -> Fit:
    """Fit ``y = C / x`` (the paper's Eq. 26) by least squares on ``log y``.

    Raises
    ------
    ValueError
        For fewer than 2 points, non-finite values, or non-positive x or y.
    """
    xa, ya = _clean(x, y, positive=True, min_points=2)
    if np.any(xa <= 0):
        raise ValueError("x must be > 0 for y = C / x")
    logc = np.log(ya) + np.log(xa)
    mean = float(logc.mean())
    resid = logc - mean
    std = float(np.sqrt(resid @ resid / max(xa.size - 1, 1)))
    c = float(np.exp(mean))
    return Fit("y = C / x", {"C": c}, {"C": c * std / np.sqrt(xa.size)},
               (float(xa.min()), float(xa.max())), xa.size, float(np.sqrt(np.mean(resid**2))))


def fit_power(x: ArrayLike, y: ArrayLike) -> Fit:
    """Fit ``y = k x**p`` by least squares on ``log y`` against ``log x``.

    Raises
    ------
    ValueError
        For fewer than 3 points, non-finite values, or non-positive x or y.
    """
    xa, ya = _clean(x, y, positive=True, min_points=3)
    if np.any(xa <= 0):
        raise ValueError("x must be > 0 for a power law")
    coef, err, rms = _linear(np.log(xa), np.log(ya))
    k = float(np.exp(coef[0]))
    return Fit("y = k x^p", {"k": k, "p": float(coef[1])},
               {"k": k * float(err[0]), "p": float(err[1])},
               (float(xa.min()), float(xa.max())), xa.size, rms)


def fit_quadratic(x: ArrayLike, y: ArrayLike) -> Fit:
    """Fit ``y = d0 + d1 x + d2 x**2`` (the paper's Eq. 27) with relative weights ``1/y``.

    Relative weighting keeps the small values (weak contacts far down the chain) in the fit.

    Raises
    ------
    ValueError
        For fewer than 4 points, non-finite or non-positive y.
    """
    xa, ya = _clean(x, y, positive=True, min_points=4)
    w = 1.0 / ya
    design = np.column_stack([np.ones_like(xa), xa, xa**2]) * w[:, None]
    coef, _, _, _ = np.linalg.lstsq(design, ya * w, rcond=None)
    resid = ya * w - design @ coef
    sigma2 = float(resid @ resid) / max(xa.size - 3, 1)
    cov = sigma2 * np.linalg.pinv(design.T @ design)
    err = np.sqrt(np.abs(np.diag(cov)))
    names = ("d0", "d1", "d2")
    return Fit("y = d0 + d1 x + d2 x^2", dict(zip(names, map(float, coef), strict=True)),
               dict(zip(names, map(float, err), strict=True)),
               (float(xa.min()), float(xa.max())), xa.size, float(np.sqrt(np.mean(resid**2))))


@dataclass(frozen=True)
class TwoRegimes:
    """Exponential then inverse decay, split at a detected transition."""

    transition_index: int    # first point of the inverse regime
    transition_x: float
    exponential: Fit
    inverse: Fit


def fit_two_regimes(x: ArrayLike, y: ArrayLike, min_points: int = 3) -> TwoRegimes:
    """Split peak-force decay into ``a exp(-b x)`` then ``C / x`` at the best breakpoint.

    Every breakpoint leaving at least ``min_points`` on each side is tried; the one with the
    smallest total squared log-residual wins. The transition is detected, not assumed.

    Parameters
    ----------
    x, y : array_like
        Increasing positions and positive values.
    min_points : int
        Fewest points in each regime (at least 3).

    Raises
    ------
    ValueError
        If there are fewer than ``2 * min_points`` points or x is not increasing.
    """
    if min_points < 3:
        raise ValueError(f"min_points must be >= 3, got {min_points}")
    xa, ya = _clean(x, y, positive=True, min_points=2 * min_points)
    if np.any(np.diff(xa) <= 0):
        raise ValueError("x must be strictly increasing")
    best: tuple[float, int, Fit, Fit] | None = None
    for k in range(min_points, xa.size - min_points + 1):
        left = fit_exponential(xa[:k], ya[:k])
        right = fit_inverse(xa[k:], ya[k:])
        sse = left.rms_residual**2 * k + right.rms_residual**2 * (xa.size - k)
        if best is None or sse < best[0]:
            best = (sse, k, left, right)
    assert best is not None
    _, k, left, right = best
    return TwoRegimes(k, float(xa[k]), left, right)
