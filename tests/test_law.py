"""The C++ contact law (through :mod:`granwave.core.law`) against the paper's closed forms.

Every expected value is computed here, from the equations of Pal, Awasthi & Geubelle 2013
(Sect. 2) and of Thornton 1997, written out independently of ``pair_style/contact_law.h``.
The library is only ever the thing under test.

Tolerances
----------
``RTOL_CLOSED``
    Library and reference evaluate the same closed form in double precision with a different
    order of operations: a few tens of roundings (1.1e-16 each) plus ``exp``/``pow`` (<= 1 ulp)
    stay below 1e-14. 1e-12 leaves a margin of 100 and is still 1e9 times finer than the
    smallest defect measured here (the 3.1e-3 force jump at yield).
``RTOL_WORK``
    The law's loading work is a closed form (the PAG plastic curve through the incomplete
    gamma function), exact to a few 1e-16; the reference here is quad of the loading force,
    which meets ``EPSREL_QUAD`` and asserts an error estimate below 10 times that. 1e-11
    bounds the reference's error; a wrong constant changes the work by >= 1e-3 relative.
``RTOL_EQ31``
    The corrected Eq. 31 (docs/paper_discrepancies.md, item 7) against ``loading_work()``: two
    closed forms of the same integral in double precision, the reference through scipy's
    incomplete gamma. Its term dp e^c2 c2^-s (Gamma(s, c2) - Gamma(s, c2 t)) multiplies
    gammas of size ~1 by ~200, so rounding leaves ~2e-14 F_y alpha_y absolute near yield
    (measured worst 3.0e-14 on 550 points to 1000 alpha_y). 2e-13 of (1 + |E~|) bounds it; a
    term dropped or a constant changed moves E~ by >= 1e-3.
``EPSREL_QUAD``
    Requested relative accuracy of :func:`scipy.integrate.quad` (smooth pieces, kinks passed
    as break points): 1e-12, far below every tolerance it is compared with.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from decimal import Decimal, localcontext

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import quad
from scipy.special import gamma, gammaincc

from granwave.core.law import ContactLaw

# the paper's brass (Sects. 2.1 and 3.2): radius 3/16 inch = 4.7625 mm (3/8 inch diameter)
E_BRASS = 115e9
NU_BRASS = 0.30
SIGMA_Y = 550e6
R_BRASS = 4.7625e-3
ESTAR = E_BRASS / (2.0 * (1.0 - NU_BRASS**2))  # 1/E* = 2 (1 - nu^2)/E, same material
P_Y = 1.60 * SIGMA_Y  # contact yield stress, Sect. 2.2.1

RSTAR_EQUAL = R_BRASS / 2.0  # Eq. 1 with R1 = R2
R_SMALL, R_LARGE = 4.7625e-3, 9.525e-3  # radius ratio 2 (paper: 1.5 to 4)
RSTAR_UNEQUAL = R_SMALL * R_LARGE / (R_SMALL + R_LARGE)  # Eq. 1
RSTARS = [RSTAR_EQUAL, RSTAR_UNEQUAL]

RTOL_CLOSED = 1e-12
RTOL_WORK = 1e-11
RTOL_EQ31 = 2e-13
EPSREL_QUAD = 1e-12

# continuous-form constants, derived here from their definitions
ALPHA0_CONT = (2.37 / 1.14) ** (1.0 / (1.14 - 1.0))  # d(x^1.14)/dx = 2.37
C5_CONT = 2.37 * ALPHA0_CONT - ALPHA0_CONT**1.14  # line tangent to x^1.14 there
FORMS = ["printed", "continuous"]


# ---------------------------------------------------------------------------------------------
# reference formulas
# ---------------------------------------------------------------------------------------------


def pag(form: str) -> ContactLaw:
    """PAG law for brass in one form.

    Parameters
    ----------
    form : {"printed", "continuous"}
        ``pag_form`` option.

    Returns
    -------
    ContactLaw
        The law under test.
    """
    return ContactLaw("pag", E=E_BRASS, nu=NU_BRASS, sigma_y=SIGMA_Y, pag_form=form)


def thornton(pressure: str) -> ContactLaw:
    """Thornton law for brass with one choice of plastic pressure.

    Parameters
    ----------
    pressure : {"p_y", "sigma_y"}
        ``thornton_pressure`` option.

    Returns
    -------
    ContactLaw
        The law under test.
    """
    return ContactLaw(
        "thornton", E=E_BRASS, nu=NU_BRASS, sigma_y=SIGMA_Y, thornton_pressure=pressure
    )


def ref_alpha_y(rstar: float) -> float:
    """Overlap at first yield, Eq. 2: ``pi^2/4 (p_y/E*)^2 R*``."""
    return math.pi**2 / 4.0 * (P_Y / ESTAR) ** 2 * rstar


def ref_hertz(rstar: float, alpha: float) -> float:
    """Hertz force ``4/3 E* R*^(1/2) alpha^(3/2)`` (Eq. 3 at alpha_y)."""
    return 4.0 / 3.0 * ESTAR * math.sqrt(rstar) * alpha**1.5


def ref_force_y(rstar: float) -> float:
    """Force at first yield, Eq. 3."""
    return ref_hertz(rstar, ref_alpha_y(rstar))


def ref_pag_loading(form: str, rstar: float, alpha: float) -> float:
    """PAG first-loading force: Hertz to yield, then Eqs. 14-15 (or the continuous form).

    Parameters
    ----------
    form : {"printed", "continuous"}
        Printed: ``2.48 - 1.41 exp(...)``, switch at 177.6, c5 = 59.96. Continuous:
        ``2.48 - (2.48 - 3.2/3) exp(...)``, switch and c5 of the tangent line.
    rstar : float
        Effective radius.
    alpha : float
        Overlap (> 0).

    Returns
    -------
    float
        Force.
    """
    ay = ref_alpha_y(rstar)
    x = alpha / ay
    if x <= 1.0:
        return ref_hertz(rstar, alpha)
    area_y = math.pi * rstar * ay  # Eq. 9
    decay = math.exp(-0.098 * (x - 1.0))
    if form == "printed":
        pbar = 2.48 - 1.41 * decay  # Eq. 14
        area = x**1.14 if x < 177.6 else 2.37 * x - 59.96  # Eq. 15
    else:
        pbar = 2.48 - (2.48 - 2.0 * 1.6 / 3.0) * decay  # Eq. 8 with Eq. 7 unrounded
        area = x**1.14 if x < ALPHA0_CONT else 2.37 * x - C5_CONT
    return SIGMA_Y * area_y * pbar * area


def ref_pag_residual(form: str, rstar: float, alpha_max: float) -> float:
    """Residual overlap: Eq. 17 as printed (25.0) or Eq. 13 (c7 - c6 = 24.99)."""
    ay = ref_alpha_y(rstar)
    x = alpha_max / ay
    amp = 25.0 if form == "printed" else 25.94 - 0.95
    return ay * (0.95 * x - 25.94 + amp * math.exp(-0.015 * (x - 1.0)))


def ref_pag_exponent(form: str, rstar: float, alpha_max: float) -> float:
    """Unloading exponent: 1.35 printed, 1.35 + 0.15 exp(-c8 (x - 1)) continuous."""
    if form == "printed":
        return 1.35
    x = alpha_max / ref_alpha_y(rstar)
    return 1.35 + 0.15 * math.exp(-0.015 * (x - 1.0))


def ref_pag_unloading(form: str, rstar: float, alpha: float, alpha_max: float) -> float:
    """Unloading/reloading force of Eq. 16 on the branch that starts at alpha_max."""
    ar = ref_pag_residual(form, rstar, alpha_max)
    if alpha <= ar:
        return 0.0
    n = ref_pag_exponent(form, rstar, alpha_max)
    fmax = ref_pag_loading(form, rstar, alpha_max)
    return fmax * ((alpha - ar) / (alpha_max - ar)) ** n


def thornton_pressure_value(pressure: str) -> float:
    """Pressure of Thornton's plastic line: p_y = 1.6 sigma_y or sigma_y (Eq. 4 printed)."""
    return P_Y if pressure == "p_y" else SIGMA_Y


