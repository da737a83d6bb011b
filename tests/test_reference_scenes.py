"""The reference solver on experiment scenes (issue 13, "What must be shown" items 2 and 3):
beads of their own radii, masses and materials, a striker and a wall
(:meth:`granwave.chain.reference.ChainModel.from_beads`), against closed forms, conservation
and LAMMPS."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import beta

from granwave.chain import run_scene
from granwave.chain.reference import (
    WALL_ID,
    ChainModel,
    ReferenceResult,
    Striker,
    Wall,
    solve_chain,
    solve_scene,
)
from granwave.chain.scene import ChainScene
from granwave.core.contacts import ContactIndex
from granwave.core.law import ContactLaw
from granwave.core.material import Material, material, reduced
from granwave.core.peaks import final_alpha_max, peak_force
from tests.chain_helpers import relative_difference
from tests.conftest import BRASS, INPUTS

R = BRASS["R"]
STEEL = "chrome_steel_52100"


def estar_of(a: Material, b: Material | None) -> float:
    """E* from the Hertz formula, written out here (b None: a rigid wall, no compliance)."""
    wall = 0.0 if b is None else (1.0 - b.nu**2) / b.E
    return 1.0 / ((1.0 - a.nu**2) / a.E + wall)


def launched(model: ChainModel, v: float) -> ChainModel:
    """The model with bead 1 moving at v toward the chain (or the wall), the rest at rest."""
    v0 = np.zeros(model.n_beads)
    v0[0] = v
    return dataclasses.replace(model, v0=v0)


def end_of_contact(ref: ReferenceResult, k: int) -> float:
    """The time contact k's overlap last falls back through zero (on the solver's quintic
    Hermite interpolant)."""
    a = ref.alpha[:, k]
    j = int(np.nonzero((a[:-1] > 0) & (a[1:] <= 0))[0][-1])
    return float(brentq(lambda t: ref.alpha_at(k, t), ref.t[j], ref.t[j + 1],
                        xtol=1e-18, rtol=4 * np.finfo(float).eps))


# Hertz's impact of a sphere: t_c = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^(5/2))
#                                = (4/5) B(2/5, 1/2) delta_max / v
HERTZ_TIME = 0.8 * float(beta(0.4, 0.5))


@pytest.mark.parametrize("v", [0.1, 1.0, 10.0])
def test_sphere_on_rigid_hertz_wall(v: float) -> None:
    """A brass bead at v on a rigid wall it just touches (Hertz, R* = R, m* = m,
    E* = E / (1 - nu^2)): largest overlap (15 m v^2 / (16 E* sqrt R))^(2/5), contact time
    2.9432 delta_max / v, restitution 1, the wall's impulse 2 m v and its peak force
    4/3 E* sqrt(R) delta_max^(3/2).

    Measured at rtol 1e-12: overlap 4e-12, contact time 1.5e-12, peak force 6e-12, restitution
    and impulse 2e-10, energy 4e-10 (the integrator's error); 1e-8 bounds them (the issue asks
    1e-4)."""
    brass = material("brass")
    model = launched(ChainModel.from_beads([R], brass, "hertz", wall=Wall(), gap=0.0), v)
    m = float(model.masses[0])
    assert model.n_contacts == 1 and model.rstar[0] == R
    estar = estar_of(brass, None)
    assert model.contact_law(0).estar == pytest.approx(estar, rel=1e-15)
    delta = (15.0 * m * v**2 / (16.0 * estar * math.sqrt(R))) ** 0.4
    t_c = HERTZ_TIME * delta / v
    ref = solve_chain(model, 1.5 * t_c, rtol=1e-12)
    assert ref.alpha_max[-1, 0] == pytest.approx(delta, rel=1e-8)
    assert end_of_contact(ref, 0) == pytest.approx(t_c, rel=1e-8)
    # the 2.9432 is the constant 2.94328 cut to 5 digits (2.6e-5 below it)
    assert end_of_contact(ref, 0) == pytest.approx(2.9432 * delta / v, rel=1e-4)
    assert -ref.v[-1, 0] / v == pytest.approx(1.0, rel=1e-8)
    assert ref.wall_impulse() == pytest.approx(2.0 * m * v, rel=1e-8)
    assert ref.wall_peak_force() == pytest.approx(4.0 / 3.0 * estar * math.sqrt(R) * delta**1.5,
                                                  rel=1e-8)
    assert ref.wall_dissipated() == 0.0
    assert ref.energy_closure() < 1e-8


def test_wall_gap_delays_the_contact() -> None:
    """Two brass beads apart by the chain's gap and a wall 1 um behind the second: bead 2,
    launched at 0.5 m/s toward the wall, touches it after gap / v and leaves it t_c later (the
    Hertz closed form); the wall's own gap is its contact's rest state, and bead 1 stays at
    rest until bead 2 comes back. Measured 2e-12 (end of contact), 8e-12 (overlap); 1e-8 as
    above."""
    brass = material("brass")
    v, gap = 0.5, 1e-6
    model = ChainModel.from_beads([R, R], brass, "hertz", wall=Wall(gap=gap))
    assert isinstance(model.gap, np.ndarray) and model.gap[-1] == gap
    assert model.gap[0] == pytest.approx(2e-10 * R, rel=1e-12)     # inputs/chain.in's gap_rel
    model = dataclasses.replace(model, v0=np.array([0.0, v]))
    m = float(model.masses[1])
    delta = (15.0 * m * v**2 / (16.0 * estar_of(brass, None) * math.sqrt(R))) ** 0.4
    t_c = HERTZ_TIME * delta / v
    ref = solve_chain(model, gap / v + 1.5 * t_c, rtol=1e-12)
    assert ref.alpha[0, -1] == -gap
    assert end_of_contact(ref, 1) == pytest.approx(gap / v + t_c, rel=1e-8)
    assert ref.alpha_max[-1, -1] == pytest.approx(delta, rel=1e-8)
    # bead 1 stays at rest until bead 2, back from the wall, closes the gaps again
    back = ref.t <= end_of_contact(ref, 1) + gap / v
    assert np.all(ref.v[back, 0] == 0.0) and ref.v[-1, 0] < 0.0


@pytest.mark.parametrize("v", [0.3, 3.0])
def test_pag_bead_on_rigid_wall_restitution(v: float) -> None:
    """A brass bead at v on a rigid pag wall: the wall's contact loads until its loading work
    is the bead's kinetic energy 1/2 m v^2 (m* = m), and gives back its unloading branch's
    elastic energy: e = sqrt(rebound / absorbed), found by quadrature of the law with the
    wall's R* = R and E* = E / (1 - nu^2). Measured 1.5e-10 (restitution), 5e-12 (overlap),
    1.3e-11 (dissipation) at rtol 1e-12; 1e-9 as in tests/test_reference.py's two-bead test.
    The impulse is m (v - v_after) to rounding (4e-16; 1e-12)."""
    brass = material("brass")
    model = launched(ChainModel.from_beads([R], brass, "pag", wall=Wall(), gap=0.0), v)
    law = model.contact_law(-1)
    assert law.sigma_y == brass.sigma_y and law.estar == pytest.approx(estar_of(brass, None),
                                                                       rel=1e-15)
    m = float(model.masses[0])
    absorbed = 0.5 * m * v**2
    alpha_max = brentq(lambda a: law.loading_work(R, 0.0, a) - absorbed, 0.0, R,
                       xtol=1e-18, rtol=1e-15)
    _, rebound = law.force(R, alpha_max, alpha_max)
    ref = solve_chain(model, 200e-6, rtol=1e-12)
    assert ref.alpha[-1, 0] < law.branch(R, alpha_max).alpha_r     # it has left the wall
    assert -ref.v[-1, 0] / v == pytest.approx(math.sqrt(rebound[0] / absorbed), rel=1e-9)
    assert ref.alpha_max[-1, 0] == pytest.approx(alpha_max, rel=1e-9)
    assert ref.wall_dissipated() == pytest.approx(absorbed - rebound[0], rel=1e-9)
    assert ref.wall_impulse() == pytest.approx(m * (v - ref.v[-1, 0]), rel=1e-12)


def test_unlike_striker_on_one_bead_hertz() -> None:
    """A 3 mm steel striker at 1 m/s on one brass bead (Hertz, the beads just touching): the
    largest overlap is (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) with m*, R* of the pair and E*
    mixed from both materials, and the elastic collision leaves the striker at
    (m_s - m_b)/(m_s + m_b) v and the bead at 2 m_s/(m_s + m_b) v. Measured 7e-12 (overlap),
    1.1e-10 (velocities) at rtol 1e-12; 1e-8 bounds them."""
    steel, brass = material(STEEL), material("brass")
    model = ChainModel.from_beads([R], brass, "hertz", striker=Striker(3e-3, STEEL, 1.0),
                                  gap=0.0)
    ms, mb = 4 / 3 * math.pi * 3e-3**3 * steel.rho, 4 / 3 * math.pi * R**3 * brass.rho
    assert model.masses == pytest.approx([ms, mb], rel=1e-15)
    assert model.contact_pairs().tolist() == [[1, 2]]          # bead 1 and the striker, N+1
    estar = estar_of(brass, steel)
    assert model.contact_law(0).estar == pytest.approx(estar, rel=1e-15)
    rstar, mstar = float(reduced(R, 3e-3)), float(reduced(ms, mb))
    delta = (15 * mstar * 1.0**2 / (16 * estar * math.sqrt(rstar))) ** 0.4
    ref = solve_chain(model, 1.5 * HERTZ_TIME * delta, rtol=1e-12)
    assert ref.alpha_max[-1, 0] == pytest.approx(delta, rel=1e-8)
    assert ref.v[-1] == pytest.approx([(ms - mb) / (ms + mb), 2 * ms / (ms + mb)], rel=1e-8)


def dimer(n: int = 12) -> tuple[list[float], list[Material]]:
    """A dimer chain: brass beads of R and stainless-316 beads of 0.8 R, alternating."""
    radii = [R if i % 2 == 0 else 0.8 * R for i in range(n)]
    mats = [material("brass") if i % 2 == 0 else material("stainless_316") for i in range(n)]
    return radii, mats


def test_from_beads_mixes_as_gran_ep() -> None:
    """Masses 4/3 pi R^3 rho of each bead's own material; each contact's law: E* from both
    materials, the smaller sigma_y (PairGranEP::init_one); the striker's the same with bead 1;
    the wall's R* = R_N, E* from bead N and the wall (a rigid one: bead N's alone), bead N's
    sigma_y or the smaller; the contacts' atom IDs as inputs/chain.in numbers them."""
    radii, mats = dimer(6)
    ti, al = material("ti6al4v"), material("aluminium_6061_t6")
    model = ChainModel.from_beads(radii, mats, "pag", striker=Striker(4e-3, ti, 2.0),
                                  wall=Wall(al))
    assert model.n_beads == 7 and model.n_contacts == 7 and model.law is None
    bodies = [(4e-3, ti), *zip(radii, mats, strict=True)]
    for i, (r, mat) in enumerate(bodies):
        assert model.masses[i] == pytest.approx(4 / 3 * math.pi * r**3 * mat.rho, rel=1e-15)
    pairs = [*zip(bodies[:-1], bodies[1:], strict=True), (bodies[-1], (math.inf, al))]
    for k, ((ra, a), (rb, b)) in enumerate(pairs):
        law = model.contact_law(k)
        assert model.rstar[k] == pytest.approx(ra * rb / (ra + rb) if rb < math.inf else ra,
                                               rel=1e-15)
        assert law.estar == pytest.approx(estar_of(a, b), rel=1e-15)
        assert law.sigma_y == min(a.sigma_y, b.sigma_y)
        assert law.model == "pag" and law.pag_form == "printed"
    assert model.contact_pairs().tolist() == [[1, 7], [1, 2], [2, 3], [3, 4], [4, 5], [5, 6],
                                              [WALL_ID, 6]]
    assert model.contact_pairs()[model.bead_contacts].tolist() == [[1, 2], [2, 3], [3, 4],
                                                                   [4, 5], [5, 6]]
    assert model.v0 is not None and model.v0.tolist() == [2.0, 0, 0, 0, 0, 0, 0]
    rigid = ChainModel.from_beads(radii, mats, "pag", wall=Wall()).contact_law(-1)
    assert rigid.estar == pytest.approx(estar_of(mats[-1], None), rel=1e-15)
    assert rigid.sigma_y == mats[-1].sigma_y


