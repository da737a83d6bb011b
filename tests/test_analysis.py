"""The wave-law analysis on synthetic chain results with known answers (no LAMMPS runs).

Each synthetic run is a uniform brass chain whose contacts see half-sine force pulses: the
peak force follows a chosen two-regime law, the leading front a chosen velocity power law, the
dissipation a chosen quadratic of the peak force; optional trailing pulses overtake and merge
with the leading one at chosen contacts. The analysis must give those answers back.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granwave.chain.results import ChainResult, contact_positions
from granwave.chain.scene import ChainScene
from granwave.core.law import ContactLaw
from granwave.paper2013 import laws as an

I_BIG, I_SMALL = 0.4 / math.pi, 0.04 / math.pi      # two Table 1 impulses (N s)
A, B, C, XT = 0.05, 0.07, 0.26, 32.0                 # Eqs. 25-26, transition at contact 8
K, P_EXP, Q_EXP = 0.4, -0.17, 0.16                   # v~ = K x~^p I~^q
D = (-0.6, 0.3, 0.075)                               # Eq. 27, normalised
WIDTH = 20e-6                                        # force pulse duration at a contact (s)
SAMPLE = 0.25e-6                                     # sample spacing (s)
FRACTION = 0.3                                       # arrival: this fraction of the peak


def decay(x: np.ndarray) -> np.ndarray:
    """The chosen F_max / (E* R*^2 I~)."""
    return np.where(x < XT, A * np.exp(-B * x), C / x)


def pulses(times: np.ndarray, start: np.ndarray, peak: np.ndarray, width: float) -> np.ndarray:
    """Half-sine pulses peak_k sin(pi (t - start_k) / width) on [start_k, start_k + width]."""
    s = (times[:, None] - start[None, :]) / width
    return np.where((s >= 0) & (s <= 1), peak[None, :] * np.sin(np.pi * np.clip(s, 0, 1)), 0.0)


def synthetic(impulse: float, P: float, n: int = 60, law=decay, k=K, p=P_EXP, q=Q_EXP,
              d=D, t_end: float | None = None, scale: np.ndarray | None = None,
              ) -> ChainResult:
    """A ChainResult of ``n`` contacts with the chosen laws (see the module docstring)."""
    T = math.pi * impulse / (2.0 * P)
    scene = ChainScene(n_beads=n + 1, P=P, T=T, impulse=impulse, dt=5e-9, t_end=1e-3,
                       sample_every=round(SAMPLE / 5e-9))
    u = an.scales(scene)
    cx = contact_positions(scene.radii())
    x = (cx + scene.radius) / u.rstar
    peak = law(x) * u.force_unit * (1.0 if scale is None else scale)
    # arrival times (FRACTION of the peak crossed, well clear of the pulse's foot, where the
    # linear interpolation of ChainResult.arrival_times would meet a kink): exact velocity
    # K x_mid^p I~^q between contacts
    xm = 0.5 * (x[:-1] + x[1:])
    v = k * xm**p * u.impulse_tilde**q * u.velocity_unit
    arrival = 2e-6 + np.concatenate([[0.0], np.cumsum(np.diff(cx) / v)])
    t_end = t_end if t_end is not None else 1.6 * arrival[-1] + 2 * WIDTH
    times = np.arange(0.0, t_end + SAMPLE / 2, SAMPLE)
    start = arrival - WIDTH * math.asin(FRACTION) / math.pi
    forces = pulses(times, start, peak, WIDTH)
    forces[:, times[-1] < start] = 0.0                  # not reached by the end of the run
    f_tilde = peak / u.force_y
    dissipated = (d[0] + d[1] * f_tilde + d[2] * f_tilde**2) * u.energy_unit
    dissipated[times[-1] < start] = 0.0
    total = float(dissipated.sum())
    thermo = {"Time": [0.0, t_end], "c_ke": [0.0, 0.0], "PotEng": [0.0, 0.0],
              "v_dissipated": [0.0, total], "v_work": [0.0, total], "v_balance": [0.0, 0.0]}
    return ChainResult(scene, times, forces, dissipated, cx, thermo, 0)


def with_trailing(run: ChainResult, merge: int, overtake: int) -> ChainResult:
    """Add a trailing pulse behind the leading one at every contact.

    Before contact ``merge`` (1-based) it starts 1 us or more after the leading pulse ends
    (the force is exactly zero in between); from ``merge`` on it starts at 90 % of the leading
    pulse, so the two overlap and the force between their peaks stays at 20-40 % of the
    leading peak (the contact no longer opens). It is half as strong as the leading pulse
    before contact ``overtake`` and 1.5 times as strong from there on.
    """
    n = run.forces.shape[1]
    contact = np.arange(1, n + 1)
    lead_start = run.times[np.argmax(run.forces > 0, axis=0)] - SAMPLE
    offset = np.where(contact < merge, 1.05 + 0.05 * (merge - 1 - contact), 0.9) * WIDTH
    ratio = np.where(contact < overtake, 0.5, 1.5)
    trailing = pulses(run.times, lead_start + offset, run.forces.max(axis=0) * ratio, WIDTH)
    return ChainResult(run.scene, run.times, run.forces + trailing, run.dissipated,
                       run.contact_x, run.thermo, 0)


@pytest.fixture(scope="module")
def runs() -> list[an.RunData]:
    """Four runs, two impulses with two amplitudes each, following the same laws."""
    return [an.run_data(synthetic(i, p), fraction=FRACTION) for i in (I_BIG, I_SMALL)
            for p in (2e5, 2e4)]


def test_scales_match_the_papers_numbers() -> None:
    """F_y, alpha_y, I~ and E* R*^2 / F_y of the paper's brass chain."""
    u = an.scales(ChainScene(P=20e3, T=10e-6))
    # docs/paper_discrepancies.md (printed to 5 digits): F_y = 5.0015 N, alpha_y = 1.1396 um,
    # E* R*^2 / F_y = 71,636 and I~ = 0.458 for 0.127 N s (the impulse here is 0.4/pi)
    assert u.force_y == pytest.approx(5.0015, rel=1e-4)
    assert u.alpha_y == pytest.approx(1.1396e-6, rel=1e-4)
    assert u.estar * u.rstar**2 / u.force_y == pytest.approx(71636, rel=1e-4)
    assert u.impulse_tilde * 0.127 / u.impulse == pytest.approx(0.458, rel=1e-3)
    assert u.force_unit == pytest.approx(u.estar * u.rstar**2 * u.impulse_tilde)
    with pytest.raises(ValueError, match="equal beads"):
        an.scales(ChainScene(profile="tapered", taper=0.9))


