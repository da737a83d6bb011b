"""The reference chain solution (granwave.chain.reference): conservation, memory, and LAMMPS."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from granwave.chain import run_scene
from granwave.chain.calibrate import final_peaks
from granwave.chain.reference import (
    ChainModel,
    crossing_time,
    solve_chain,
    solve_scene,
)
from granwave.chain.scene import ChainScene
from granwave.core.law import ContactLaw
from granwave.core.peaks import peak_force
from tests.conftest import BRASS

R = BRASS["R"]
MASS = 4.0 / 3.0 * math.pi * R**3 * BRASS["rho"]


def brass_law(model: str = "pag", pag_form: str = "printed") -> ContactLaw:
    return ContactLaw(model, E=BRASS["E"], nu=BRASS["nu"], sigma_y=BRASS["sigma_y"],
                      pag_form=pag_form)


def test_hertz_chain_conserves_energy() -> None:
    """A Hertz chain loses nothing: kinetic + elastic - work stays at the integrator's error."""
    scene = ChainScene(n_beads=20, model="hertz", P=2e3, T=10e-6, t_end=100e-6)
    ref = solve_scene(scene, rtol=1e-12)
    assert ref.work[-1] > 0.0
    assert np.all(ref.dissipated() == 0.0)
    # measured 2e-11 at rtol 1e-12 (the Hertz energy 2/5 F alpha is exact, so this is the
    # integrator's global error); 1e-9 is the bound the issue asks for
    assert ref.energy_closure() < 1e-9


@pytest.mark.parametrize("pag_form", ["printed", "continuous"])
@pytest.mark.parametrize("speed", [1.0, 10.0])
def test_two_bead_restitution_matches_quadrature(pag_form: str, speed: float) -> None:
    """Head-on collision of two free beads: e = sqrt(rebound work / absorbed work).

    The contact loads until its loading work equals the kinetic energy of the relative motion,
    1/2 (m/2) v^2 (found by quadrature of the law), and gives back the energy of its unloading
    branch from there.
    """
    law = brass_law(pag_form=pag_form)
    rstar = R / 2
    model = ChainModel(masses=np.array([MASS, MASS]), rstar=np.array([rstar]), law=law,
                       v0=np.array([speed, 0.0]))
    ref = solve_chain(model, 60e-6, rtol=1e-12)
    absorbed = 0.25 * MASS * speed**2
    alpha_max = brentq(lambda a: law.loading_work(rstar, 0.0, a) - absorbed, 0.0, R,
                       xtol=1e-18, rtol=1e-15)
    _, rebound = law.force(rstar, alpha_max, alpha_max)
    e_quadrature = math.sqrt(rebound[0] / absorbed)
    # the beads have separated by t_end: the overlap is below the residual one
    assert ref.alpha[-1, 0] < law.branch(rstar, alpha_max).alpha_r
    e = (ref.v[-1, 1] - ref.v[-1, 0]) / speed
    assert 0.4 < e < 0.75              # plastic: well below 1
    # measured agreement 2e-11 (alpha_max 1e-11) at rtol 1e-12; the loading work is a
    # closed form, good to 1e-15
    assert e == pytest.approx(e_quadrature, rel=1e-9)
    assert ref.alpha_max[-1, 0] == pytest.approx(alpha_max, rel=1e-9)
    # exactly one turning point, recorded as a step: alpha_max is the largest overlap seen
    assert ref.events == 1
    assert ref.alpha_max[-1, 0] == ref.alpha[:, 0].max()


def test_unequal_contacts_scale_exactly() -> None:
    """The R* = 1 scaling of the law for unequal contacts equals direct per-contact calls."""
    law = brass_law()
    rstar = R / 2 * 0.9 ** np.arange(6)
    model = ChainModel(masses=np.full(7, MASS), rstar=rstar, law=law)
    ay = np.array([law.alpha_y(r) for r in rstar])
    alpha = ay * np.array([0.5, 3.0, 150.0, 190.0, 260.0, 40.0])
    alpha_max = alpha * np.array([1.0, 1.2, 1.0, 1.1, 1.0, 2.0])
    f, u = model.force(alpha, alpha_max)
    for k, r in enumerate(rstar):
        fk, uk = law.force(float(r), alpha[k], alpha_max[k])
        # same formulas up to the rounding of alpha / R* and of the powers: ~1e-15 relative
        assert f[k] == pytest.approx(fk[0], rel=1e-13)
        assert u[k] == pytest.approx(uk[0], rel=1e-13)
    d = model.dissipation(alpha_max)
    for k, r in enumerate(rstar):
        assert d[k] == pytest.approx(law.dissipation(float(r), alpha_max[k])[0], rel=1e-12,
                                     abs=1e-12 * abs(d).max())