def ref_thornton_loading(pressure: str, rstar: float, alpha: float) -> float:
    """Thornton loading: Hertz, then ``F_y + pi p R* (alpha - alpha_y)`` (Eq. 4)."""
    ay = ref_alpha_y(rstar)
    if alpha <= ay:
        return ref_hertz(rstar, alpha)
    return ref_force_y(rstar) + math.pi * thornton_pressure_value(pressure) * rstar * (alpha - ay)


def ref_thornton_branch(pressure: str, rstar: float, alpha_max: float) -> tuple[float, float]:
    """Thornton unloading radius and residual overlap (Eqs. 5-6).

    Parameters
    ----------
    pressure : {"p_y", "sigma_y"}
        Pressure used in Eq. 4 and Eq. 6.
    rstar, alpha_max : float
        Effective radius and overlap at the onset of unloading (> alpha_y).

    Returns
    -------
    tuple of float
        ``(R_p*, alpha_p)`` with Eq. 5 satisfied at ``(alpha_max, F_max)``.
    """
    p = thornton_pressure_value(pressure)
    fmax = ref_thornton_loading(pressure, rstar, alpha_max)
    fy = ref_force_y(rstar)
    rp = 4.0 * ESTAR / (3.0 * fmax) * ((2.0 * fmax + fy) / (2.0 * math.pi * p)) ** 1.5
    alpha_p = alpha_max - (3.0 * fmax / (4.0 * ESTAR * math.sqrt(rp))) ** (2.0 / 3.0)
    return rp, alpha_p


def integrate(f: Callable[[float], float], a: float, b: float, breaks: list[float]) -> float:
    """Integrate ``f`` from a to b with quad, splitting at the break points inside (a, b).

    Parameters
    ----------
    f : callable
        Scalar integrand.
    a, b : float
        Limits, ``a < b``.
    breaks : list of float
        Kinks or jumps of ``f``; those strictly inside (a, b) are passed to quad.

    Returns
    -------
    float
        The integral.
    """
    inside = sorted(p for p in breaks if a < p < b)
    value, err = quad(f, a, b, points=inside or None, epsabs=0.0, epsrel=EPSREL_QUAD, limit=500)
    assert err <= 10 * EPSREL_QUAD * abs(value) + 1e-300  # quad met its target
    return value


def scalar(x: NDArray[np.float64]) -> float:
    """The single element of a length-1 array returned by the law."""
    assert x.shape == (1,)
    return float(x[0])


# ---------------------------------------------------------------------------------------------
# yield point (Eqs. 1-3)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("rstar", RSTARS, ids=["equal", "unequal"])
@pytest.mark.parametrize(
    "law", [pag("printed"), pag("continuous"), thornton("p_y"), thornton("sigma_y")]
)
def test_yield_point_is_hertz(law: ContactLaw, rstar: float) -> None:
    """alpha_y (Eq. 2), F_y (Eq. 3) and the Hertz branch below yield, for two radius pairs."""
    ay = law.alpha_y(rstar)
    assert ay == pytest.approx(ref_alpha_y(rstar), rel=RTOL_CLOSED)
    assert law.force_y(rstar) == pytest.approx(ref_force_y(rstar), rel=RTOL_CLOSED)
    # at alpha_y itself the law is still on the Hertz branch and gives F_y
    assert scalar(law.loading_force(rstar, ay)) == pytest.approx(
        ref_force_y(rstar), rel=RTOL_CLOSED
    )
    for x in (1e-3, 0.3, 0.999):
        assert scalar(law.loading_force(rstar, x * ay)) == pytest.approx(
            ref_hertz(rstar, x * ay), rel=RTOL_CLOSED
        )


def test_brass_yield_force_is_about_5_newton() -> None:
    """The paper's "around 5 N" (Sect. 2.2.1): 5.0015 N for R = 4.7625 mm equal spheres."""
    law = pag("printed")
    # the paper rounds to one digit; 5.0015 N is what Eqs. 2-3 give for these constants
    assert law.force_y(RSTAR_EQUAL) == pytest.approx(5.0015, abs=5e-4)
    assert law.alpha_y(RSTAR_EQUAL) == pytest.approx(1.1396e-6, rel=1e-4)  # 5 digits shown
    # F_y scales as R*^2 (alpha_y as R*): the law depends on the pair only through R*
    ratio = law.force_y(RSTAR_UNEQUAL) / law.force_y(RSTAR_EQUAL)
    assert ratio == pytest.approx((RSTAR_UNEQUAL / RSTAR_EQUAL) ** 2, rel=RTOL_CLOSED)