def test_unlike_laws_equal_direct_calls() -> None:
    """The force, energy and dissipation of a chain of unlike contacts, evaluated by law (each
    law's contacts in one call, scaled from R* = 1), equal each contact's own law called at its
    own R* (up to the rounding of alpha / R*: 1e-13)."""
    radii, mats = dimer(8)
    model = ChainModel.from_beads(radii, mats, "pag", striker=Striker(3e-3, STEEL, 1.0),
                                  wall=Wall())
    ay = np.array([model.contact_law(k).alpha_y(float(r)) for k, r in enumerate(model.rstar)])
    factors = np.array([0.5, 3.0, 150.0, 190.0, 260.0, 40.0, 2.0, 1.0, 20.0, 180.0])
    alpha = ay * factors[:model.n_contacts]
    alpha_max = alpha * np.resize([1.0, 1.2, 1.0, 1.1, 2.0], model.n_contacts)
    f, u = model.force(alpha, alpha_max)
    d = model.dissipation(alpha_max)
    for k, r in enumerate(model.rstar):
        law = model.contact_law(k)
        fk, uk = law.force(float(r), alpha[k], alpha_max[k])
        assert f[k] == pytest.approx(fk[0], rel=1e-13)
        assert u[k] == pytest.approx(uk[0], rel=1e-13)
        dk = law.dissipation(float(r), alpha_max[k])[0] if alpha_max[k] > ay[k] else 0.0
        assert d[k] == pytest.approx(dk, rel=1e-12, abs=1e-12 * abs(d).max())


