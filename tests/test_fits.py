"""The fitting code recovers known constants from synthetic data with noise."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from granwave.core import fits
from granwave.paper2013 import scaling

RNG_SEED = 20131002
NOISE = 0.02  # 2 % log-normal scatter, about the contact-to-contact scatter of real peak forces


def noisy(y: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return y * np.exp(NOISE * rng.standard_normal(y.shape))


def test_exponential_recovers_constants() -> None:
    rng = np.random.default_rng(RNG_SEED)
    x = np.linspace(4.0, 80.0, 20)
    fit = fits.fit_exponential(x, noisy(3.74e-2 * np.exp(-0.256 * x), rng))
    # with 2 % scatter on 20 points the standard errors are ~1e-3 relative; 4 sigma bounds plus
    # an absolute check that the error estimate itself is sane
    assert abs(fit["b"] - 0.256) < 4 * fit.stderr["b"]
    assert abs(fit["a"] - 3.74e-2) < 4 * fit.stderr["a"]
    assert fit.stderr["b"] < 0.01 * 0.256
    assert fit.fit_range == (4.0, 80.0)
    assert fit.rms_residual == pytest.approx(NOISE, rel=0.5)


def test_inverse_recovers_constant() -> None:
    rng = np.random.default_rng(RNG_SEED + 1)
    x = np.linspace(30.0, 400.0, 40)
    fit = fits.fit_inverse(x, noisy(0.268 / x, rng))
    assert abs(fit["C"] - 0.268) < 4 * fit.stderr["C"]
    assert fit.stderr["C"] < 0.01 * 0.268


def test_power_recovers_exponent() -> None:
    rng = np.random.default_rng(RNG_SEED + 2)
    x = np.geomspace(30.0, 4000.0, 30)
    fit = fits.fit_power(x, noisy(2.5 * x ** -0.2, rng))
    assert abs(fit["p"] + 0.2) < 4 * fit.stderr["p"]
    assert abs(fit["k"] - 2.5) < 4 * fit.stderr["k"]


def test_quadratic_recovers_coefficients() -> None:
    rng = np.random.default_rng(RNG_SEED + 3)
    f = np.geomspace(10.0, 4000.0, 40)
    d = (1.23e-4, -3.63e-7, 1.86e-8)
    # exact data: the relative-weight least squares must recover the coefficients exactly
    exact = fits.fit_quadratic(f, scaling.dissipation_quadratic(f, 5.0, 0.3, 0.02))
    assert [exact["d0"], exact["d1"], exact["d2"]] == pytest.approx([5.0, 0.3, 0.02], rel=1e-9)
    fit = fits.fit_quadratic(f, noisy(scaling.dissipation_quadratic(f, *d), rng))
    # with the paper's coefficients d0 dominates weak contacts and d2 strong ones: both are
    # well determined; d1 is a small correction in between, recovered within its error
    for name, true in zip(("d0", "d1", "d2"), d, strict=True):
        assert abs(fit[name] - true) < 4 * fit.stderr[name]
    assert fit.stderr["d0"] < 0.02 * d[0]
    assert fit.stderr["d2"] < 0.02 * d[2]


def test_two_regimes_detects_transition() -> None:
    rng = np.random.default_rng(RNG_SEED + 4)
    x = 4.0 * np.arange(1, 61)  # contacts of equal beads are 4 R* apart
    xt = x[12]
    # a continuous two-regime decay: exponential up to xt, C/x beyond
    b, c = 0.06, 0.3
    a = c / xt * np.exp(b * xt)
    y = np.where(x < xt, a * np.exp(-b * x), c / x)
    result = fits.fit_two_regimes(x, noisy(y, rng))
    # the detected breakpoint is within one contact of the true one
    assert abs(result.transition_index - 12) <= 1
    assert abs(result.exponential["b"] - b) < 4 * result.exponential.stderr["b"] + 0.005
    assert result.inverse["C"] == pytest.approx(c, rel=0.03)


@pytest.mark.parametrize(
    ("func", "args", "message"),
    [
        (fits.fit_exponential, ([1, 2], [1, 2]), "at least 3 points"),
        (fits.fit_exponential, ([1, 2, 3], [1, -2, 3]), "must be > 0"),
        (fits.fit_inverse, ([0, 1, 2], [1, 2, 3]), "x must be > 0"),
        (fits.fit_power, ([1, 2, 3], [1, 2]), "differ in length"),
        (fits.fit_quadratic, ([1, 2, 3, np.nan], [1, 2, 3, 4]), "finite"),
        (fits.fit_two_regimes, (np.arange(1, 7), np.ones(6), 2), "min_points"),
    ],
)
def test_bad_input(func: object, args: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        func(*args)  # type: ignore[operator]


def test_total_dissipation_is_the_integral() -> None:
    """The closed form of Eq. 30 equals quadrature of Eqs. 28-29; printed Eq. 32 does not."""
    # force_scale = E* R*^2 / F_y of the brass chain, which Eqs. 28-29 leave out as printed
    p = {"x1": 4.0, "xt": 28.0, "i_tilde": 0.46, "a": 3.74e-2, "b": 0.256, "c": 0.268,
         "d0": 1.23e-4, "d1": -3.63e-7, "d2": 1.86e-8, "force_scale": 7.2e4}

    def integrand(u: float) -> float:
        amp = p["force_scale"] * p["i_tilde"]
        f = p["a"] * amp * np.exp(-p["b"] * u) if u < p["xt"] else p["c"] * amp / u
        return float(scaling.dissipation_quadratic(f, p["d0"], p["d1"], p["d2"]))

    for xn in (10.0, 28.0, 200.0):
        pts = [p["xt"]] if xn > p["xt"] else None
        expected = quad(integrand, p["x1"], xn, points=pts, epsrel=1e-12)[0]
        got = float(scaling.total_dissipation(xn, **p))
        assert got == pytest.approx(expected, rel=1e-9)
    # the printed Eq. 32 multiplies by b where the integral divides: it differs at x~ = 10
    printed = float(scaling.total_dissipation_eq32(10.0, **p))
    assert abs(printed / float(scaling.total_dissipation(10.0, **p)) - 1) > 0.01


def test_normalisations() -> None:
    """Eqs. 22-24 for the paper's brass chain, recomputed by hand."""
    estar = 115e9 / (2 * (1 - 0.3**2))
    rstar = 4.7625e-3 / 2
    tau = scaling.intrinsic_time(8500.0, rstar, estar)
    assert tau == pytest.approx(np.sqrt(np.pi * 8500.0 * rstar**2 / (4 * estar)), rel=1e-15)
    i = scaling.impulse(20e3, 10e-6)
    assert i == pytest.approx(0.127, rel=3e-3)  # the paper's Table 1 value 1.27e-1 N s
    assert scaling.impulse_tilde(i, estar, rstar, tau) * estar * rstar**2 * tau == (
        pytest.approx(i, rel=1e-14))
    with pytest.raises(ValueError, match="rho must be > 0"):
        scaling.intrinsic_time(0.0, rstar, estar)