# ---------------------------------------------------------------------------------------------
# PAG loading (Eqs. 14-15) and residual overlap (Eq. 17 / Eq. 13)
# ---------------------------------------------------------------------------------------------

# both sides of 177.6, and inside (177.6, 186.34) where the two forms use different pieces
LOADING_POINTS = [
    1.0 + 1e-6,
    1.5,
    10.0,
    100.0,
    177.0,
    177.59,
    177.61,
    180.0,
    186.0,
    186.7,
    250.0,
    1000.0,
    5000.0,
]


@pytest.mark.parametrize("rstar", RSTARS, ids=["equal", "unequal"])
@pytest.mark.parametrize("form", FORMS)
def test_pag_loading_matches_eqs_14_15(form: str, rstar: float) -> None:
    """The loading force equals Eq. 14 with Eq. 15 (or the continuous form) at chosen points."""
    law = pag(form)
    ay = ref_alpha_y(rstar)
    for x in LOADING_POINTS:
        expected = ref_pag_loading(form, rstar, x * ay)
        got = scalar(law.loading_force(rstar, x * ay))
        assert got == pytest.approx(expected, rel=RTOL_CLOSED), f"alpha/alpha_y = {x}"


def test_area_switch() -> None:
    """177.6 as printed; the tangent point (c4/c3)^(1/(c3-1)) = 186.34 in the continuous form."""
    assert pag("printed").area_switch() == 177.6
    assert pag("continuous").area_switch() == pytest.approx(ALPHA0_CONT, rel=RTOL_CLOSED)
    assert ALPHA0_CONT == pytest.approx(186.342, abs=1e-3)  # printed to 3 decimals in docs


@pytest.mark.parametrize("form", FORMS)
def test_pag_residual_and_exponent(form: str) -> None:
    """alpha_R of Eq. 17 (25.0) or Eq. 13 (24.99) and the unloading exponent n."""
    law = pag(form)
    rstar = RSTAR_EQUAL
    ay = ref_alpha_y(rstar)
    for x in (1.0 + 1e-9, 1.05, 2.0, 20.0, 177.0, 178.0, 500.0, 1000.0):
        b = law.branch(rstar, x * ay)
        assert b.alpha_max == x * ay
        assert b.f_max == pytest.approx(ref_pag_loading(form, rstar, x * ay), rel=RTOL_CLOSED)
        # alpha_R/alpha_y is a sum of terms of size ~26 that cancel near yield: absolute
        # rounding ~26 * 1.1e-16 alpha_y, so compare absolutely at 1e-12 alpha_y
        assert b.alpha_r == pytest.approx(ref_pag_residual(form, rstar, x * ay), abs=1e-12 * ay)
        assert b.n == pytest.approx(ref_pag_exponent(form, rstar, x * ay), rel=RTOL_CLOSED)
    at_yield = law.branch(rstar, ay * (1.0 + 1e-12))
    if form == "printed":
        # Eq. 17 at alpha_max = alpha_y: 0.95 - 25.94 + 25.0 = 0.01
        assert at_yield.alpha_r / ay == pytest.approx(0.01, abs=1e-11)
        assert at_yield.n == 1.35
    else:
        # Eq. 13 vanishes at yield and n is Hertz's 3/2 there (slopes ~1 per unit of x,
        # times the 1e-12 offset: 1e-11 absolute covers them)
        assert at_yield.alpha_r / ay == pytest.approx(0.0, abs=1e-11)
        assert at_yield.n == pytest.approx(1.5, abs=1e-11)
    # below yield every form unloads along Hertz
    below = law.branch(rstar, 0.9 * ay)
    assert (below.alpha_r, below.n) == (0.0, 1.5)


# ---------------------------------------------------------------------------------------------
# unloading (Eq. 16) and reloading
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("x_max", [1.05, 30.0, 177.0, 400.0])
@pytest.mark.parametrize("form", FORMS)
def test_unloading_reaches_zero_at_alpha_r(form: str, x_max: float) -> None:
    """Eq. 16 along the branch; zero force exactly at alpha_R and below it."""
    law = pag(form)
    rstar = RSTAR_EQUAL
    ay = ref_alpha_y(rstar)
    am = x_max * ay
    ar = ref_pag_residual(form, rstar, am)
    for s in (0.999, 0.7, 0.3, 0.01):
        alpha = ar + s * (am - ar)
        f, _ = law.force(rstar, alpha, am)
        assert scalar(f) == pytest.approx(
            ref_pag_unloading(form, rstar, alpha, am), rel=RTOL_CLOSED
        )
    ar_lib = law.branch(rstar, am).alpha_r
    f_at, u_at = law.force(rstar, ar_lib, am)
    assert scalar(f_at) == 0.0 and scalar(u_at) == 0.0  # exactly zero, no round-off sliver
    below = np.array([np.nextafter(ar_lib, 0.0), 0.9 * ar_lib, 0.5 * ar_lib, 1e-3 * ar_lib])
    f, u = law.force(rstar, below, am)
    assert np.all(f == 0.0) and np.all(u == 0.0)
    above = np.nextafter(ar_lib, np.inf) + 1e-9 * (am - ar_lib)
    assert scalar(law.force(rstar, above, am)[0]) > 0.0