def test_refined_peaks_beat_the_sampled_maximum() -> None:
    """The parabola through the top samples recovers a pulse peak between samples."""
    times = np.arange(0.0, 40e-6, 1e-6)
    start = np.array([3.5e-6, 3.3e-6, 3.1e-6])     # peaks 0.5, 0.3, 0.1 samples off
    f = pulses(times, start, np.array([1.0, 2.0, 3.0]), 10e-6)
    raw = f.max(axis=0) / [1.0, 2.0, 3.0] - 1
    refined = an.refined_peaks(times, f) / [1.0, 2.0, 3.0] - 1
    # 10 samples per pulse: half a sample off, the sampled maximum misses by
    # 1 - cos(pi/20) = 1.2 %; the parabola's error is of fourth order in pi/10, 2.3e-4 there
    # (and 2.3e-4 / 4^4 ~ 1e-6 with the 80 samples per pulse of the synthetic runs below)
    assert np.max(np.abs(raw)) > 1e-2
    assert np.max(np.abs(refined)) < 2.5e-4
    # a peak on the last sample is kept as sampled
    edge = np.array([[0.0], [1.0], [2.0]])
    assert an.refined_peaks(np.arange(3.0), edge)[0] == 2.0


def test_usable_contacts_need_the_trailing_waves_to_have_passed() -> None:
    """Contacts reached after t_end / (1 + lag) or near the free end are not usable."""
    run = synthetic(I_BIG, 2e5, n=40, t_end=0.5e-3)
    arrival = run.arrival_times()
    ok = an.usable_contacts(run, lag=0.5, end_margin=3)
    with np.errstate(invalid="ignore"):
        expected = arrival * 1.5 <= run.times[-1]
    expected[-3:] = False
    assert ok.any() and not ok.all()
    assert np.array_equal(ok, expected)
    assert not an.usable_contacts(run, lag=0.5, end_margin=40).any()