def test_striker_momentum_without_wall() -> None:
    """A steel striker on a Hertz dimer chain, no wall: the beads' total momentum is the
    striker's initial one at every step, and the energy (kinetic + elastic) its initial
    kinetic energy. The contact forces cancel pairwise in the right-hand side and Runge-Kutta
    keeps linear invariants, so momentum is exact to rounding (measured 2e-15; 1e-13); energy
    is the integrator's error (measured 9e-11 at rtol 1e-12; 1e-9, as
    tests/test_reference.py::test_hertz_chain_conserves_energy)."""
    radii, mats = dimer(12)
    model = ChainModel.from_beads(radii, mats, "hertz", striker=Striker(3e-3, STEEL, 1.0))
    ref = solve_chain(model, 300e-6, rtol=1e-12)
    p0 = float(model.masses[0]) * 1.0
    assert np.max(np.abs(ref.momentum() / p0 - 1.0)) < 1e-13
    assert np.count_nonzero(ref.peak_forces() > 0) > 6               # the wave went on
    assert ref.energies()["work"][-1] == pytest.approx(0.5 * float(model.masses[0]), rel=1e-15)
    assert ref.energy_closure() < 1e-9


@pytest.fixture(scope="module")
def mixed_pag_with_wall() -> ReferenceResult:
    """A titanium striker at 2 m/s on a pag dimer chain (brass and stainless 316, 8 beads)
    ending at a rigid wall, long enough for the wave to reach the wall and come back."""
    radii, mats = dimer(8)
    model = ChainModel.from_beads(radii, mats, "pag", striker=Striker(4e-3, "ti6al4v", 2.0),
                                  wall=Wall())
    return solve_chain(model, 400e-6, rtol=1e-12)


