"""An automatic time step for an impact, from the time-step study (docs/accuracy.md).

The rule needs only what :class:`ImpactLoad` holds (the law, the beads' material, the radii of the
contacts the wave crosses and the pulse), which every scene provides (e.g.
:meth:`granwave.chain.ChainScene.impact_load`), so it imports no scene.

With velocity Verlet and ``fix halfsine`` (which applies the pulse's mean over each Verlet
window, so its impulse is exact at any step), three errors could set the accuracy of the peak
contact forces:

- the pulse's shape (``A (dt/T)^2``): with exact impulses the study finds none: runs with the
  pulse inside a single step (T/dt down to 0.036) stay within the contact terms, so ``A = 0``;
- the contact dynamics: the phase and amplitude error ``~ (omega dt)^2`` of the stiffest
  contact oscillation, ``omega = sqrt(2 k / m*)``, ``k = dF/dalpha`` at the peak force (the
  unloading slope of a yielded PAG or Thornton contact, steeper than its loading curve), ``m*``
  the reduced mass of the two beads; ``t_c = 2 / omega`` is also Verlet's stability limit
  for that contact (``B (dt/t_c)^2``). It accumulates along the chain (about linearly with the
  contacts the wave crosses), so chains much shorter than the fit's get more accuracy than asked;
- for the printed PAG law whose first contact loads past the area-law switch (the -1.6 % force
  jump; :attr:`ImpactLoad.crosses_jump`): a step lands at a random point across the jump and
  mis-times it by up to dt, an O(dt) error (``C dt/t_c``).

The study (``benchmarks/timestep_study.py``: 30 60-bead chains, brass and steel-like beads of
2-10 mm, pulses 0.1-100 us, amplitudes from near yield to the paper's largest; dt/t_c from
0.0025 to 0.16) bounds the largest relative peak-force error over all yielded contacts whose
peak is final by::

    e(dt) <= A (dt/T)^2 + B (dt/t_c)^2 + C dt/t_c

with the constants :data:`A`, :data:`B`, :data:`C` below, ``t_c`` evaluated at the expected
peak force (:func:`expected_peak_force`: the force of a two-bead collision with the pulse's
impulse, capped at ``P``; the rule needs it only roughly, since the PAG unloading slope grows
slowly with the force: ``t_c`` changes by ~1.3x between 7 and 20 kN for brass).
:func:`suggest_timestep` keeps each term at or below the target::

    dt = min(sqrt(e/B) t_c, (e/C) t_c [jump], sqrt(e/A) T and T/4 [if A > 0], t_c/2)

(the sum of the terms is then at most 2 e; in practice one term dominates).
:func:`expected_error` gives the bound at a given step, and ``B`` and ``C`` grow with the
contacts read (:func:`error_scale`). The energy balance holds at any of these steps: ``fix
halfsine`` tallies the work of each half kick exactly, however few steps the pulse spans.

The rule is a bound: the study's chains have error constants spread over 30x, so on most
scenes its step is finer than needed; :mod:`granwave.core.calibrate` measures the step on the
scene instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from decimal import ROUND_FLOOR, Decimal

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from granwave.core.law import ContactLaw
from granwave.core.material import Material, reduced

# error-model constants, fitted by benchmarks/timestep_study.py as the largest error ratios
# (how and on what: docs/accuracy.md, "The rule" and "Chains: the fit")
# A: the pulse term; 0: with exact impulses the pulse does not limit the step
A = 0.0
# B: the contact term (dt/t_c)^2, the largest over the fit's chains (a bound: loose on most)
B = 3.3
# C: the O(dt) term of the printed PAG law's force jump at the area-law switch
C = 0.025
# the contacts-read factor (n / N_REF)^Q by which the B and C terms grow with the contacts the
# wave crosses up to the farthest peak read; N_REF is the fit's typical read
N_REF = 50.0
Q = 1.0
# the front's fastest pace, in contact times t_c per contact, so that contacts_reached over-
# rather than under-estimates how far the wave gets
TAU_FRONT = 1.9
# the step a scene takes without dt or target_error: the paper's (Sect. 3.1)
DEFAULT_TIMESTEP = 5e-9

# never more than this fraction of T or t_c, whatever the target
MAX_FRACTION_T = 0.25
MAX_FRACTION_TC = 0.5
# the rule's step is floored to this many significant digits: unrounded, its last bits
# follow those of the law's loading work and of scipy's root finder (expected_peak_force),
# and every result at an automatic step with them (docs/accuracy.md, "The rule")
STEP_DIGITS = 9


@dataclass(frozen=True)
class ImpactLoad:
    """What the time-step rule needs of a scene.

    Attributes
    ----------
    law : ContactLaw
        The contact law (its model and PAG form decide the jump term).
    material : Material
        The beads' material (their masses).
    pairs : ndarray, shape (contacts, 2)
        Radii of the two beads of each contact the wave crosses (m); row 0 is the contact next
        to the load.
    P, T : float
        Pulse amplitude (N) and duration (s); both 0 for a striker.
    speed : float, optional
        For a striker: its speed (m/s) against the bead it hits; row 0 of ``pairs`` is then
        (striker radius, target radius), and ``P`` and ``T`` are 0.
    contacts : float, optional
        How many contacts the wave crosses up to the farthest peak read (e.g. from
        :func:`contacts_reached`); the error grows with it (:func:`error_scale`). None: the
        study's :data:`N_REF`.
    materials : tuple of (Material, Material), optional
        The materials of the two bodies of each row of ``pairs`` (a striker's own in row 0),
        for beads of more than one kind: each row then has its bodies' masses and gran/ep's
        mixed law (:meth:`Material.law` with ``other``). None: ``material`` and ``law`` for
        every row.
    """

    law: ContactLaw
    material: Material
    pairs: NDArray[np.float64]
    P: float
    T: float
    speed: float | None = None
    contacts: float | None = None
    materials: tuple[tuple[Material, Material], ...] | None = None

    def row_law(self, k: int) -> ContactLaw:
        """The contact law of row ``k`` of ``pairs``."""
        if self.materials is None:
            return self.law
        a, b = self.materials[k]
        return a.law(self.law.model, self.law.pag_form, other=b,
                     thornton_pressure=self.law.thornton_pressure)

    def masses(self) -> NDArray[np.float64]:
        """Masses of the two bodies of each row of ``pairs`` (kg), shape (contacts, 2)."""
        r = np.asarray(self.pairs, dtype=float)
        if self.materials is None:
            return self.material.bead_mass(r)
        return np.array([[a.bead_mass(ra), b.bead_mass(rb)]
                         for (ra, rb), (a, b) in zip(r, self.materials, strict=True)])

    def __post_init__(self) -> None:
        if self.materials is not None and len(self.materials) != len(self.pairs):
            raise ValueError(f"{len(self.materials)} pairs of materials for "
                             f"{len(self.pairs)} pairs of radii")
        if self.contacts is not None and not self.contacts >= 1:
            raise ValueError(f"contacts (the contacts read) must be >= 1, got {self.contacts}")
        if self.speed is None:
            if not (self.P > 0 and self.T > 0):
                raise ValueError(f"a pulse load needs P > 0 and T > 0, got P = {self.P}, "
                                 f"T = {self.T}")
        elif not (self.speed > 0 and self.P == 0 and self.T == 0):
            raise ValueError(f"a striker load needs speed > 0 and P = T = 0, got speed = "
                             f"{self.speed}, P = {self.P}, T = {self.T}")

    @property
    def pulse(self) -> bool:
        """Whether the load is a pulse (else a striker)."""
        return self.speed is None

    @property
    def printed_pag(self) -> bool:
        """Whether the law is the printed PAG form (whose force jumps add the C term)."""
        return self.law.model == "pag" and self.law.pag_form == "printed"

    @property
    def crosses_jump(self) -> bool:
        """Whether the C term applies: the printed PAG law, with contact 1 expected to load past
        the area-law switch (the -1.6 % force jump; the +0.31 % jump at yield is invisible)."""
        if not self.printed_pag:
            return False
        r = np.asarray(self.pairs[0], dtype=float)
        rstar = float(reduced(r[0], r[1]))
        law = self.row_law(0)
        switch = law.area_switch() * law.alpha_y(rstar)
        return expected_peak_force(self) > float(law.loading_force(rstar, switch)[0])


def contact_stiffness(law: ContactLaw, rstar: float, force: float) -> float:
    """Steepest slope dF/dalpha of a contact that has reached ``force`` (N/m).

    The larger of the loading slope at the overlap where the loading curve reaches ``force``
    and the slope of the unloading branch from there, ``n F_max / (alpha_max - alpha_R)``
    (equal to the loading slope for a contact that has not yielded).
    """
    if not force > 0:
        raise ValueError(f"force must be > 0, got {force}")
    hi = rstar * 1e-6
    while float(law.loading_force(rstar, hi)[0]) < force:
        hi *= 2.0
        if hi > 10.0 * rstar:
            raise ValueError(f"force {force} N is beyond the law's range for R* = {rstar} m")
    alpha = brentq(lambda a: float(law.loading_force(rstar, a)[0]) - force, 0.0, hi,
                   xtol=1e-14 * hi)
    h = 1e-6 * alpha
    f = law.loading_force(rstar, np.array([alpha - h, alpha, alpha + h]))
    loading = max(f[1] - f[0], f[2] - f[1]) / h
    b = law.branch(rstar, alpha)
    unloading = b.n * b.f_max / (b.alpha_max - b.alpha_r) if b.alpha_max > b.alpha_r else 0.0
    return float(max(loading, unloading))


def expected_peak_force(load: ImpactLoad) -> float:
    """Estimate of the largest contact force, at contact 1 (N).

    The pulse gives bead 1 the impulse I = 2 P T / pi, so the speed I / m_1 (a striker has
    its own speed v); if bead 1 then hit bead 2 as a free two-bead collision, the contact would
    load until its loading work equals the kinetic energy of the relative motion,
    ``v^2 / 2 * m_1 m_2 / (m_1 + m_2)``. The force there
    (7010 N for the paper's 20 kN / 10 us pulse, 3408 N for 500 kN / 0.2 us, against 6965 N
    and 3444 N in the chain) is the estimate, capped at ``P`` (a slow pulse pushes the chain
    quasi-statically and no contact carries much more than the applied force).
    """
    law = load.row_law(0)
    r = np.asarray(load.pairs[0], dtype=float)
    m1, m2 = load.masses()[0]
    rstar = float(reduced(r[0], r[1]))
    speed = 2.0 * load.P * load.T / math.pi / m1 if load.pulse else float(load.speed)
    energy = 0.5 * speed**2 * m1 * m2 / (m1 + m2)
    cap = load.P if load.pulse else math.inf
    hi = rstar * 1e-6
    while law.loading_work(rstar, 0.0, hi) < energy and hi < rstar:
        hi *= 2.0
    if law.loading_work(rstar, 0.0, hi) < energy:
        if load.pulse:
            return cap
        raise ValueError(f"a striker at {speed} m/s loads the contact beyond the law's range "
                         f"(overlap > R* = {rstar} m)")
    alpha = brentq(lambda a: law.loading_work(rstar, 0.0, a) - energy, 0.0, hi,
                   xtol=1e-14 * hi)
    return float(min(cap, float(law.loading_force(rstar, alpha)[0])))


def contact_time(load: ImpactLoad, force: float | None = None) -> float:
    """Shortest contact time scale ``t_c = 2 / omega = sqrt(2 m* / k)`` over the contacts (s).

    Parameters
    ----------
    load : ImpactLoad
        The contacts (radii, masses and law of each, :attr:`ImpactLoad.materials`) and the
        pulse: the shortest over every row, so over the actual pairs of a mixed chain.
    force : float, optional
        Expected peak force at contact 1 (N); defaults to :func:`expected_peak_force`. At contact
        k it is scaled by ``(R*_k / R*_1)^2``, the force scale of the law (``F_y ~ R*^2``), so a
        chain of unequal beads is judged at comparable loading everywhere.
    """
    f1 = expected_peak_force(load) if force is None else force
    r = np.asarray(load.pairs, dtype=float)
    mass = load.masses()
    rstar = reduced(r[:, 0], r[:, 1])
    mstar = reduced(mass[:, 0], mass[:, 1])
    best = math.inf
    seen: dict[tuple[float, float, int], float] = {}
    # the materials of each row (one law for all rows without them), as an index for the key
    ids: dict[tuple[Material, Material], int] = {}
    kinds = [0] * len(rstar) if load.materials is None else [
        ids.setdefault(pair, len(ids)) for pair in load.materials]
    for k, (rs, ms) in enumerate(zip(rstar, mstar, strict=True)):
        key = (float(rs), float(ms), kinds[k])
        if key not in seen:
            stiffness = contact_stiffness(load.row_law(k), float(rs), f1 * (rs / rstar[0]) ** 2)
            seen[key] = math.sqrt(2.0 * ms / stiffness)
        best = min(best, seen[key])
    return best


def error_scale(contacts: float | None) -> float:
    """How much larger the error of the B and C terms is when the wave is read over
    ``contacts`` contacts than over the study's :data:`N_REF`: ``(contacts / N_REF)^Q``
    (1 for None)."""
    if contacts is None:
        return 1.0
    if not contacts >= 1:
        raise ValueError(f"contacts must be >= 1, got {contacts}")
    return float((contacts / N_REF) ** Q)


def contacts_reached(load: ImpactLoad, t_end: float, available: float) -> float:
    """Contacts the front can cross by ``t_end``, at most ``available`` (at least 1).

    The front takes at least :data:`TAU_FRONT` contact times ``t_c`` (:func:`contact_time`, at
    the expected peak force) per contact, so ``t_end / (TAU_FRONT t_c)`` bounds how far it
    gets: an over-estimate for a decaying wave, whose later contacts are softer and slower.
    """
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0, got {t_end}")
    if not available >= 1:
        raise ValueError(f"available contacts must be >= 1, got {available}")
    return float(min(available, max(1.0, t_end / (TAU_FRONT * contact_time(load)))))


def suggest_timestep(load: ImpactLoad, target_error: float = 1e-3,
                     constants: Sequence[float] | None = None) -> float:
    """A time step whose peak-force error should stay at or below ``target_error`` (s).

    ``dt = min(sqrt(e/(B g)) t_c, (e/(C g)) t_c, sqrt(e/A) T, t_c/2)`` with
    ``g = error_scale(load.contacts)``, the ``C`` term only when
    :attr:`ImpactLoad.crosses_jump`, the ``A`` term (and the T/4 cap) only for a pulse and
    ``A > 0`` (``A`` is 0: with exact impulses the pulse does not limit the step),
    with ``t_c`` from :func:`contact_time` at the expected peak force
    (:func:`expected_peak_force`; see the module docstring), floored to
    :data:`STEP_DIGITS` significant digits (:func:`floor_significant`).

    Parameters
    ----------
    load : ImpactLoad
        The contacts and the pulse (e.g. :meth:`granwave.chain.ChainScene.impact_load`).
    target_error : float
        Largest relative peak-force error wanted, in (0, 1).
    constants : (float, float, float), optional
        The error-model constants (A, B, C); default: the study's.

    Returns
    -------
    float
        The time step (s).
    """
    if not 0 < target_error < 1:
        raise ValueError(f"target_error must be in (0, 1), got {target_error}")
    a, b, c = (A, B, C) if constants is None else constants
    g = error_scale(load.contacts)
    b, c = b * g, c * g
    tc = contact_time(load)
    steps = [min(math.sqrt(target_error / b), MAX_FRACTION_TC) * tc]
    if a > 0 and load.pulse:
        steps.append(min(math.sqrt(target_error / a), MAX_FRACTION_T) * load.T)
    if c > 0 and load.crosses_jump:
        steps.append(min(target_error / c, MAX_FRACTION_TC) * tc)
    return floor_significant(min(steps), STEP_DIGITS)


def floor_significant(x: float, digits: int) -> float:
    """``x > 0`` floored to ``digits`` significant decimal digits (the nearest double to that).

    Parameters
    ----------
    x : float
        A positive finite number.
    digits : int
        Significant digits kept, >= 1.

    Returns
    -------
    float
        The double nearest the decimal ``x`` is floored to: the same for every ``x`` between
        two such decimals, so bits below them cannot change it.
    """
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"x must be positive and finite, got {x}")
    if digits < 1:
        raise ValueError(f"digits must be >= 1, got {digits}")
    exact = Decimal(x)
    quantum = Decimal(1).scaleb(exact.adjusted() - digits + 1)
    return float(exact.quantize(quantum, rounding=ROUND_FLOOR))


def expected_error(load: ImpactLoad, dt: float,
                   constants: Sequence[float] | None = None) -> float:
    """The rule's bound on the relative peak-force error at the time step ``dt``.

    ``A (dt/T)^2 + B (dt/t_c)^2 + C dt/t_c`` (``C`` for the printed PAG law only), the model
    :func:`suggest_timestep` keeps each term of at or below its target: a scene given a ``dt``
    can say what accuracy to expect, and :func:`suggest_timestep` which step would meet more.
    """
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    a, b, c = (A, B, C) if constants is None else constants
    y = dt / contact_time(load)
    pulse = a * (dt / load.T) ** 2 if load.pulse else 0.0
    contact = b * y**2 + (c * y if load.crosses_jump else 0.0)
    return pulse + error_scale(load.contacts) * contact


# how closely a given dt must match the rule's step for a target_error (resolve_timestep):
# scenes stored before the step was floored to STEP_DIGITS hold its unrounded value, within
# 1e-8 of today's; 1e-7 is far below any difference the rule's accuracy could tell apart
AGREEMENT = 1e-7


def resolve_timestep(dt: float | None, target_error: float | None,
                     load: Callable[[], ImpactLoad], t_end: float | None = None) -> float:
    """The time step of a scene: ``dt``, the rule's step for ``target_error``, or the default.

    Both may be given only if they agree to :data:`AGREEMENT` relative, and then ``dt`` is
    the step: a scene stored with both is read back unchanged, also one stored before the
    rule's step was floored to :data:`STEP_DIGITS` digits; ``load`` is called only for a
    ``target_error``.

    Raises
    ------
    ValueError
        If ``dt`` contradicts the step ``target_error`` asks for, is not > 0, or is not below
        the scene's ``t_end``.
    """
    step = _resolved(dt, target_error, load)
    if not step > 0:
        raise ValueError(f"time step dt must be > 0, got {step}")
    if t_end is not None and not t_end > step:
        raise ValueError(f"t_end must exceed dt, got t_end = {t_end}, dt = {step}")
    return step


def _resolved(dt: float | None, target_error: float | None,
              load: Callable[[], ImpactLoad]) -> float:
    if target_error is None:
        return DEFAULT_TIMESTEP if dt is None else dt
    suggested = suggest_timestep(load(), target_error)
    if dt is None:
        return suggested
    if not math.isclose(dt, suggested, rel_tol=AGREEMENT, abs_tol=0.0):
        raise ValueError(f"contradictory time step: dt = {dt} s, but target_error = "
                         f"{target_error} asks for dt = {suggested} s; give one of them")
    return dt
