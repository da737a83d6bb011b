"""The automatic time step (granwave.core.timestep) on chains the study did not derive it from."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from granwave.chain import run_scene
from granwave.chain.calibrate import final_peaks
from granwave.chain.reference import solve_scene
from granwave.chain.scene import ChainScene
from granwave.core import timestep
from granwave.core.contacts import ContactIndex
from granwave.core.law import ContactLaw
from granwave.core.material import Material
from granwave.core.peaks import compared, history_alpha_max
from granwave.core.timestep import (
    STEP_DIGITS,
    contact_stiffness,
    contact_time,
    expected_error,
    expected_peak_force,
    floor_significant,
    suggest_timestep,
)
from tests.conftest import BRASS

RSTAR = BRASS["R"] / 2


def brass_law(model: str = "pag") -> ContactLaw:
    return ContactLaw(model, E=BRASS["E"], nu=BRASS["nu"], sigma_y=BRASS["sigma_y"])


def test_hertz_stiffness_is_three_halves_force_over_overlap() -> None:
    """For Hertz, dF/dalpha = 3/2 F / alpha (loading and unloading coincide)."""
    law = brass_law("hertz")
    force = 1234.0
    k = contact_stiffness(law, RSTAR, force)
    alpha = (force / (4.0 / 3.0 * law.estar * math.sqrt(RSTAR))) ** (2.0 / 3.0)
    # the slope is the larger one-sided difference of step h = 1e-6 alpha (one-sided so that
    # kinks of the law are seen): error h F''/(2 F') = h/(4 alpha) = 2.5e-7 relative
    assert k == pytest.approx(1.5 * force / alpha, rel=1e-6)


def test_yielded_contact_unloads_steeper_than_it_loads() -> None:
    """At 7 kN a PAG contact's unloading branch is ~9x steeper than its loading curve."""
    law = brass_law()
    k = contact_stiffness(law, RSTAR, 7e3)
    b = law.branch(RSTAR, 1.0)        # any branch, only to read the law's unloading form
    assert b.n > 1
    # loading slope of the linear plastic regime: sigma_y pi R* alpha_y c1 c4 / alpha_y
    loading = BRASS["sigma_y"] * math.pi * RSTAR * 2.48 * 2.37
    assert 5 * loading < k < 20 * loading


def test_expected_peak_force_of_the_paper_pulses() -> None:
    """The two-bead estimate is within 2 % of contact 1's peak in the chain (reference)."""
    for p, t, measured in ((20e3, 10e-6, 6964.79), (500e3, 0.2e-6, 3443.75)):
        scene = ChainScene(P=p, T=t)
        # measured: 7010 N vs 6964.8 N (0.65 %) and 3408 N vs 3443.8 N (1.0 %)
        assert expected_peak_force(scene.impact_load()) == pytest.approx(measured, rel=0.02)
    # a slow, weak push: the estimate is capped at P
    assert expected_peak_force(ChainScene(P=100.0, T=1e-3).impact_load()) == 100.0


def test_rule_shape() -> None:
    """dt shrinks with the target as sqrt (or linearly for the printed law's jump term)."""
    long = ChainScene(P=20e3, T=10e-6)
    cont = long.with_(pag_form="continuous")
    short = ChainScene(P=500e3, T=0.2e-6)
    # contact-limited (no pulse term since exact impulses): sqrt
    for scene in (short, cont):
        assert suggest_timestep(scene.impact_load(), 1e-3) / suggest_timestep(
            scene.impact_load(), 1e-5) == pytest.approx(10.0)
    # printed law past the area switch, at small targets: the O(dt) jump term, linear
    assert long.impact_load().crosses_jump
    assert suggest_timestep(long.impact_load(), 1e-5) / suggest_timestep(
        long.impact_load(), 1e-6) == pytest.approx(10.0)
    # never more than half the contact time
    assert suggest_timestep(long.impact_load(), 0.9) <= contact_time(long.impact_load()) / 2
    with pytest.raises(ValueError):
        suggest_timestep(long.impact_load(), 0.0)