def test_wall_impulse_is_the_momentum_change(mixed_pag_with_wall: ReferenceResult) -> None:
    """With a wall, the impulse the wall took (integrated from its own force, J' = F_w) equals
    the loss of the beads' momentum at every step: measured 1.1e-15 of the striker's momentum
    (Runge-Kutta keeps this linear invariant to rounding; 1e-12); the issue asks 1e-6."""
    ref = mixed_pag_with_wall
    p0 = ref.momentum()[0]
    assert ref.impulse is not None and ref.impulse[0] == 0.0
    assert ref.wall_impulse() > 0.5 * p0                   # the wall took a real share
    assert np.max(np.abs(ref.impulse - (p0 - ref.momentum()))) < 1e-12 * p0
    # the wall's force at the steps peaks at its turning point, an accepted step, so it is the
    # peak from the largest overlap (measured equal; 1e-12 for the branch's rounding)
    assert ref.wall_force().max() == pytest.approx(ref.wall_peak_force(), rel=1e-12)


def test_energy_closes_with_striker_and_wall(mixed_pag_with_wall: ReferenceResult) -> None:
    """kinetic + elastic + dissipated (the wall's contact counted) - the striker's initial
    kinetic energy: measured 7e-10 of it at rtol 1e-12 (1e-8 bounds it; the issue asks 1e-5).
    The wall yields and keeps energy that matters (it dissipates 3 % of the striker's energy):
    leaving its terms out breaks the closure by 4 %."""
    ref = mixed_pag_with_wall
    e = ref.energies()
    ke0 = 0.5 * float(ref.model.masses[0]) * 2.0**2
    assert e["work"][-1] == pytest.approx(ke0, rel=1e-15)
    assert ref.energy_closure() < 1e-8
    assert ref.wall_dissipated() == e["wall_dissipated"][-1] > 0.0
    assert ref.alpha_max[-1, -1] > ref.model.contact_law(-1).alpha_y(float(ref.model.rstar[-1]))
    without = e["balance"] - e["wall_elastic"] - e["wall_dissipated"]
    assert np.max(np.abs(without)) / ke0 > 1e-2


