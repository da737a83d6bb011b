"""The adaptive time step (``fix dt/gran_ep``, docs/fix_dt_gran_ep.md): its settings from a target.

The fixed automatic step (:func:`granwave.core.timestep.suggest_timestep`) keeps each error
term of the rule at or below the target, with ``t_c`` of the stiffest contact at the
*expected* peak force. The adaptive step applies the same terms to the contact that is stiffest
*now*: every ``every`` steps ``fix dt/gran_ep`` sets ``dt = fraction * t_c`` with
``t_c = sqrt(2 m* / k)`` (the rule's ``t_c``) of the stiffest touching contact, and
``dt <= pulse_fraction * T`` while the pulse lasts. The fractions are the rule's, the one of
t_c with a margin (:data:`MARGIN`, below: the fixed step's over-resolution of the later, softer
contacts is what keeps the error of the last contacts read within the target):
``fraction = min(MARGIN min(sqrt(e/(B g)), e/(C g) [jump]), 1/2)``, ``g`` the fixed rule's
contacts-read factor (:func:`granwave.core.timestep.error_scale`), and
``pulse_fraction = min(sqrt(e/A), 1/4, first step / T)``. The constants are read from
:mod:`granwave.core.timestep` at call time, so a refit of the rule carries over.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from granwave.core import timestep

# the target the adaptive step aims at when a scene gives none
DEFAULT_TARGET_ERROR = 1e-3
# steps between resets of dt, and the largest growth of dt per reset (fix dt/gran_ep grow)
EVERY = 10
GROW = 1.1
# MARGIN: the adaptive fraction is this times the rule's. The peak error accumulates along
# the chain, about as the sum over the contacts the front crosses of (dt/t_c,k)^2, t_c,k the
# stiffest t_c while the front crosses contact k. The fixed step dt_f = f t_c,1 gives
# f^2 sum (t_c,1/t_c,k)^2, the adaptive step dt = m f t_c,k gives m^2 f^2 n: equal at the last
# contact read for m = sqrt(mean_k (t_c,1/t_c,k)^2), a constant m being also the cheapest way
# to meet it there. Measured on the fixed rule's Table 1 runs (800 brass beads, 4 ms, I =
# 0.4/pi N s; t_c,k from an adaptive run at m = 1): 0.47 for 20 kN / 10 us (and 200 kN /
# 1 us), 0.67 for 2 kN / 100 us; 0.5 is the most-decaying of the fitted runs, rounded. Checked
# (benchmarks/adaptive_step.py --calibrate; docs/accuracy.md, "Adaptive step"): fitted on 20 kN
# and 2 kN at e = 1e-3 and 3e-4, held out on 200 kN / 1 us and on 8 ms runs. Longer reads need
# less (0.37 and 0.54 over 16 ms): the margin is that of ~140 contacts read.
MARGIN = 0.5


@dataclass(frozen=True)
class AdaptiveStep:
    """Settings of ``fix dt/gran_ep``: ``every``, ``fraction`` (of t_c), ``pulse_fraction``
    (of T) and ``grow``."""

    every: int
    fraction: float
    pulse_fraction: float
    grow: float = GROW

    def variables(self) -> dict[str, str]:
        """The ``-var`` settings of the granwave inputs that switch it on."""
        return {"adaptive": "1", "adapt_every": str(self.every),
                "adapt_fraction": repr(self.fraction),
                "adapt_pulse": repr(self.pulse_fraction), "adapt_grow": repr(self.grow)}


def adaptive_step(load: timestep.ImpactLoad, target_error: float | None = None,
                  first_step: float | None = None) -> AdaptiveStep:
    """The adaptive step's settings for a target relative peak-force error (default 1e-3).

    Parameters
    ----------
    load : ImpactLoad
        What the fixed rule takes (:func:`granwave.core.timestep.suggest_timestep`): whether
        its C term applies (:attr:`~granwave.core.timestep.ImpactLoad.crosses_jump`), the
        contacts read (``contacts``, through the same factor
        :func:`~granwave.core.timestep.error_scale` as the fixed rule) and the pulse.
    target_error : float, optional
        The target, in (0, 1).
    first_step : float, optional
        The run's first step (the fixed rule's, s): while a pulse lasts, dt then stays at most
        ``first_step``. The energy balance's largest excursion is Verlet's fluctuation while
        the pulse does its work; a contact that has just touched is soft and would let dt grow
        past the fixed step there, leaving the balance looser than the fixed step's (by 1.5x
        on the paper's 20 kN / 10 us pulse).
    """
    e = DEFAULT_TARGET_ERROR if target_error is None else target_error
    if not 0 < e < 1:
        raise ValueError(f"target_error must be in (0, 1), got {e}")
    g = timestep.error_scale(load.contacts)
    fraction = math.sqrt(e / (timestep.B * g))
    if load.crosses_jump:
        fraction = min(fraction, e / (timestep.C * g))
    fraction = min(MARGIN * fraction, timestep.MAX_FRACTION_TC)
    # the refit's A is 0 (exact impulses: the pulse does not limit the step); the adaptive
    # step still keeps T/4 while the pulse lasts, the cap of the rule's first fit
    pulse_fraction = (min(math.sqrt(e / timestep.A), timestep.MAX_FRACTION_T) if timestep.A > 0
                      else timestep.MAX_FRACTION_T)
    if first_step is not None:
        if not first_step > 0:
            raise ValueError(f"first_step must be > 0, got {first_step}")
        if load.pulse:
            pulse_fraction = min(pulse_fraction, first_step / load.T)
    return AdaptiveStep(EVERY, fraction, pulse_fraction)