def test_refit_constants() -> None:
    """The constants refitted with exact impulses and the contacts-read factor
    (docs/accuracy.md, "The rule"), against the first refit without it."""
    assert (timestep.A, timestep.B, timestep.C, timestep.Q) == (0.0, 3.3, 0.025, 1.0)
    short = ChainScene(P=500e3, T=0.2e-6).impact_load()
    long = ChainScene(P=20e3, T=10e-6).impact_load()
    # the paper's short pulse no longer limits the step: beyond T/2 (3.3 ns before the refit)
    assert suggest_timestep(short, 1e-3) > short.T / 2
    assert suggest_timestep(short, 1e-3, (3.7, 1.0, 0.01)) < short.T / 50
    # read over N_REF contacts the refit is 1.2x finer than the first refit (B 2.3 -> 3.3,
    # sqrt(3.3 / 2.3) = 1.198); read over fewer it is coarser
    at_ref = dataclasses.replace(short, contacts=timestep.N_REF)
    first = suggest_timestep(dataclasses.replace(short, contacts=None), 1e-3, (0.0, 2.3, 0.023))
    assert first / suggest_timestep(at_ref, 1e-3) == pytest.approx(math.sqrt(3.3 / 2.3))
    assert short.contacts is not None and short.contacts < timestep.N_REF
    assert suggest_timestep(short, 1e-3) > first
    # the short pulse's first contact stays below the area switch: no jump term
    assert not short.crosses_jump
    assert long.crosses_jump
    assert not ChainScene(P=20e3, T=10e-6, pag_form="continuous").impact_load().crosses_jump


def test_step_is_floored_to_its_digits() -> None:
    """floor_significant: a decimal of that many digits, at or below x, the same for every x
    up to the next such decimal (so the rule's step ignores bits below its 9 digits)."""
    assert floor_significant(2.3431097681347513e-08, 9) == 2.34310976e-08
    assert floor_significant(2.3431097681347507e-08, 9) == 2.34310976e-08
    assert floor_significant(9.99999999999e-9, 3) == 9.99e-9
    assert floor_significant(1.0, 9) == 1.0
    x = 3.4767553454884185e-08
    for k in range(-3, 4):    # ulp neighbours
        y = x
        for _ in range(abs(k)):
            y = math.nextafter(y, math.copysign(math.inf, k))
        assert floor_significant(y, 9) == 3.47675534e-08
    rng = np.random.default_rng(7)
    for v in 10.0 ** rng.uniform(-12, -6, 200):
        f = floor_significant(float(v), STEP_DIGITS)
        assert f <= v * (1 + 1e-16) and v - f < 10.0 ** (math.floor(math.log10(v)) - 8)
        assert float(f"{f:.9g}") == f
    for bad in (0.0, -1e-9, math.inf, math.nan):
        with pytest.raises(ValueError, match="positive and finite"):
            floor_significant(bad, 9)
    with pytest.raises(ValueError, match="digits must be"):
        floor_significant(1e-9, 0)


def test_expected_error_is_the_rules_bound() -> None:
    """expected_error is the model the rule keeps each term of at or below the target."""
    for scene in (ChainScene(P=500e3, T=0.2e-6), ChainScene(P=20e3, T=10e-6)):
        load = scene.impact_load()
        dt = suggest_timestep(load, 1e-3)
        # one term at the target, the other (if any) below it; the step's floor to
        # STEP_DIGITS digits lowers dt by < 1e-8 relative, so the error by < 2e-8
        assert 1e-3 * (1 - 3e-8) <= expected_error(load, dt) <= 2e-3
        assert expected_error(load, 2 * dt) > expected_error(load, dt)
    with pytest.raises(ValueError):
        expected_error(load, 0.0)


def peak_errors(scene: ChainScene, workdir: Path) -> tuple[float, np.ndarray]:
    """Largest relative peak-force error of LAMMPS at ``scene.dt`` against the reference,
    over the contacts the reference compares (yielded, with a final peak:
    :mod:`granwave.core.peaks`), and those contacts."""
    ref = solve_scene(scene, rtol=1e-11)
    res = run_scene(scene, workdir)
    # the energy balance closes at the rule's step too (fix halfsine's exact per-kick tally)
    assert res.energy_closure() < 1e-3
    lmp = final_peaks(scene, workdir).force
    last, settled = history_alpha_max(ref.t, ref.alpha_max, scene.t_end)
    reference = compared(ref.model.law, ContactIndex.chain(scene.n_beads).pairs,
                         ref.model.rstar, last, settled)
    peaks, final = reference.force, np.flatnonzero(reference.final)
    assert final.size >= 8
    err = np.abs(lmp[final] / peaks[final] - 1.0)
    return float(err.max()), final