def test_peak_settling_sees_a_late_rise() -> None:
    """Peaks usable at 3/4 of the run are final; a later, larger wave at one is reported."""
    run = synthetic(I_BIG, 2e5, n=40)
    n, change = an.peak_settling(run)
    assert n > 10 and change == 0.0
    late = run.forces.copy()
    late[-1, 0] = 2.0 * late[:, 0].max()          # contact 1 doubles at the very end
    n, change = an.peak_settling(ChainResult(run.scene, run.times, late, run.dissipated,
                                             run.contact_x, run.thermo, 0))
    assert change == pytest.approx(1.0, rel=1e-3)  # refinement changes the first peak ~1e-6


def test_decay_law_recovers_a_b_c_and_the_transition(runs: list[an.RunData]) -> None:
    """Eqs. 25-26 and the transition contact come back from the pooled runs and per run."""
    for group in (runs, runs[:1], runs[2:]):
        law = an.decay_law(group)
        # the data follow the laws exactly but for the peak refinement (relative error ~1e-6
        # with 80 samples per pulse, see above): 1e-5 leaves room for it
        assert law.a == pytest.approx(A, rel=1e-5)
        assert law.b == pytest.approx(B, rel=1e-5)
        assert law.C == pytest.approx(C, rel=1e-5)
        assert law.transition_contact == 8 and law.fit.transition_x == pytest.approx(XT)
        assert law.fit.exponential.fit_range == pytest.approx((4.0, 28.0))
    # contacts below min_f_tilde F_y are left out: C/x~ (E* R*^2 I~) / F_y = 6 at
    # x~ = C I~ 71636 / 6 = 142, inside the small impulse's usable chain (up to x~ = 200)
    small = an.decay_law(runs[2:], min_f_tilde=6.0)
    limit = C * runs[2].units.force_unit / (6.0 * runs[2].units.force_y)
    assert small.x_tilde[-1] <= limit < small.x_tilde[-1] + 4.0
    with pytest.raises(ValueError, match="usable in every run"):
        an.decay_law(runs, min_f_tilde=1e9)


def test_transition_range_and_summary_over_impulses(runs: list[an.RunData]) -> None:
    """An exact split has a one-contact range; noisy data widen it; impulses are averaged."""
    law = an.decay_law(runs[:2])
    assert law.transition_range == (8, 8)
    # multiplicative noise of 30 % rms (fixed seed) blurs where the laws meet: the range
    # widens, holds the best split, and is exactly the splits within 4 residual variances
    rng = np.random.default_rng(1)
    noisy = law.y * np.exp(0.3 * rng.standard_normal(law.y.size))
    lo, hi = an.transition_range(law.x_tilde, noisy)
    sse = an.split_sse(law.x_tilde, noisy)
    best = int(np.nanargmin(sse))
    assert lo <= best <= hi and hi > lo
    bound = sse[best] * (1 + 4.0 / (law.y.size - 3))
    inside = np.nonzero(sse <= bound)[0]
    assert (inside.min(), inside.max()) == (lo, hi)
    other = an.decay_law(runs[2:])
    summary = an.summarise_decay([law, other])
    assert summary.a.mean == pytest.approx(A, rel=1e-5) and summary.a.sem < 1e-6
    assert summary.transition_contact.values == (8.0, 8.0)
    assert summary.law == pytest.approx((A, B, C, XT), rel=1e-5)
    s = an.spread([1.0, 2.0, 6.0])
    assert (s.mean, s.low, s.high) == (3.0, 1.0, 6.0)
    assert s.sem == pytest.approx(math.sqrt(7.0 / 3.0))      # std (ddof 1) sqrt(7) / sqrt(3)


def test_collapse_measures_the_spread_between_amplitudes() -> None:
    """Equal laws collapse exactly; one run 10 % higher in a range shows a 10 % spread there."""
    x = 4.0 * np.arange(1, 61)
    bump = np.where((x >= 98) & (x <= 142), 1.10, 1.0)
    same = [an.run_data(synthetic(I_BIG, p), fraction=FRACTION) for p in (2e5, 2e4)]
    high = an.run_data(synthetic(I_BIG, 1e4, scale=bump), fraction=FRACTION)
    assert an.collapse(same).summary()["max"] < 1e-5      # refinement error, as above
    col = an.collapse([same[0], high])
    inside = (col.x_tilde >= 98) & (col.x_tilde <= 142)
    assert np.allclose(col.spread[inside], 0.10, atol=1e-5)
    assert np.all(col.spread[~inside] < 1e-5)
    assert col.summary(98.0)["max"] == pytest.approx(0.10, abs=1e-5)
    with pytest.raises(ValueError, match="two runs"):
        an.collapse(same[:1])