def test_peak_force_below_the_printed_switch() -> None:
    """The printed law drops by 1.6 % at a0: a contact just past it peaked just below it."""
    law = brass_law()
    rstar = R / 2
    switch = law.area_switch() * law.alpha_y(rstar)
    below = float(law.loading_force(rstar, switch * (1 - 1e-12))[0])
    assert peak_force(law, rstar, switch * 1.001) == pytest.approx(below, rel=1e-9)
    far = 3.0 * switch
    assert peak_force(law, rstar, far) == float(law.loading_force(rstar, far)[0])
    assert peak_force(law, rstar, 0.0) == 0.0


def test_tolerance_convergence() -> None:
    """Halving the tolerances changes the peaks and arrivals by far less than LAMMPS' errors."""
    scene = ChainScene(n_beads=30, P=20e3, T=10e-6, t_end=200e-6)
    a = solve_scene(scene, rtol=2e-12)
    b = solve_scene(scene, rtol=1e-12)
    k = slice(0, 10)
    # measured < 6e-9 here (docs/accuracy.md, "The chain reference": a few 1e-8 on the
    # 100-bead chains from 2e-13 to 1e-13);
    # LAMMPS' smallest peak errors in the study are ~1e-7 (1-2 ns)
    assert np.max(np.abs(a.peak_forces()[k] / b.peak_forces()[k] - 1)) < 3e-8
    # measured 0.06 ps; LAMMPS' arrival errors at 2 ns are ~5 ps
    assert np.max(np.abs(a.arrival_times()[k] - b.arrival_times()[k])) < 1e-12


def test_crossing_time_cubic() -> None:
    """Cubic interpolation finds the crossing of a smooth sampled curve almost exactly."""
    t = np.linspace(0.0, 10.0, 41)
    y = t**3
    # exact for a cubic (up to the root solver's rounding)
    assert crossing_time(t, y, 2.0**3) == pytest.approx(2.0, rel=1e-12)
    assert math.isnan(crossing_time(t, y, 2000.0))


@pytest.mark.parametrize("pag_form", ["printed", "continuous"])
def test_agrees_with_lammps_at_small_dt(tmp_path: Path, pag_form: str) -> None:
    """LAMMPS at dt = 2 ns reproduces the reference's peaks, arrivals and force histories."""
    scene = ChainScene(n_beads=30, P=20e3, T=10e-6, t_end=200e-6, dt=2e-9, sample_every=50,
                       thermo_every=500, pag_form=pag_form)
    ref = solve_scene(scene, rtol=1e-12)
    res = run_scene(scene, tmp_path)
    peaks = final_peaks(scene, tmp_path).force
    # contacts 1-10 have peaked well before t_end (contact 10 at ~170 us of 200)
    k = slice(0, 10)
    err = np.abs(peaks[k] / ref.peak_forces()[k] - 1)
    # measured 1.3e-7 (printed) and 1.1e-7 (continuous): velocity Verlet's O(dt^2) error, plus
    # the printed law's O(dt) error at its force jumps
    assert err.max() < 1e-6
    arrival = np.array([crossing_time(res.times, res.forces[:, j], 0.01 * peaks[j])
                        for j in range(12)])
    # measured 0.8-0.9 ps of arrivals at 3-130 us (cubic interpolation of 100 ns samples)
    assert np.max(np.abs(arrival - ref.arrival_times()[:12])) < 10e-12
    history = ref.forces_at(res.times)
    # measured 3e-7 (printed) and 1.1e-7 of the largest force, over all 30 contacts
    assert np.max(np.abs(history - res.forces)) < 2e-6 * ref.peak_forces().max()
    # the reference closes its energy balance far better than LAMMPS (measured 1e-10 and 7e-10,
    # against 1e-7 and 2.5e-8)
    assert ref.energy_closure(every=5) < 1e-8
    assert res.energy_closure() < 1e-6