STEEL = Material(E=200e9, nu=0.30, sigma_y=1e9, rho=7800.0)
ALUMINIUM = Material(E=70e9, nu=0.33, sigma_y=300e6, rho=2700.0)
# chains the rule was not fitted on (benchmarks/timestep_study.py HELD_OUT, docs/accuracy.md):
# the paper's two 100-bead chains (the fit used 60 beads), steel-like and aluminium-like beads
# of other radii, short and long pulses, an alternating and a tapered chain, the continuous law;
# with error / target at 1e-3 as measured by the study (docs/figures/timestep_study.md)
HELD_OUT = {
    "brass-500kN-0.2us-100": (ChainScene(n_beads=100, P=500e3, T=0.2e-6, t_end=1e-3), 0.52),
    "brass-20kN-10us-100": (ChainScene(n_beads=100, P=20e3, T=10e-6, t_end=1e-3), 0.15),
    "steel-5mm-2kN-5us": (ChainScene(n_beads=40, radius=5e-3, material=STEEL, P=2e3, T=5e-6,
                                     t_end=400e-6), 0.065),
    "steel-3mm-50kN-0.5us": (ChainScene(n_beads=40, radius=3e-3, material=STEEL, P=50e3,
                                        T=0.5e-6, t_end=300e-6), 0.10),
    "aluminium-6mm-5kN-30us": (ChainScene(n_beads=40, radius=6e-3, material=ALUMINIUM, P=5e3,
                                          T=30e-6, t_end=800e-6), 0.18),
    "alternating-0.75-10kN-20us": (ChainScene(n_beads=40, profile="alternating",
                                              radius2=0.75 * BRASS["R"], P=10e3, T=20e-6,
                                              t_end=400e-6), 0.17),
    "tapered-0.98-100kN-0.3us": (ChainScene(n_beads=40, profile="tapered", taper=0.98, P=100e3,
                                            T=0.3e-6, t_end=300e-6), 0.023),
    "steel-8mm-300N-50us-continuous": (ChainScene(n_beads=40, radius=8e-3, material=STEEL,
                                                  P=300.0, T=50e-6, t_end=1.5e-3,
                                                  pag_form="continuous"), 0.038),
}


@pytest.mark.slow
# the rule's step for short pulses is beyond T/20, which the scene and fix halfsine warn about
@pytest.mark.filterwarnings("ignore::granwave.core.alerts.CoarsePulseWarning")
@pytest.mark.filterwarnings("ignore::granwave.core.alerts.PulseStepsWarning")
@pytest.mark.parametrize("name", sorted(HELD_OUT))
def test_rule_meets_its_target_on_held_out_chains(name: str, tmp_path: Path) -> None:
    """LAMMPS at the rule's step for 1e-3 is within 1e-3 of the reference's peaks, and not
    grossly finer than needed.

    The target itself is the upper bound: a wrong constant, a wrong contact time or a missed
    error source would put these chains above it. The lower bound, a tenth of the measured
    error / target, catches a rule turning over-cautious again (before the refit the paper's
    short pulse got 3.3 ns and an error near 1e-6). Every chain is below the target, at
    0.02-0.52x of it; the rule is a bound, 2.2-7.7x finer than the largest step meeting it
    (docs/accuracy.md), so the issue's band is left to the calibrated step (test_calibrate).
    """
    base, measured = HELD_OUT[name]
    target = 1e-3
    dt = suggest_timestep(base.impact_load(), target)
    scene = base.with_(dt=dt, sample_every=max(1, round(2e-6 / dt)),
                       thermo_every=max(1, round(base.t_end / dt / 50)))
    err, _ = peak_errors(scene, tmp_path)
    assert err <= target, f"{name}: dt = {dt * 1e9:.1f} ns gives a peak error of {err:.2e}"
    assert err >= 0.1 * measured * target, f"{name}: {err:.2e} at {dt * 1e9:.1f} ns"


@pytest.mark.filterwarnings("ignore::granwave.core.alerts.CoarsePulseWarning")
@pytest.mark.filterwarnings("ignore::granwave.core.alerts.PulseStepsWarning")
def test_energy_closes_with_the_pulse_inside_one_step(tmp_path: Path) -> None:
    """fix halfsine tallies each half kick's work exactly (f dt/2 times the mean velocity
    across it): with the paper's 0.2 us pulse within 1.8 and 0.35 steps the balance closes as
    it does at 5 ns up to Verlet's contact error (measured 7.7e-6 at 112 ns, 1.5e-4 at 580 ns;
    the trapezoidal tally on full-step f v it replaced was off by 3.4e-2 at 112 ns), and the
    work is the kinetic energy I^2 / 2 m1 of a free bead to the contact's push-back (1e-5)."""
    for dt, closure in ((112e-9, 3e-5), (580e-9, 5e-4)):
        scene = ChainScene(n_beads=40, P=500e3, T=0.2e-6, t_end=100e-6, dt=dt, thermo_every=10)
        result = run_scene(scene, tmp_path / f"{dt:g}", window_contacts=0)
        assert result.energy_closure() < closure
        impulse = 2 * scene.P * scene.T / math.pi
        free = impulse**2 / (2 * float(scene.material.bead_mass(scene.radius)))
        assert result.thermo["v_work"][-1] == pytest.approx(free, rel=1e-5)