def test_velocity_law_recovers_both_exponents(runs: list[an.RunData]) -> None:
    """v~ = K x~^p I~^q: p and q from the joint fit, s = p / (-1) from v against F."""
    law = an.velocity_law(runs, x_from=XT)
    # linear interpolation of the arrival between samples errs by at most
    # h^2/8 (pi/w) tan(pi s) = 3.9e-10 s (h = 0.25 us, w = 20 us, s = asin(0.3)/pi), i.e.
    # 4e-5 of the shortest time between contacts (~10 us), in ln v~; spread over ln x~
    # (span ~1.9) and ln I~ (span 2.3), 1e-4 on the exponents and on ln K is a safe bound
    assert law.exponent == pytest.approx(P_EXP, abs=1e-4)
    assert law.impulse_exponent == pytest.approx(Q_EXP, abs=1e-4)
    assert law.log_k == pytest.approx(math.log(K), abs=1e-4)
    assert law.fit_range[0] >= XT
    for fit in law.per_impulse.values():
        assert fit["p"] == pytest.approx(P_EXP, abs=1e-4)
    # in the inverse regime F~ ~ I~ / x~, so v ~ F^s with s = -p would hold for q = -p only;
    # with two impulses the force exponent mixes both: it must lie between q and -p
    assert min(Q_EXP, -P_EXP) - 1e-3 < law.force_exponent < max(Q_EXP, -P_EXP) + 1e-3
    # the fitted q collapses the runs (to the interpolation error, < 4e-5); q = 1/6 leaves
    # them (1/6 - q) ln(I1/I2) = 0.015 apart, an rms of 0.0077 about one curve
    assert law.collapse_rms["fitted"] < 4e-5
    assert law.collapse_rms["1/6"] > 5e-3
    with pytest.raises(ValueError, match="degenerate"):
        an.velocity_law(runs[:2], x_from=XT)                # one impulse: q undetermined


def test_dissipation_law_recovers_the_quadratic(runs: list[an.RunData]) -> None:
    """Eq. 27 back from the chain's points, normalised and in SI units (J against N)."""
    law = an.dissipation_law(runs)
    for name, value in zip(("d0", "d1", "d2"), D, strict=True):
        # the fit sees F~ with the refinement error 4e-7; 1e-4 of the largest coefficient
        assert law.normalised[name] == pytest.approx(value, abs=1e-4 * max(map(abs, D)))
    u = runs[0].units
    si = an.to_si(D, u.force_y, u.alpha_y)
    for name, value in zip(("d0", "d1", "d2"), si, strict=True):
        assert law.si[name] == pytest.approx(value, rel=1e-3)
    # the SI fit is the normalised one in other units (relative weights make it unit-free)
    back = an.from_si(tuple(law.si[k] for k in ("d0", "d1", "d2")), u.force_y, u.alpha_y)
    assert back == pytest.approx(tuple(law.normalised[k] for k in ("d0", "d1", "d2")),
                                 rel=1e-8)
    assert law.normalised.fit_range[0] >= 2.0          # min_f_tilde
    # the quadratic is not the law: the chosen d's differ from the law's cycle dissipation
    assert np.max(np.abs(law.law_deviation)) > 0.05


def test_dissipation_law_matches_the_contact_law_when_the_data_do() -> None:
    """Points made of ContactLaw.dissipation at each peak force deviate from the law by ~0."""
    run = synthetic(I_SMALL, 2e4)
    data = an.run_data(run, fraction=FRACTION)
    u, m = data.units, run.scene.material
    law = ContactLaw("pag", m.E, m.nu, m.sigma_y)
    # the overlap of each peak force, by bisection on the loading curve (monotonic up to
    # 177.6 alpha_y, which the largest force here, ~125 F_y, stays below)
    lo, hi = np.full(data.peak.size, 1.0), np.full(data.peak.size, 177.0)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = law.loading_force(u.rstar, mid * u.alpha_y) < data.peak
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    assert data.f_tilde.max() < law.loading_force(u.rstar, 177.0 * u.alpha_y)[0] / u.force_y
    exact = law.dissipation(u.rstar, 0.5 * (lo + hi) * u.alpha_y)
    run.dissipated[:] = exact
    fitted = an.dissipation_law([an.run_data(run, fraction=FRACTION)])
    # the analysis interpolates the law on 2000 points geometric in alpha_max: linear
    # interpolation of a curve ~F^2 errs by ~(ln step)^2 / 2 ~ 1e-5; 1e-4 is ample
    assert np.max(np.abs(fitted.law_deviation)) < 1e-4


