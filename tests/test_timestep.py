"""The automatic time step (granwave.core.timestep) on chains the study did not derive it from."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from granwave.chain import run_scene
from granwave.chain.reference import alpha_max_from_dump, peak_force, solve_scene
from granwave.chain.scene import ChainScene
from granwave.core.law import ContactLaw
from granwave.core.material import Material
from granwave.core.timestep import (
    contact_stiffness,
    contact_time,
    expected_peak_force,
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
    # pulse-limited: dt = sqrt(e/A) T
    assert suggest_timestep(short.impact_load(), 1e-3) / suggest_timestep(
        short.impact_load(), 1e-5) == pytest.approx(10.0)
    # contact-limited, continuous law: sqrt
    assert suggest_timestep(cont.impact_load(), 1e-3) / suggest_timestep(
        cont.impact_load(), 1e-5) == pytest.approx(10.0)
    # printed law at small targets: the O(dt) jump term, linear
    assert suggest_timestep(long.impact_load(), 1e-4) / suggest_timestep(
        long.impact_load(), 1e-5) == pytest.approx(10.0)
    # never more than a quarter pulse or half the contact time
    assert suggest_timestep(long.impact_load(), 0.9) <= min(
        long.T / 4, contact_time(long.impact_load()) / 2)
    with pytest.raises(ValueError):
        suggest_timestep(long.impact_load(), 0.0)


def peak_errors(scene: ChainScene, workdir: Path) -> tuple[float, np.ndarray]:
    """Largest relative peak-force error of LAMMPS at ``scene.dt`` against the reference,
    over the contacts that peaked before 0.8 t_end (final peaks), and those contacts."""
    ref = solve_scene(scene, rtol=1e-12)
    res = run_scene(scene, workdir)
    assert res.energy_closure() < 1e-2
    am = alpha_max_from_dump(workdir / "contacts.dump", scene.n_beads - 1)
    model = ref.model
    lmp = np.array([peak_force(model.law, float(model.rstar[k]), float(am[k]))
                    for k in range(am.size)])
    peaked_at = ref.t[np.argmax(ref.alpha, axis=0)]
    final = np.nonzero(ref.reached() & (peaked_at < 0.8 * scene.t_end))[0]
    assert final.size >= 8
    err = np.abs(lmp[final] / ref.peak_forces()[final] - 1.0)
    return float(err.max()), final


# chains the rule was not fitted on: another amplitude, duration and yield strength; an
# alternating chain (unequal masses and R*); a tapered chain (R* varying contact to contact);
# a 1 us pulse between the study's two; the continuous law
HELD_OUT = {
    "50kN-5us-sigma400": ChainScene(n_beads=40, P=50e3, T=5e-6, t_end=300e-6,
                                    material=Material(sigma_y=400e6)),
    "alternating-0.75": ChainScene(n_beads=40, profile="alternating",
                                   radius2=0.75 * BRASS["R"], P=10e3, T=20e-6, t_end=400e-6),
    "tapered-0.98": ChainScene(n_beads=40, profile="tapered", taper=0.98, P=20e3, T=10e-6,
                               t_end=300e-6),
    "100kN-1us-continuous": ChainScene(n_beads=40, P=100e3, T=1e-6, t_end=300e-6,
                                       pag_form="continuous"),
}


@pytest.mark.slow
# at 1e-2 the rule leaves ~19 steps per pulse, which the scene warns about (< 20 steps)
@pytest.mark.filterwarnings("ignore:the time step dt")
@pytest.mark.parametrize("target", [1e-2, 1e-3])
@pytest.mark.parametrize("name", sorted(HELD_OUT))
def test_rule_meets_its_target_on_held_out_chains(name: str, target: float,
                                                  tmp_path: Path) -> None:
    """LAMMPS at the rule's step for a target is within the target of the reference's peaks.

    Measured (docs/accuracy.md), error / target at 1e-2 and 1e-3: 50 kN / 5 us / 400 MPa 0.17,
    0.24; alternating 0.08, 0.48; tapered 0.04, 0.06; 100 kN / 1 us continuous 0.21, 0.27.
    The target itself is the bound: the rule's constants bound the study's errors, and a wrong
    constant, a wrong contact time or a missed error source would put these chains above it.
    (At 1e-4 the alternating chain reaches 1.13e-4, the printed law's O(dt) term; see the docs.)
    """
    base = HELD_OUT[name]
    dt = suggest_timestep(base.impact_load(), target)
    scene = base.with_(dt=dt, sample_every=max(1, round(2e-6 / dt)),
                       thermo_every=max(1, round(1e-6 / dt)))
    err, _ = peak_errors(scene, tmp_path)
    assert err <= target, f"{name}: dt = {dt * 1e9:.1f} ns gives a peak error of {err:.2e}"