def test_striker_peak_force_is_hertz_impact() -> None:
    """A Hertz striker's expected peak force is Hertz's closed-form impact force, from the
    energy ``m* v^2 / 2`` of the relative motion (independent of the rule's quadrature)."""
    law = brass_law("hertz")
    mat = Material()
    r = BRASS["R"]
    for v in (0.1, 1.0, 10.0):
        load = timestep.ImpactLoad(law, mat, np.array([[r, r]]), 0.0, 0.0, speed=v)
        mstar = float(mat.bead_mass(r)) / 2.0
        k = 4.0 / 3.0 * law.estar * math.sqrt(RSTAR)
        alpha = (5.0 * mstar * v**2 / (4.0 * k)) ** 0.4          # k alpha^(5/2) 2/5 = m* v^2/2
        # brentq's xtol 1e-14 of the bracket: the force is exact to ~1e-12
        assert expected_peak_force(load) == pytest.approx(k * alpha**1.5, rel=1e-9)
    # no pulse: no pulse terms, no work-tally warning, and the step is set by t_c alone
    load = timestep.ImpactLoad(law, mat, np.array([[r, r]]), 0.0, 0.0, speed=1.0)
    assert suggest_timestep(load, 1e-3) == pytest.approx(
        math.sqrt(1e-3 / timestep.B) * contact_time(load))
    for bad in ({"speed": 0.0, "P": 0.0, "T": 0.0}, {"speed": 1.0, "P": 1.0, "T": 0.0},
                {"speed": None, "P": 0.0, "T": 1e-6}):
        with pytest.raises(ValueError, match="load needs"):
            timestep.ImpactLoad(law, mat, np.array([[r, r]]), bad["P"], bad["T"],
                                speed=bad["speed"])


def test_error_scale_is_the_contacts_read_factor() -> None:
    """(n / N_REF)^Q, 1 at the study's N_REF and for None; the rule's step follows it."""
    assert timestep.error_scale(None) == 1.0
    assert timestep.error_scale(timestep.N_REF) == pytest.approx(1.0)
    assert timestep.error_scale(4 * timestep.N_REF) == pytest.approx(4.0**timestep.Q)
    with pytest.raises(ValueError, match="contacts must be >= 1, got 0.5"):
        timestep.error_scale(0.5)
    load = dataclasses.replace(ChainScene(P=500e3, T=0.2e-6).impact_load(), contacts=None)
    far = dataclasses.replace(load, contacts=4 * timestep.N_REF)
    # the short pulse's step is set by the B term: dt ~ (B g)^(-1/2)
    assert suggest_timestep(load, 1e-3) / suggest_timestep(far, 1e-3) == pytest.approx(
        4.0 ** (timestep.Q / 2))
    assert expected_error(far, 1e-7) == pytest.approx(4.0**timestep.Q * expected_error(load, 1e-7))


def test_contacts_reached_bounds_the_front() -> None:
    """The rule's estimate of the contacts the front crosses by t_end is at least what the
    reference solution's front reaches (1 % of a contact's peak), on a fast short pulse and a
    slow long one, and is capped by the chain."""
    for scene in (ChainScene(n_beads=80, P=500e3, T=0.2e-6, t_end=150e-6),
                  ChainScene(n_beads=80, P=2e3, T=100e-6, t_end=300e-6)):
        ref = solve_scene(scene, rtol=1e-9)
        reached = int(np.count_nonzero(ref.reached()))
        estimate = scene.impact_load().contacts
        assert estimate is not None
        assert reached <= estimate < 79, (reached, estimate)
        # an over-estimate, but not a wild one (front speeds 1.4-4 t_c per contact)
        assert estimate < 4 * reached
    assert ChainScene(n_beads=20, P=20e3, T=10e-6, t_end=1e-2).impact_load().contacts == 19