def test_total_dissipation_of_exact_laws_is_predicted_exactly(runs: list[an.RunData]) -> None:
    """With F_max on Eqs. 25-26 and E on Eq. 27, the summed Eqs. 28-29 equal the chain's sum."""
    law = an.decay_law(runs)
    d = an.dissipation_law(runs)
    fitted = (d.normalised["d0"], d.normalised["d1"], d.normalised["d2"])
    for run in (runs[0], runs[2]):
        total = an.total_dissipation(run, (law.a, law.b, law.C, law.fit.transition_x), fitted)
        assert total.simulated[-1] == pytest.approx(run.dissipated[run.usable].sum())
        # both sums use the same laws; they differ by the fits' errors (~1e-5, see above)
        for name in ("Eq. 27 at measured F_max", "Eqs. 28-29 summed"):
            assert total.predicted[name] == pytest.approx(total.simulated, rel=1e-4), name
        # the integral misses most of the first contact's share and lies below; centred
        # cells are the midpoint rule, closer to the sum
        ratio = total.end_ratio()
        assert ratio["Eq. 30 integral"] < ratio["Eq. 30 integral, cells on contacts"] < 1.1
        assert ratio["Eq. 30 integral"] < 0.99


def test_leading_wave_finds_the_overtake_and_merge_contacts() -> None:
    """Trailing pulses that outgrow the leading one at 6 and merge with it at 19 are found."""
    run = with_trailing(synthetic(I_SMALL, 2e3), merge=19, overtake=6)
    lead = an.leading_wave(run, an.usable_contacts(run))
    assert lead.merge_contact == 19
    assert lead.overtake_contact == 6
    contacts = np.arange(1, lead.separated.size + 1)
    assert np.all(lead.separated[contacts < 19]) and not np.any(lead.separated[contacts >= 19][:10])
    # the leading pulse's own peak (not the trailing one's) follows the chosen law
    data = an.run_data(run, fraction=FRACTION)
    u = data.units
    own = decay(data.x_tilde) * u.force_unit
    ok = contacts < 19
    assert data.leading.first_peak[ok] == pytest.approx(own[ok], rel=1e-5)
    fit = an.leading_exponential(data)
    assert fit.fit_range == pytest.approx((4.0, 72.0))
    # the first regime of the chosen law ends at x~ = 28; beyond it C/x is fitted as well,
    # so the paper's way of fitting (up to the merge) must not return b exactly
    assert abs(fit["b"] - B) > 1e-3
    # without trailing waves nothing is caught up
    alone = an.leading_wave(synthetic(I_SMALL, 2e3))
    assert alone.merge_contact is None and alone.overtake_contact is None


def test_paper_checks_show_the_inconsistency_of_eqs_25_26() -> None:
    """The printed a, b, C disagree by ~330 at x~_t = 28 and cannot meet at all."""
    checks = an.paper_checks(an.scales(ChainScene()))
    # 0.268/28 / (0.0374 exp(-0.256 x 28)) = 332.0 (computed by hand to 4 digits)
    assert checks["eq26_over_eq25"] == pytest.approx(332.0, rel=1e-3)
    assert checks["max_x_exp"] < checks["c_over_a"]
    assert checks["ratio_per_contact"] == pytest.approx(1.189, rel=1e-3)
    assert checks["scale_eq28"] == pytest.approx(71636, rel=1e-4)


def test_group_by_impulse_orders_groups(runs: list[an.RunData]) -> None:
    """Groups by impulse, largest first, amplitudes decreasing within a group."""
    groups = an.group_by_impulse(list(reversed(runs)))
    assert [len(g) for g in groups] == [2, 2]
    assert groups[0][0].units.impulse == pytest.approx(I_BIG)
    assert [r.scene.amplitude for r in groups[1]] == [2e5, 2e4]
