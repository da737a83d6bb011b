"""Beads that separate and collide again reload elastically up to alpha_max (paper, Eq. 19),
then continue plastically: three successive collisions of the same two beads."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from granwave.core.law import ContactLaw
from tests.conftest import BRASS, INPUTS

R = BRASS["R"]
MASS = 4.0 / 3.0 * math.pi * R**3 * BRASS["rho"]
MSTAR = 0.5 * MASS
RSTAR = 0.5 * R
DT = 1e-9


def state(lmp: Any) -> dict[str, float]:
    """Velocities, gap and dissipated energy of the two beads."""
    return {
        "v1": lmp.extract_variable("gw_v1"),
        "v2": lmp.extract_variable("gw_v2"),
        "gap": lmp.extract_variable("gw_gap"),
        "dissipated": lmp.extract_variable("gw_dis"),
    }


def collide_again(lmp: Any, speed: float) -> dict[str, float]:
    """Send the beads toward each other at relative speed ``speed`` and let them separate."""
    gap = state(lmp)["gap"]
    lmp.command("velocity all set 0.0 0.0 0.0")
    lmp.command(f"set atom 1 vx {speed}")
    # close the gap, then about 40 us of contact and some separation
    steps = round((gap / speed + 120e-6) / DT)
    lmp.command(f"run {steps}")
    return state(lmp)


def loading_work(law: ContactLaw, a: float, b: float) -> float:
    """Work of the loading curve from a to b by quadrature (kinks at yield and the switch)."""
    ay = law.alpha_y(RSTAR)
    pts = [k for k in (ay, law.area_switch() * ay) if a < k < b]
    return quad(lambda x: float(law.loading_force(RSTAR, x)[0]), a, b, points=pts or None,
                epsabs=0.0, epsrel=1e-13, limit=200)[0]


def branch_energy(law: ContactLaw, alpha_max: float) -> float:
    """Energy stored on the unloading branch of alpha_max, by quadrature."""
    b = law.branch(RSTAR, alpha_max)
    return quad(lambda x: b.f_max * ((x - b.alpha_r) / (b.alpha_max - b.alpha_r)) ** b.n,
                b.alpha_r, b.alpha_max, epsabs=0.0, epsrel=1e-13)[0]


@pytest.mark.parametrize("model", ["pag", "thornton"])
def test_recollision(lammps_factory: Callable[..., Any], model: str) -> None:
    """Elastic reload below alpha_max, plastic again above it, with the law's energetics."""
    v0 = 1.0
    lmp = lammps_factory(model=model, v=v0, dt=DT, t_end=100e-6, thermo_every=10**9)
    lmp.file(str(INPUTS / "two_bead.in"))
    lmp.command("variable gw_v1 equal vx[1]")
    lmp.command("variable gw_v2 equal vx[2]")
    lmp.command(f"variable gw_gap equal x[2]-x[1]-{2 * R}")
    lmp.command("variable gw_dis equal c_pair[1]")
    law = ContactLaw(model, BRASS["E"], BRASS["nu"], BRASS["sigma_y"])

    first = state(lmp)
    e_in = 0.5 * MSTAR * v0**2
    alpha1 = brentq(lambda a: loading_work(law, 0.0, a) - e_in, 1e-9, 0.1 * RSTAR, xtol=1e-20)
    assert first["gap"] > 0.0  # they separated
    # dissipation of the first impact is the law's (quadrature accuracy ~1e-12; integration
    # error of the 1 ns step measured ~1e-8)
    assert first["dissipated"] == pytest.approx(e_in - branch_energy(law, alpha1), rel=1e-6)

    # second impact, below what alpha_max can hold: purely elastic, nothing more dissipated
    u = 0.5 * (first["v2"] - first["v1"])
    assert 0.5 * MSTAR * u**2 < branch_energy(law, alpha1)
    second = collide_again(lmp, u)
    # elastic reload and unload along one branch: e = 1 up to the O(dt^2) Verlet error
    assert (second["v2"] - second["v1"]) / u == pytest.approx(1.0, abs=1e-6)
    assert second["dissipated"] == pytest.approx(first["dissipated"], rel=1e-12)

    # third impact, harder than the first: elastic reload to alpha1, then plastic loading
    w = 2.0 * v0
    e3 = 0.5 * MSTAR * w**2
    stored1 = branch_energy(law, alpha1)
    alpha2 = brentq(lambda a: stored1 + loading_work(law, alpha1, a) - e3, alpha1, 0.2 * RSTAR,
                    xtol=1e-20)
    rebound = branch_energy(law, alpha2)
    third = collide_again(lmp, w)
    restitution = (third["v2"] - third["v1"]) / w
    # same accuracy argument as the two-bead tests: 1e-4 asked, ~1e-8 measured
    assert restitution == pytest.approx(math.sqrt(rebound / e3), abs=1e-4)
    # the law's dissipation for a contact that remembers alpha1 (a state function of alpha2)
    assert third["dissipated"] == pytest.approx(loading_work(law, 0.0, alpha2) - rebound, rel=1e-6)
    # a contact that had forgotten alpha1 would add a fresh impact's dissipation instead
    alpha_fresh = brentq(lambda a: loading_work(law, 0.0, a) - e3, 1e-9, 0.2 * RSTAR, xtol=1e-20)
    forgetful = first["dissipated"] + loading_work(law, 0.0, alpha_fresh) - branch_energy(
        law, alpha_fresh
    )
    assert abs(third["dissipated"] - forgetful) > 1e-3 * third["dissipated"]