def history_forces(
    law: ContactLaw, rstar: float, path: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Forces along an overlap history, with the largest previous overlap as memory.

    Parameters
    ----------
    law : ContactLaw
        Law under test.
    rstar : float
        Effective radius.
    path : ndarray
        Overlaps, in time order.

    Returns
    -------
    forces, memory : ndarray
        Force at each step, and the alpha_max passed to the law (maximum of the earlier steps).
    """
    memory = np.concatenate([[0.0], np.maximum.accumulate(path)[:-1]])
    forces, _ = law.force(rstar, path, memory)
    return forces, memory


@pytest.mark.parametrize("form", FORMS)
def test_reloading_returns_to_fmax_then_follows_loading(form: str) -> None:
    """Load to alpha_max, unload below alpha_R, reload past alpha_max: Eq. 16 then Eq. 14."""
    law = pag(form)
    rstar = RSTAR_UNEQUAL
    ay = ref_alpha_y(rstar)
    am = 60.0 * ay
    ar = ref_pag_residual(form, rstar, am)
    path = np.concatenate(
        [
            np.linspace(0.0, am, 41)[1:],  # first loading up to alpha_max
            np.linspace(am, 0.5 * ar, 31)[1:],  # unloading past alpha_R
            np.linspace(0.5 * ar, am, 37)[1:],  # reloading, ends exactly at alpha_max
            np.linspace(am, 1.5 * am, 11)[1:],  # loading beyond alpha_max
        ]
    )
    forces, memory = history_forces(law, rstar, path)
    fmax = ref_pag_loading(form, rstar, am)
    for alpha, mem, f in zip(path, memory, forces, strict=True):
        if alpha >= mem:
            expected = ref_pag_loading(form, rstar, alpha)
        else:
            expected = ref_pag_unloading(form, rstar, alpha, am)
        assert f == pytest.approx(expected, rel=RTOL_CLOSED, abs=0.0), f"alpha = {alpha}"
    back = 40 + 30 + 36 - 1  # last reloading step, alpha == alpha_max
    assert path[back] == am and memory[back] == am
    assert forces[back] == pytest.approx(fmax, rel=RTOL_CLOSED)
    # strictly between alpha_R and alpha_max the branch lies below the loading curve
    inner = (path > ar) & (path < am) & (memory == am)
    load_inner = np.array([ref_pag_loading(form, rstar, a) for a in path[inner]])
    assert np.all(forces[inner] < load_inner)


# ---------------------------------------------------------------------------------------------
# energies
# ---------------------------------------------------------------------------------------------

ENERGY_LAWS = [
    ("printed", pag("printed")),
    ("continuous", pag("continuous")),
    ("thornton p_y", thornton("p_y")),
    ("thornton sigma_y", thornton("sigma_y")),
]


def law_force(law: ContactLaw, rstar: float, alpha_max: float) -> Callable[[float], float]:
    """Scalar force of the law on the branch of ``alpha_max``, in units of F_y vs alpha/alpha_y.

    quad then works on O(1) numbers; the caller scales the result by ``F_y alpha_y``.
    """
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)

    def f(x: float) -> float:
        return scalar(law.force(rstar, x * ay, alpha_max)[0]) / fy

    return f


@pytest.mark.parametrize("x_max", [0.7, 1.05, 12.0, 177.0, 190.0, 800.0])
@pytest.mark.parametrize("name,law", ENERGY_LAWS, ids=[n for n, _ in ENERGY_LAWS])
def test_branch_energy_is_integral_of_branch_force(
    name: str, law: ContactLaw, x_max: float
) -> None:
    """Energy from force() equals quad of the branch force from alpha_R, on and off loading."""
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    am = x_max * ay
    b = law.branch(rstar, am)
    f = law_force(law, rstar, am)
    for s in (1.0, 0.6, 0.2):
        alpha = b.alpha_r + s * (am - b.alpha_r)
        _, u = law.force(rstar, alpha, am)
        expected = integrate(f, b.alpha_r / ay, alpha / ay, []) * fy * ay
        # the closed form f_max span/(n+1) s^(n+1) against quad at 1e-12: allow 1e-10
        assert scalar(u) == pytest.approx(expected, rel=1e-10), f"{name}, s = {s}"
    # beyond alpha_max the contact is on the loading curve: energy of the branch through alpha
    alpha = 1.2 * am
    _, u = law.force(rstar, alpha, am)
    b_new = law.branch(rstar, alpha)
    f_new = law_force(law, rstar, alpha)
    expected = integrate(f_new, b_new.alpha_r / ay, alpha / ay, []) * fy * ay
    assert scalar(u) == pytest.approx(expected, rel=1e-10)


def loading_integral(law: ContactLaw, rstar: float, a: float, b: float) -> float:
    """quad of the law's loading force from a to b, split at alpha_y and the area switch."""
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)

    def f(x: float) -> float:
        return scalar(law.loading_force(rstar, x * ay)) / fy

    breaks = [1.0] + ([law.area_switch()] if law.model == "pag" else [])
    return integrate(f, a / ay, b / ay, breaks) * fy * ay


WORK_RANGES = [
    (0.0, 0.6),
    (0.0, 1.0),
    (0.0, 1.3),
    (0.0, 4.96),
    (0.4, 9.0),
    (0.0, 177.6),
    (0.0, 178.0),
    (150.0, 250.0),
    (1.0, 186.5),
    (0.0, 1000.0),
    (300.0, 301.0),
]


@pytest.mark.parametrize("xa,xb", WORK_RANGES)
@pytest.mark.parametrize("name,law", ENERGY_LAWS, ids=[n for n, _ in ENERGY_LAWS])
def test_loading_work_is_integral_of_loading_force(
    name: str, law: ContactLaw, xa: float, xb: float
) -> None:
    """loading_work equals quad of loading_force, across the kinks at 1 and the area switch."""
    rstar = RSTAR_UNEQUAL
    ay = law.alpha_y(rstar)
    expected = loading_integral(law, rstar, xa * ay, xb * ay)
    got = law.loading_work(rstar, xa * ay, xb * ay)
    # the reference is quad (see RTOL_WORK); below yield both are 2/5 F alpha
    rtol = RTOL_WORK if xb > 1.0 else RTOL_CLOSED
    assert got == pytest.approx(expected, rel=rtol)


def test_loading_work_closed_forms() -> None:
    """Hertz part 2/5 F_y alpha_y; Thornton's line integrated by hand."""
    rstar = RSTAR_EQUAL
    ay, fy = ref_alpha_y(rstar), ref_force_y(rstar)
    for law in (pag("printed"), pag("continuous"), thornton("p_y")):
        assert law.loading_work(rstar, 0.0, ay) == pytest.approx(0.4 * fy * ay, rel=RTOL_CLOSED)
    for pressure in ("p_y", "sigma_y"):
        p = thornton_pressure_value(pressure)
        u = 49.0 * ay  # alpha - alpha_y at alpha = 50 alpha_y
        expected = 0.4 * fy * ay + fy * u + 0.5 * math.pi * p * rstar * u * u
        got = thornton(pressure).loading_work(rstar, 0.0, 50.0 * ay)
        assert got == pytest.approx(expected, rel=RTOL_CLOSED)


