"""The paper's numbers in one place: its constants as printed, Table 1, the run of Sect. 3.3.

Pal, Awasthi & Geubelle, *Wave propagation in elasto-plastic granular systems*, Granular Matter
15 (2013). Where the paper disagrees with itself the values here are as printed;
docs/paper_discrepancies.md says where and by how much.
"""

from __future__ import annotations

import math
from typing import Any

from granwave.chain.scene import ChainScene
from granwave.core.material import BRASS
from granwave.core.timestep import DEFAULT_TIMESTEP

# the paper's brass beads (Sect. 3.2; ChainScene's default material) and time step (Sect. 3.1)
PAPER_MATERIAL = BRASS
PAPER_TIMESTEP = DEFAULT_TIMESTEP

# The paper's constants (Sects. 3.3-3.4), as printed.
PAPER: dict[str, float] = {
    "a": 3.74e-2,                   # Eq. 25
    "b": 0.256,                     # Eq. 25, "per x/R*" as printed
    "C": 0.268,                     # Eq. 26
    "x_t": 28.0,                    # Sect. 3.4, x~_t = x_t / R*
    "transition_contact": 7.0,      # Sect. 3.4, "the seventh contact point" (6th to 10th seen)
    "catch_up_contact": 21.0,       # Sect. 3.3, P = 2 kN, T = 10 us: "merges ... at the 21st"
    "velocity_exponent": -0.2,      # Sect. 3.3 and Fig. 15, v ~ x^(-1/5)
    "velocity_impulse_exponent": 1.0 / 6.0,   # Sect. 3.3, v / I~^(1/6) collapses
    "velocity_force_exponent": 0.2,  # Sect. 3.3, v ~ F_max^(1/5)
    "d0": 1.23e-4,                  # Eq. 27
    "d1": -3.63e-7,
    "d2": 1.86e-8,
}

# the run of Sect. 3.3 used for a, b and the catch-up contact: P = 2 kN, T = 10 us
PAPER_RUN = (2e3, 10e-6)

# the paper's Table 1: impulse I (N s) and the amplitudes P (N) applied with it. The impulses
# are printed to 3 digits; they are 2 P T / pi of round pulse durations (P = 20 kN with
# T = 10 us gives 0.4/pi = 0.12732 N s, Sect. 3.2; P = 2 kN with 10 us gives 0.04/pi, Sect. 3.3)
TABLE1: tuple[tuple[float, float, tuple[float, ...]], ...] = (
    # (impulse as printed, impulse 2 P T / pi, amplitudes)
    (0.127, 0.4 / math.pi, (2e5, 2e4, 1e4, 2e3)),
    (0.0637, 0.2 / math.pi, (5e5, 1e5, 1e4, 5e3)),
    (0.0127, 0.04 / math.pi, (2e4, 2e3)),
)


def table1_scenes(
    n_beads: int = 100,
    t_end: float = 200e-6,
    printed: bool = False,
    **overrides: Any,
) -> list[ChainScene]:
    """The 10 loads of the paper's Table 1 as chain scenes, row by row.

    Each scene is given its impulse ``I`` and amplitude ``P``, with the duration
    ``T = pi I / (2 P)`` that makes them agree.

    Parameters
    ----------
    n_beads : int
        Beads in the chain.
    t_end : float
        Simulated time (s).
    printed : bool
        Use the impulses as printed (0.127, 0.0637 and 0.0127 N s) instead of the values
        0.4/pi, 0.2/pi and 0.04/pi N s they round, which give the round durations of the text
        (e.g. P = 20 kN for T = 10 us); they differ by 0.25 %, 0.06 % and 0.25 %.
    **overrides
        Any other :class:`ChainScene` parameter (model, material, dt, ...), for every scene;
        not ``P``, ``T`` or ``impulse``, which the table sets.

    Returns
    -------
    list of ChainScene
        I = 0.127 N s with P = 2e5, 2e4, 1e4, 2e3 N; I = 0.0637 N s with P = 5e5, 1e5, 1e4,
        5e3 N; I = 0.0127 N s with P = 2e4, 2e3 N.
    """
    fixed = {"P", "T", "impulse"} & set(overrides)
    if fixed:
        raise ValueError(f"Table 1 sets the load: cannot override {sorted(fixed)}")
    scenes = []
    for shown, exact, amplitudes in TABLE1:
        impulse = shown if printed else exact
        for P in amplitudes:
            T = math.pi * impulse / (2.0 * P)
            scenes.append(ChainScene(n_beads=n_beads, t_end=t_end, P=P, T=T, impulse=impulse,
                                     **overrides))
    return scenes
