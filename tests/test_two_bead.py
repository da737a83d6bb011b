"""Head-on collisions of two beads (inputs/two_bead.in) against the law integrated in the test.

For a collision of beads 1 (speed v) and 2 (at rest), the relative motion obeys
m* d2(alpha)/dt2 = -F(alpha) with m* = m1 m2 / (m1 + m2). Loading stops at alpha_max where the
loading work equals m* v^2 / 2; the beads separate with the energy stored on the unloading
branch, so e = sqrt(rebound work / absorbed work).
"""

from __future__ import annotations

import math
import re

import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import gamma

from granwave.core.law import ContactLaw
from tests.conftest import BRASS, INPUTS, run_lmp

RESULT = re.compile(
    r"granwave two_bead: restitution (\S+) contact_time (\S+) dissipated (\S+)"
)


def collide(**variables: object) -> tuple[float, float, float]:
    """Run inputs/two_bead.in; return (restitution, contact time, dissipated energy)."""
    proc = run_lmp(INPUTS / "two_bead.in", dict(variables))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    match = RESULT.search(proc.stdout)
    assert match, proc.stdout[-2000:]
    e, tc, dis = (float(g) for g in match.groups())
    assert all(math.isfinite(x) for x in (e, tc, dis))
    return e, tc, dis


def masses(r1: float, r2: float) -> tuple[float, float]:
    """Effective mass and radius of the pair."""
    m1 = 4.0 / 3.0 * math.pi * r1**3 * BRASS["rho"]
    m2 = 4.0 / 3.0 * math.pi * r2**3 * BRASS["rho"]
    return m1 * m2 / (m1 + m2), r1 * r2 / (r1 + r2)


def expected_restitution(law: ContactLaw, rstar: float, mstar: float, v: float) -> float:
    """Restitution from quadrature of the loading and unloading curves of ``law``."""
    e_in = 0.5 * mstar * v * v
    ay = law.alpha_y(rstar)
    kinks = [ay, law.area_switch() * ay]

    def loading_work(alpha: float) -> float:
        pts = [k for k in kinks if k < alpha]
        return quad(lambda a: float(law.loading_force(rstar, a)[0]), 0.0, alpha,
                    points=pts or None, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    # bracket alpha_max between Hertz's overlap (stiffest curve) and a generous upper bound
    alpha_max = brentq(lambda a: loading_work(a) - e_in, 1e-3 * ay, 0.5 * rstar, xtol=1e-18,
                       rtol=1e-15)
    b = law.branch(rstar, alpha_max)
    rebound = quad(lambda a: b.f_max * ((a - b.alpha_r) / (b.alpha_max - b.alpha_r)) ** b.n,
                   b.alpha_r, b.alpha_max, epsabs=0.0, epsrel=1e-13)[0]
    return math.sqrt(rebound / e_in)


def test_hertz_restitution_and_duration() -> None:
    """Hertz: e = 1 and Hertz's closed-form contact duration."""
    v = 1.0
    e, tc, dis = collide(model="hertz", v=v, dt=1e-9)
    mstar, rstar = masses(BRASS["R"], BRASS["R"])
    estar = BRASS["E"] / (2 * (1 - BRASS["nu"] ** 2))
    # alpha_m from 8/15 E* sqrt(R*) alpha_m^(5/2) = m* v^2 / 2; t_c = 2 alpha_m / v * I with
    # I = int_0^1 dx / sqrt(1 - x^(5/2)) = (2/5) B(2/5, 1/2)
    alpha_m = (15.0 * mstar * v * v / (16.0 * estar * math.sqrt(rstar))) ** 0.4
    integral = 0.4 * gamma(0.4) * gamma(0.5) / gamma(0.9)
    tc_exact = 2.0 * alpha_m / v * integral
    # velocity Verlet on a smooth conservative force: energy error O((dt/t_c)^2) ~ 1e-9
    assert e == pytest.approx(1.0, abs=1e-6)
    assert dis == 0.0
    # the contact time is counted in whole steps: resolution dt = 1 ns of ~37.6 us, i.e. 3e-5
    assert tc == pytest.approx(tc_exact, rel=1e-4)


@pytest.mark.parametrize("model", ["pag", "thornton"])
@pytest.mark.parametrize(
    ("v", "ratio", "pag_form"),
    [(1.0, 1.0, "printed"), (0.2, 1.0, "printed"), (5.0, 2.0, "printed"), (1.0, 1.0, "continuous")],
)
def test_plastic_restitution(model: str, v: float, ratio: float, pag_form: str) -> None:
    """pag/thornton: e from LAMMPS equals sqrt(rebound work / absorbed work) of the law."""
    r1 = BRASS["R"]
    r2 = ratio * r1
    e, _, dis = collide(model=model, v=v, R1=r1, R2=r2, dt=1e-9, pag_form=pag_form)
    mstar, rstar = masses(r1, r2)
    law = ContactLaw(model, BRASS["E"], BRASS["nu"], BRASS["sigma_y"], pag_form=pag_form)
    e_exact = expected_restitution(law, rstar, mstar, v)
    # the issue asks for 1e-4; the integration error of the 1 ns step over a >30 us contact and
    # the O(dt) effect of the printed law's small force jumps are both far below that
    assert e == pytest.approx(e_exact, abs=1e-4)
    # energy closure: what was lost is what the contact reports as dissipated
    e_in = 0.5 * mstar * v * v
    # (measured agreement ~1e-8: integration error; 1e-6 leaves room for other step sizes)
    assert dis == pytest.approx(e_in * (1.0 - e_exact**2), rel=1e-6)
    assert 0.0 < e < 1.0