@pytest.mark.parametrize("x_max", [0.5, 1.05, 3.0, 177.5, 177.7, 700.0])
@pytest.mark.parametrize("name,law", ENERGY_LAWS, ids=[n for n, _ in ENERGY_LAWS])
def test_dissipation_is_loading_work_minus_branch_energy(
    name: str, law: ContactLaw, x_max: float
) -> None:
    """dissipation(alpha_max) = quad(loading) - quad(unloading branch)."""
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    am = x_max * ay
    work = loading_integral(law, rstar, 0.0, am)
    b = law.branch(rstar, am)
    stored = integrate(law_force(law, rstar, am), b.alpha_r / ay, x_max, []) * fy * ay
    got = scalar(law.dissipation(rstar, am))
    # quad's error on the work (RTOL_WORK of it) carries over to the difference
    assert got == pytest.approx(work - stored, abs=RTOL_WORK * work)


def eq31_loading_work(form: str, x: float) -> float:
    """The loading part of the corrected Eq. 31: int_0^x F~ dx~ in units of F_y alpha_y.

    Written from docs/paper_discrepancies.md (item 7) with scipy's incomplete gamma function.
    """
    c1, c2, c3, c4 = 2.48, 0.098, 1.14, 2.37
    p0, alpha0, c5 = (1.07, 177.6, 59.96) if form == "printed" else (
        2.0 * 1.60 / 3.0, ALPHA0_CONT, C5_CONT)
    if x <= 1.0:
        return 0.4 * x**2.5
    k = 3.0 / (2.0 * 1.60)  # sigma_y A_y / F_y
    dp, s = c1 - p0, c3 + 1.0

    def upper_gamma(z: float) -> float:
        return float(gammaincc(s, z) * gamma(s))

    t = min(x, alpha0)
    work = 0.4 + k * (c1 * (t**s - 1.0) / s
                      - dp * math.exp(c2) * c2**-s * (upper_gamma(c2) - upper_gamma(c2 * t)))
    if x >= alpha0:
        def g(u: float) -> float:
            return math.exp(-c2 * (u - 1.0)) * (c2 * (c4 * u - c5) + c4)

        work += k * (c1 * ((c4 * x - c5) ** 2 - (c4 * alpha0 - c5) ** 2) / (2.0 * c4)
                     + dp / c2**2 * (g(x) - g(alpha0)))
    return work


@pytest.mark.parametrize("form", FORMS)
def test_loading_work_is_corrected_eq31(form: str) -> None:
    """loading_work equals the corrected Eq. 31's loading part from yield to 1000 alpha_y."""
    law = pag(form)
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    x0 = law.area_switch()
    xs = [0.5, 1.0, 1.0 + 1e-9, 1.001, 1.05, 1.5, 2.0, 5.0, 10.0, 30.0, 100.0,
          x0 * (1 - 1e-9), x0 * (1 + 1e-9), 250.0, 1000.0]
    for x in xs:
        expected = eq31_loading_work(form, x)
        got = law.loading_work(rstar, 0.0, x * ay) / (fy * ay)
        assert got == pytest.approx(expected, abs=RTOL_EQ31 * (1.0 + abs(expected))), x


# ---------------------------------------------------------------------------------------------
# Thornton (Eqs. 4-6)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("pressure", ["p_y", "sigma_y"])
def test_thornton_loading_line_and_unloading(pressure: str) -> None:
    """Eq. 4 line with p_y or sigma_y; Eq. 5-6 unloading with R_p* and alpha_p from alpha_max."""
    law = thornton(pressure)
    rstar = RSTAR_UNEQUAL
    ay = ref_alpha_y(rstar)
    for x in (1.0 + 1e-6, 1.5, 10.0, 100.0, 1000.0):
        am = x * ay
        assert scalar(law.loading_force(rstar, am)) == pytest.approx(
            ref_thornton_loading(pressure, rstar, am), rel=RTOL_CLOSED
        )
        rp, alpha_p = ref_thornton_branch(pressure, rstar, am)
        b = law.branch(rstar, am)
        # alpha_p = alpha_max - span: absolute rounding ~1e-16 alpha_max, compare at 1e-12
        assert b.alpha_r == pytest.approx(alpha_p, abs=1e-12 * am)
        assert b.n == 1.5
        for s in (0.9, 0.5, 0.1):
            alpha = alpha_p + s * (am - alpha_p)
            expected = 4.0 / 3.0 * ESTAR * math.sqrt(rp) * (alpha - alpha_p) ** 1.5  # Eq. 5
            # alpha - alpha_p carries the 1e-12 am uncertainty of alpha_p: relative 1e-11 / s
            assert scalar(law.force(rstar, alpha, am)[0]) == pytest.approx(expected, rel=1e-10)
        # Eq. 5 passes through (alpha_max, F_max)
        assert scalar(law.force(rstar, am, am)[0]) == pytest.approx(
            ref_thornton_loading(pressure, rstar, am), rel=RTOL_CLOSED
        )


def implied_unloading_radius(law: ContactLaw, rstar: float, alpha_max: float) -> float:
    """R_p* of the law's branch from Eq. 5 at alpha_max: ``(3 F_max / (4 E* span^1.5))^2``."""
    b = law.branch(rstar, alpha_max)
    span = b.alpha_max - b.alpha_r
    return (3.0 * b.f_max / (4.0 * ESTAR * span**1.5)) ** 2