def test_from_scene_striker_is_from_beads() -> None:
    """A ChainScene with a striker gives the model of from_beads: the striker bead 0 (its
    radius, material, speed), the chain's gap, the mixed law on contact 0; a striker of the
    beads' own material and radius leaves one law for all contacts."""
    scene = ChainScene(n_beads=5, load="striker", v=1.5, striker_radius=3e-3,
                       striker_material=material(STEEL))
    model = ChainModel.from_scene(scene)
    same = ChainModel.from_beads(scene.radii(), scene.material, "pag",
                                 striker=Striker(3e-3, STEEL, 1.5))
    assert np.array_equal(model.masses, same.masses) and np.array_equal(model.rstar, same.rstar)
    assert model.gap == same.gap > 0 and model.striker and not model.wall
    assert [model.contact_law(k).estar for k in range(4)] == [
        same.contact_law(k).estar for k in range(4)]
    plain = ChainModel.from_scene(ChainScene(n_beads=5, load="striker", v=1.5))
    assert plain.law is not None and plain.law.estar == scene.law().estar


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: ChainModel.from_beads([R, R], ["brass"], "pag"),
         r"one material per bead \(2\), got 1"),
        (lambda: ChainModel.from_beads([R, R], "unobtainium", "pag"),
         "unknown material 'unobtainium'"),
        (lambda: ChainModel.from_beads([R, -R], "brass", "pag"), "radii must be"),
        (lambda: ChainModel.from_beads([R, R], "brass", "pag", striker=Striker(R, "brass", 1.0),
                                       P=10.0), "a striker load takes no pulse"),
        (lambda: ChainModel.from_beads([R], "brass", "pag"), "at least 2"),
        (lambda: Striker(R, "brass", 0.0), "striker speed v must be > 0"),
        (lambda: Striker(-1.0, "brass", 1.0), "striker radius must be > 0"),
        (lambda: Wall(gap=-1e-9), "wall gap must be >= 0"),
        (lambda: Wall(material=3.0), "expected a Material or a material name"),
        (lambda: ChainModel(masses=np.ones(2), rstar=np.ones(1)), "give the contact law"),
        (lambda: ChainModel(masses=np.ones(2), rstar=np.ones(2), wall=True,
                            gap=np.zeros(3), law=ContactLaw("hertz", E=1e9, nu=0.3)),
         r"gap must be one value or 2"),
    ],
)
def test_bad_beads(call: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()  # type: ignore[operator]


def test_no_wall_no_wall_results() -> None:
    """Asking a chain without a wall for the wall's results is an error, not a bead's."""
    ref = solve_chain(launched(ChainModel.from_beads([R, R], "brass", "hertz"), 0.1), 1e-6)
    with pytest.raises(ValueError, match="no wall"):
        ref.wall_impulse()


def test_steel_striker_on_brass_pag_chain_against_lammps(tmp_path: Path) -> None:
    """A 3 mm steel striker at 2 m/s on 20 brass pag beads, run by inputs/chain.in at
    dt = 5 ns (-var load striker: atom N+1, type 2, the mixed pair 1 2): the peak force of
    every contact (the striker's with bead 1 included) whose peak is final and yielded, and
    the striker's rebound velocity, against the reference.

    Measured: peaks within 1.5e-7 (velocity Verlet's O(dt^2) error and the printed law's O(dt)
    error at its force jumps, as tests/test_reference.py at 2 ns), the rebound velocity 6e-8;
    1e-6 bounds both (the issue asks 1e-4)."""
    scene = ChainScene(n_beads=20, load="striker", v=2.0, striker_radius=3e-3,
                       striker_material=material(STEEL), t_end=600e-6, dt=5e-9,
                       sample_every=100, thermo_every=1000)
    ref = solve_scene(scene, rtol=1e-11)
    with pytest.warns(Warning, match="mixes different materials"):    # LAMMPS mixes pair 1 2
        res = run_scene(scene, tmp_path)
    model = ref.model
    index = ContactIndex(model.contact_pairs())
    assert scene.dt is not None
    # the run's in-process samples (its directory), as granwave reads them
    last, settled = final_alpha_max(tmp_path, index, scene.dt, scene.t_end)
    laws = [model.contact_law(k) for k in range(model.n_contacts)]
    lmp = np.array([peak_force(law, float(r), float(a))
                    for law, r, a in zip(laws, model.rstar, last, strict=True)])
    compared = settled & np.array([a > law.alpha_y(float(r))
                                   for law, r, a in zip(laws, model.rstar, last, strict=True)])
    assert compared[0] and compared.sum() >= 15          # the striker's contact and the chain's
    err = np.abs(lmp[compared] / ref.peak_forces()[compared] - 1.0)
    assert err.max() < 1e-6
    rebound = res.striker_rebound_velocity()
    assert rebound < 0
    assert relative_difference(np.array([rebound]), ref.v[-1:, 0]) < 1e-6
    assert res.energy_closure() < 1e-5


def test_hertz_steel_brass_dimer_chain_against_lammps(lammps_factory: Callable[..., Any],
                                                       tmp_path: Path) -> None:
    """A Hertz dimer chain of 20 beads, brass (R, odd beads) and chrome steel (3.5 mm, even
    beads), hit by a 3 mm steel striker at 1 m/s: inputs/chain.in with ``profile alternating``
    and ``load striker`` (types 1 brass, 2 steel), the even beads set to type 2 and steel's
    density before the run, so that every bead contact mixes steel and brass (pair 1 2) and the
    striker's is steel on brass; dt = 5 ns, 300 us. Against the reference from from_beads:
    every mass, the peak force of each contact whose peak is final, and every velocity
    at the end.

    Hertz contacts do not yield, so LAMMPS' alpha_max is the current overlap and its peak the
    largest sample (every 2 steps: a sampling error ~(pi 10 ns / 30 us)^2 / 8 ~ 1e-7).
    Measured: peaks within 1.2e-7, velocities within 2.6e-8 of v; 1e-6 bounds both (the issue
    asks 1e-4)."""
    n, r2, rs, v, t_end, dt = 20, 3.5e-3, 3e-3, 1.0, 300e-6, 5e-9
    brass, steel = material("brass"), material(STEEL)
    lmp = lammps_factory(N=n, R=R, profile="alternating", R2=r2, model="hertz", load="striker",
                         v=v, Rs=rs, rho=brass.rho, E=brass.E, nu=brass.nu, rho_s=steel.rho,
                         E_s=steel.E, nu_s=steel.nu, dt=dt, t_end=t_end, dump_every=2,
                         thermo_every=1000, out=str(tmp_path), run="no")
    lmp.file(str(INPUTS / "chain.in"))
    lmp.commands_string(f'variable even atom "id%2==0 && id<={n}"\n'
                        "group even variable even\n"
                        "set group even type 2\n"
                        f"set group even density {steel.rho!r}\n"
                        f"run {round(t_end / dt)}\n")
    order = np.argsort(lmp.numpy.extract_atom("id"))
    mass = lmp.numpy.extract_atom("rmass")[order]
    vx = lmp.numpy.extract_atom("v")[order, 0]
    radii = [R if i % 2 == 0 else r2 for i in range(n)]
    mats = [brass if i % 2 == 0 else steel for i in range(n)]
    model = ChainModel.from_beads(radii, mats, "hertz", striker=Striker(rs, steel, v))
    # every contact, the striker's too, is steel on brass: one mixed law
    assert model.law is not None
    assert model.law.estar == pytest.approx(estar_of(brass, steel), rel=1e-15)
    # the model's beads: the striker (atom N+1) first, then 1..N
    # (measured equal; a few ulps allowed for another order of 4/3 pi r^3 rho)
    assert np.r_[mass[n], mass[:n]] == pytest.approx(model.masses, rel=1e-14)
    ref = solve_chain(model, t_end, rtol=1e-11)
    last, settled = final_alpha_max(tmp_path / "contacts.dump",
                                    ContactIndex(model.contact_pairs()), dt, t_end)
    lmp_peaks = np.array([peak_force(model.contact_law(k), float(r), float(a))
                          for k, (r, a) in enumerate(zip(model.rstar, last, strict=True))])
    assert settled[0] and settled.sum() >= 10
    err = np.abs(lmp_peaks[settled] / ref.peak_forces()[settled] - 1.0)
    assert err.max() < 1e-6
    assert relative_difference(np.r_[vx[n], vx[:n]], ref.v[-1], scale=v) < 1e-6


# the chain of the wall tests below: 10 brass pag beads, the paper's pulse, a rigid wall
WALL_BEADS, WALL_T_END = 10, 400e-6


@pytest.fixture(scope="module")
def walled_chain() -> tuple[ChainModel, ReferenceResult]:
    """The reference of the 10-bead pag chain against a rigid wall, solved once for the tests
    that compare LAMMPS runs of it at several steps."""
    model = ChainModel.from_beads([R] * WALL_BEADS, "brass", "pag", wall=Wall(), P=20e3,
                                  T=10e-6)
    return model, solve_chain(model, WALL_T_END, rtol=1e-11)


def run_walled_chain(lammps_factory: Callable[..., Any], tmp_path: Path, dt: float,
                     **variables: Any) -> tuple[float, float]:
    """That chain in inputs/chain.in (``-var wall rigid``) at ``dt``: bead N's largest wall
    overlap (fix wall/gran_ep's per-atom output) and the wall's impulse."""
    lmp = lammps_factory(N=WALL_BEADS, model="pag", wall="rigid", dt=dt, t_end=WALL_T_END,
                         thermo_every=1000, out=str(tmp_path), **variables)
    lmp.file(str(INPUTS / "chain.in"))
    order = np.argsort(lmp.numpy.extract_atom("id"))
    wall_alpha = float(np.asarray(lmp.numpy.extract_fix("wall", 1, 1))[order][WALL_BEADS - 1])
    return wall_alpha, lmp.extract_fix("wall", 0, 1, 1)


def test_pag_chain_against_rigid_wall_against_lammps(
        lammps_factory: Callable[..., Any], tmp_path: Path,
        walled_chain: tuple[ChainModel, ReferenceResult]) -> None:
    """A 10-bead brass pag chain hit by the paper's pulse (20 kN, 10 us) and closed by a rigid
    wall just touching bead 10 (inputs/chain.in ``-var wall rigid``: fix wall/gran_ep at the
    neighbours' gap), dt = 5 ns, 400 us, against the reference with ``Wall()``: the peak force of
    every contact whose peak is final and yielded, the wall's peak force (from bead 10's
    largest wall overlap, fix wall/gran_ep's per-atom output) and the wall's impulse.

    Measured: bead peaks within 1.3e-6, the wall's peak 2.5e-7 and its impulse 5.6e-7 (velocity
    Verlet's O(dt^2) error and the printed law's O(dt) error at its force jumps, larger here
    than on the striker chain for the 20 kN pulse's deeper yielding); 1e-5 bounds them all (the
    issue asks 1e-4)."""
    dt = 5e-9
    wall_alpha, impulse = run_walled_chain(lammps_factory, tmp_path, dt, dump_every=20)
    model, ref = walled_chain
    beads = model.bead_contacts
    last, settled = final_alpha_max(tmp_path / "contacts.dump",
                                    ContactIndex(model.contact_pairs()[beads]), dt, WALL_T_END)
    law = model.contact_law(0)
    lmp_peaks = np.array([peak_force(law, float(r), float(a))
                          for r, a in zip(model.rstar[beads], last, strict=True)])
    compared = settled & (last > law.alpha_y(float(model.rstar[0])))
    assert compared.sum() >= 8
    err = np.abs(lmp_peaks[compared] / ref.peak_forces()[beads][compared] - 1.0)
    assert err.max() < 1e-5
    wall_law = model.contact_law(model.n_contacts - 1)
    assert wall_alpha > wall_law.alpha_y(R)                # the wall's contact yielded
    wall_peak = peak_force(wall_law, R, wall_alpha)
    assert wall_peak == pytest.approx(ref.wall_peak_force(), rel=1e-5)
    assert impulse == pytest.approx(ref.wall_impulse(), rel=1e-5)


@pytest.mark.parametrize("target", [1e-3, 3e-3])
def test_rule_step_meets_the_target_at_a_wall(
        lammps_factory: Callable[..., Any], tmp_path: Path, target: float,
        walled_chain: tuple[ChainModel, ReferenceResult]) -> None:
    """The automatic step (``target_error``) judges the bead contacts only, not the wall's
    (docs/experiments.md, "Limits"): at its step, the 10-bead pag chain against a rigid wall
    of the test above still gives the wall's peak force and impulse within the target of the
    reference. Measured: peak 2.7e-5 and 1.9e-4, impulse 1.1e-5 and 5.2e-6 at 1e-3 and 3e-3."""
    dt = ChainScene(n_beads=WALL_BEADS, t_end=WALL_T_END, target_error=target,
                    wall="rigid").dt
    assert dt is not None
    wall_alpha, impulse = run_walled_chain(lammps_factory, tmp_path, dt)
    model, ref = walled_chain
    wall_law = model.contact_law(model.n_contacts - 1)
    assert peak_force(wall_law, R, wall_alpha) == pytest.approx(ref.wall_peak_force(),
                                                                rel=target)
    assert impulse == pytest.approx(ref.wall_impulse(), rel=target)