def test_thornton_p_y_is_continuous_at_yield() -> None:
    """With p_y: slope continuous at yield, R_p* = R* and alpha_p = 0 just above yield."""
    law = thornton("p_y")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    h = 1e-8  # relative step: forward difference of a line is exact up to eps/h = 1e-8
    right = (scalar(law.loading_force(rstar, ay * (1 + h))) - fy) / (h * ay)
    left = (fy - scalar(law.loading_force(rstar, ay * (1 - h)))) / (h * ay)
    # Hertz backward difference: truncation 0.25 h, rounding eps/h; both < 1e-6
    assert right == pytest.approx(1.5 * fy / ay, rel=1e-6)
    assert left == pytest.approx(1.5 * fy / ay, rel=1e-6)
    am = ay * (1.0 + 1e-9)
    # alpha_p and R_p* - R* grow linearly from yield: O(1e-9) at this alpha_max
    assert law.branch(rstar, am).alpha_r == pytest.approx(0.0, abs=1e-8 * ay)
    assert implied_unloading_radius(law, rstar, am) == pytest.approx(rstar, rel=1e-8)
    assert scalar(law.dissipation(rstar, am)) == pytest.approx(0.0, abs=1e-8 * fy * ay)
    # Eq. 6's bracket (2F + F_y)/(2 pi p_y) is Thornton's a_max^2 = R* alpha_max
    for x in (1.5, 20.0, 300.0):
        fmax = ref_thornton_loading("p_y", rstar, x * ay)
        rp = 4.0 * ESTAR / (3.0 * fmax) * (rstar * x * ay) ** 1.5
        # span is a difference of overlaps: its rounding relative to the span ~1e-14
        assert implied_unloading_radius(law, rstar, x * ay) == pytest.approx(rp, rel=1e-10)


def test_thornton_sigma_y_is_discontinuous_at_yield() -> None:
    """With sigma_y (Eq. 4/6 printed): slope ratio 1/1.6, R_p* = 1.6^1.5 R*, alpha_p jumps."""
    law = thornton("sigma_y")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    h = 1e-8
    right = (scalar(law.loading_force(rstar, ay * (1 + h))) - fy) / (h * ay)
    left = (fy - scalar(law.loading_force(rstar, ay * (1 - h)))) / (h * ay)
    assert right / left == pytest.approx(1.0 / 1.6, rel=1e-6)  # as in the p_y test
    am = ay * (1.0 + 1e-9)
    assert implied_unloading_radius(law, rstar, am) == pytest.approx(1.6**1.5 * rstar, rel=1e-8)
    # Eq. 5 through (alpha_y, F_y) with R_p* = 1.6^1.5 R*: alpha_p = (1 - 1.6^-1/2) alpha_y
    jump = 1.0 - 1.6**-0.5
    assert law.branch(rstar, am).alpha_r / ay == pytest.approx(jump, abs=1e-8)
    # and the dissipation jumps from 0 to 2/5 F_y alpha_y (1 - (1 - jump)) = 0.4 jump
    d = law.dissipation(rstar, np.array([ay, am])) / (fy * ay)
    assert d[0] == 0.0
    assert d[1] == pytest.approx(0.4 * jump, abs=1e-8)
    # the bracket of Eq. 6 is a_max^2 + 0.6 a_y^2 with sigma_y, not a_max^2
    for x in (1.5, 20.0, 300.0):
        fmax = ref_thornton_loading("sigma_y", rstar, x * ay)
        rp = 4.0 * ESTAR / (3.0 * fmax) * (rstar * (x * ay + 0.6 * ay)) ** 1.5
        assert implied_unloading_radius(law, rstar, x * ay) == pytest.approx(rp, rel=1e-10)


# ---------------------------------------------------------------------------------------------
# Hertz
# ---------------------------------------------------------------------------------------------


def test_hertz_is_reversible() -> None:
    """No memory, no residual overlap, zero dissipation."""
    law = ContactLaw("hertz", E=E_BRASS, nu=NU_BRASS)
    rstar = RSTAR_UNEQUAL
    alphas = np.array([1e-8, 1e-6, 3e-5, 2e-4])
    for am in alphas:
        f, u = law.force(rstar, alphas, am)
        expected = np.array([ref_hertz(rstar, a) for a in alphas])
        np.testing.assert_allclose(f, expected, rtol=RTOL_CLOSED)
        np.testing.assert_allclose(u, 0.4 * expected * alphas, rtol=RTOL_CLOSED)
    work = np.array([law.loading_work(rstar, 0.0, a) for a in alphas])
    np.testing.assert_allclose(work, 0.4 * expected * alphas, rtol=RTOL_CLOSED)
    # W - U of two equal closed forms: rounding of the work, RTOL_CLOSED of it
    assert np.all(np.abs(law.dissipation(rstar, alphas)) <= RTOL_CLOSED * work)
    assert law.branch(rstar, 2e-4).alpha_r == 0.0


# ---------------------------------------------------------------------------------------------
# known defects of the printed form, and their absence in the continuous form
# ---------------------------------------------------------------------------------------------


def test_printed_force_jump_at_yield() -> None:
    """F(alpha_y+)/F_y = 1.07 pi / (2 pi 1.6 / 3) = 1.003125."""
    law = pag("printed")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    above = scalar(law.loading_force(rstar, np.nextafter(ay, np.inf)))
    expected = 1.07 * math.pi / (2.0 * math.pi * 1.6 / 3.0)
    assert expected == pytest.approx(1.003125, rel=RTOL_CLOSED)
    # one ulp above alpha_y the smooth part changes by ~1e-16: RTOL_CLOSED holds
    assert above / fy == pytest.approx(expected, rel=RTOL_CLOSED)


def test_printed_force_jump_at_area_switch() -> None:
    """At 177.6 the force drops by (2.37*177.6 - 59.96)/177.6^1.14 - 1 = -1.58 %."""
    law = pag("printed")
    rstar = RSTAR_EQUAL
    ay = law.alpha_y(rstar)
    x0 = 177.6
    below = scalar(law.loading_force(rstar, x0 * ay * (1.0 - 1e-13)))
    above = scalar(law.loading_force(rstar, x0 * ay * (1.0 + 1e-13)))
    expected = (2.37 * x0 - 59.96) / x0**1.14
    # the smooth variation over 2e-13 relative in alpha is ~3e-13: below RTOL_CLOSED
    assert above / below == pytest.approx(expected, rel=RTOL_CLOSED)
    assert expected - 1.0 == pytest.approx(-0.0158, abs=5e-5)  # 3 digits in the docs


def test_printed_area_pieces_never_intersect() -> None:
    """x^1.14 - (2.37 x - 59.96) > 0 for all x: the paper's "intersection" at 177.6 is not one."""
    x = np.linspace(1.0, 1e4, 2_000_001)
    gap = x**1.14 - (2.37 * x - 59.96)
    # the gap is convex; its minimum is at the tangent point of slope 2.37
    assert gap.min() > 5.0
    tangent_gap = ALPHA0_CONT**1.14 - (2.37 * ALPHA0_CONT - 59.96)
    assert tangent_gap == pytest.approx(5.7247, abs=1e-4)  # 4 decimals in the docs
    # grid spacing 5e-3 around a minimum of curvature 1.14*0.14*x^-0.86 ~ 2e-3: error < 1e-7
    assert gap.min() == pytest.approx(tangent_gap, abs=1e-6)
    assert 177.6**1.14 - (2.37 * 177.6 - 59.96) == pytest.approx(5.7937, abs=1e-4)


def printed_cycle_dissipation(x_max: float) -> float:
    """Reference dissipation of one cycle of the printed law, in units of F_y alpha_y."""
    rstar = RSTAR_EQUAL
    ay, fy = ref_alpha_y(rstar), ref_force_y(rstar)

    def f(x: float) -> float:
        return ref_pag_loading("printed", rstar, x * ay) / fy

    work = 0.4 + integrate(f, 1.0, x_max, [177.6])
    fmax = ref_pag_loading("printed", rstar, x_max * ay) / fy
    xr = ref_pag_residual("printed", rstar, x_max * ay) / ay
    return work - fmax * (x_max - xr) / 2.35


def test_printed_negative_dissipation_just_above_yield() -> None:
    """A cycle to 1.05 alpha_y returns more energy than it took; the limit at yield is -0.0226."""
    law = pag("printed")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    d = law.dissipation(rstar, np.array([1.0 + 1e-9, 1.05, 1.1]) * ay) / (fy * ay)
    # limit alpha_max -> alpha_y+: 2/5 - (1.07/1.0667) (1 - 0.01) / 2.35
    limit = 0.4 - 1.07 / (3.2 / 3.0) * 0.99 / 2.35
    assert limit == pytest.approx(-0.02259, abs=1e-5)
    # the 1e-9 offset from yield moves the cycle by ~1e-9 F_y alpha_y
    assert d[0] == pytest.approx(limit, abs=1e-8)
    assert d[1] < 0.0 < d[2]
    # quad's error on a work of ~0.5 F_y alpha_y: RTOL_WORK * 0.5
    assert d[1] == pytest.approx(printed_cycle_dissipation(1.05), abs=RTOL_WORK)
    assert d[2] == pytest.approx(printed_cycle_dissipation(1.1), abs=RTOL_WORK)


def test_continuous_has_no_jump() -> None:
    """Relative force jump < 1e-12 across alpha_y and across the area switch."""
    law = pag("continuous")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    at_y = scalar(law.loading_force(rstar, ay))
    above_y = scalar(law.loading_force(rstar, np.nextafter(ay, np.inf)))
    assert at_y == fy
    assert abs(above_y / at_y - 1.0) < 1e-12
    x0 = law.area_switch()
    below = scalar(law.loading_force(rstar, x0 * ay * (1.0 - 1e-14)))
    above = scalar(law.loading_force(rstar, x0 * ay * (1.0 + 1e-14)))
    assert abs(above / below - 1.0) < 1e-12
    # and the residual overlap starts at zero, n at 3/2: a cycle at yield is reversible
    assert scalar(law.dissipation(rstar, ay * (1.0 + 1e-12))) == pytest.approx(
        0.0, abs=1e-11 * fy * ay
    )


def test_continuous_dissipation_nonnegative_and_monotone() -> None:
    """Dissipation >= 0 and non-decreasing in alpha_max on a dense grid up to 1000 alpha_y."""
    law = pag("continuous")
    rstar = RSTAR_EQUAL
    ay, fy = law.alpha_y(rstar), law.force_y(rstar)
    x = np.concatenate(
        [[0.5, 1.0], 1.0 + np.geomspace(1e-9, 0.1, 300)[:-1], np.linspace(1.1, 1000.0, 20_000)]
    )
    d = law.dissipation(rstar, x * ay) / (fy * ay)
    # Hertz part: W - U of two closed forms of size <= 0.4, rounding a few 1e-17
    assert np.all(np.abs(d[:2]) <= 1e-15)
    # above yield, exact comparisons: increments between grid points (>= 3e-11 near yield,
    # ~0.3 per step later) exceed the rounding of the closed form (~1e-15 of D)
    assert np.all(d[2:] > 0.0)
    assert np.all(np.diff(d[2:]) >= 0.0)


@pytest.mark.parametrize("form", FORMS)
def test_unloading_stiffer_than_loading(form: str) -> None:
    """At alpha_max the unloading branch is at least as stiff as the loading curve."""
    law = pag(form)
    rstar = RSTAR_EQUAL
    ay = law.alpha_y(rstar)
    am = np.concatenate([1.0 + np.geomspace(1e-6, 1.0, 200), np.linspace(2.0, 1000.0, 1000)])
    am = am * ay
    h = 1e-7 * am
    f_max = law.loading_force(rstar, am)
    k_unload = (f_max - law.force(rstar, am - h, am)[0]) / h
    k_load = (law.loading_force(rstar, am + h) - f_max) / h
    # finite differences: truncation ~h * (n-1)/(alpha_max - alpha_R) <= 1e-7 relative and
    # rounding eps F / (h k) ~ 1e-9; the smallest measured ratio is 1.07 (printed) and
    # 1.18 (continuous), both just above yield, so an exact comparison is safe
    assert np.all(k_unload >= k_load)


# ---------------------------------------------------------------------------------------------
# input checking
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"model": "pal"}, r"unknown model 'pal': expected one of \['hertz', 'pag', 'thornton'\]"),
        ({"pag_form": "exact"}, r"unknown pag_form 'exact': expected \['continuous', 'printed'\]"),
        ({"thornton_pressure": "py"}, r"unknown thornton_pressure 'py': expected \['p_y', "),
        ({"E": 0.0}, r"Young's modulus E must be > 0, got 0.0"),
        ({"E": -1.0}, r"Young's modulus E must be > 0, got -1.0"),
        ({"E": math.nan}, r"Young's modulus E must be > 0, got nan"),
        ({"nu": 0.5}, r"Poisson's ratio nu must be in \(-1, 0.5\), got 0.5"),
        ({"nu": -1.0}, r"Poisson's ratio nu must be in \(-1, 0.5\), got -1.0"),
        ({"nu": math.nan}, r"Poisson's ratio nu must be in \(-1, 0.5\), got nan"),
        ({"estar": 0.0}, r"effective modulus estar must be > 0, got 0.0"),
        ({"estar": -5.0}, r"effective modulus estar must be > 0, got -5.0"),
        ({"sigma_y": 0.0}, r"yield strength sigma_y must be > 0 for pag, got 0.0"),
        (
            {"model": "thornton", "sigma_y": -1.0},
            r"yield strength sigma_y must be > 0 for thornton, got -1.0",
        ),
    ],
)
def test_bad_inputs_raise(kwargs: dict[str, object], message: str) -> None:
    """ContactLaw rejects unknown options and non-physical constants with a clear message."""
    args: dict[str, object] = {"model": "pag", "E": E_BRASS, "nu": NU_BRASS, "sigma_y": SIGMA_Y}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        ContactLaw(**args)  # type: ignore[arg-type]


def test_good_inputs_accepted() -> None:
    """Hertz needs no yield strength; an explicit estar overrides E and nu."""
    hertz = ContactLaw("hertz", E=E_BRASS, nu=NU_BRASS)
    assert hertz.estar == pytest.approx(ESTAR, rel=RTOL_CLOSED)
    law = ContactLaw("pag", sigma_y=SIGMA_Y, estar=ESTAR)
    assert law.alpha_y(RSTAR_EQUAL) == pytest.approx(ref_alpha_y(RSTAR_EQUAL), rel=RTOL_CLOSED)


def test_loading_work_from_negative_overlap() -> None:
    """loading_work from a negative alpha_a is the work from 0 (or raises), never NaN.

    The loading force is zero for alpha <= 0 (``loading_force`` says so), so the work from
    -alpha_y equals the work from 0. The C++ law clamps alpha_a to 0 for that (evaluating the
    Hertz part at the negative overlap would take ``sqrt`` of a negative number: NaN).
    """
    law = pag("printed")
    rstar = RSTAR_EQUAL
    ay = law.alpha_y(rstar)
    assert scalar(law.loading_force(rstar, -ay)) == 0.0
    try:
        work = law.loading_work(rstar, -ay, 2.0 * ay)
    except ValueError:
        return
    assert work == pytest.approx(law.loading_work(rstar, 0.0, 2.0 * ay), rel=RTOL_CLOSED)


def test_effective_modulus_is_the_pair_styles() -> None:
    """E* from contact_law.h: exactly E / (2 (1 - nu^2)) for one material (the formula every
    scene used before it was shared), and the Hertz combination for two (to round-off)."""
    from granwave.core.law import effective_modulus  # noqa: PLC0415
    from granwave.core.material import BRASS  # noqa: PLC0415

    assert effective_modulus(115e9, 0.30) == 115e9 / (2.0 * (1.0 - 0.30 * 0.30))
    assert BRASS.estar == effective_modulus(115e9, 0.30)
    two = 1.0 / ((1.0 - 0.30**2) / 115e9 + (1.0 - 0.29**2) / 210e9)
    assert effective_modulus(115e9, 0.30, 210e9, 0.29) == pytest.approx(two, rel=1e-15)
    assert effective_modulus(210e9, 0.29, 115e9, 0.30) == pytest.approx(two, rel=1e-15)


def test_printed_branch_power_is_within_one_ulp() -> None:
    """The printed branches' (s)^1.35 (a table, branch_power.h) against 40-digit decimals.

    Its bound is 1 ulp: the table entry is rounded once (0.5 ulp) and so is the final add
    (0.5 ulp); the series left out and the rounding of t Q(t) (<= 0.0053) add < 1e-18. The
    reference (``decimal`` at 40 digits, the double 1.35 as exponent) is good to 1e-38, so
    1.01 ulp is the bound. x covers the table's octaves uniformly in log x, its edges and
    each bin's first and last value; the values outside it (std::pow) must equal libm's.
    """
    rng = np.random.default_rng(7)
    bins = 1.0 + np.arange(256) / 256.0
    x = np.concatenate([
        rng.uniform(0.0, 1.0, 2000),
        2.0 ** rng.uniform(-32.0, 0.0, 4000),
        bins * 2.0 ** -rng.integers(1, 33, 256),  # each bin's first value (t = 0)
        np.nextafter(bins * 2.0 ** -rng.integers(1, 33, 256), 0.0),  # the bin before's last
        [2.0**-32, 0.5, np.nextafter(1.0, 0.0)],
    ])
    got = ContactLaw.power(x, 1.35)
    with localcontext() as ctx:
        ctx.prec = 40
        y = Decimal(1.35)
        worst = max(abs(Decimal(g) - Decimal(v) ** y) / Decimal(np.spacing(g))
                    for g, v in zip(got.tolist(), x.tolist(), strict=True))
    assert worst <= Decimal("1.01"), f"(s)^1.35 off by {worst:.3f} ulp"
    # exactly 1 at s = 1 (the branch meets the loading curve at alpha_max without a step)
    assert ContactLaw.power(np.array([1.0]), 1.35)[0] == 1.0
    # outside the table's [2^-32, 1]: libm's pow, bit for bit, and NaN stays NaN
    outside = np.array([0.0, 5e-324, 1e-300, np.nextafter(2.0**-32, 0.0), 1.5, 2.0])
    np.testing.assert_array_equal(ContactLaw.power(outside, 1.35), outside**1.35)
    assert np.isnan(ContactLaw.power(np.array([np.nan]), 1.35)[0])
    # other exponents (the continuous form's) are libm's pow, and 3/2 is s sqrt(s)
    s = rng.uniform(0.0, 1.0, 1000)
    np.testing.assert_array_equal(ContactLaw.power(s, 1.4), s**1.4)
    np.testing.assert_array_equal(ContactLaw.power(s, 1.5), s * np.sqrt(s))
