"""Sensor beads of a chain: the force a piezo disc embedded in a bead reads.

A bead cut in half with a disc between the halves: each half (mass m/2) moves with the bead,
so the disc carries S = (F_left + F_right) / 2, the mean of the bead's two contact forces
(compressive, >= 0). The bead's net force, F_left - F_right = m a, is what an accelerometer
would read instead. Bead N's free face carries no force: its sensor reads F_(N-1,N) / 2, as
the disc of a real end bead would; against a wall, its second face carries the wall's force.
Bead 1 is refused: its loaded face carries the pulse (not a contact force) or the striker's
contact, which the per-contact history does not hold.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from granwave.chain.results import ChainResult


def check_chain_sensors(ids: Sequence[int], n_beads: int, striker: bool = False) -> None:
    """Refuse sensor IDs a chain of ``n_beads`` cannot read (before any work).

    Raises
    ------
    ValueError
        For an ID outside 2..N (the message names it and the range): 1 is the loaded bead,
        N+1 the striker.
    """
    for i in ids:
        if 2 <= i <= n_beads:
            continue
        if i == 1:
            why = ("bead 1 is loaded by the " + ("striker" if striker else "pulse")
                   + ", whose force the per-contact samples do not hold")
        elif i == n_beads + 1 and striker:
            why = f"atom {i} is the striker, not a bead"
        else:
            why = f"the chain has beads 1..{n_beads}"
        raise ValueError(f"--sensors: no sensor bead {i} ({why}); sensor beads are 2..{n_beads}")


def sensor_columns(ids: Sequence[int]) -> list[str]:
    """The columns of ``sensors.csv`` after ``time_s``: ``bead_ID``."""
    return [f"bead_{i}" for i in ids]


def sensor_forces(result: ChainResult, ids: Sequence[int]) -> NDArray[np.float64]:
    """Each sensor bead's reading at every sample (N), shape (samples, len(ids)): the mean of
    the forces of contacts (k-1, k) and (k, k+1); for bead N, the wall's force (sampled with
    them) or 0 for a free end.

    Raises
    ------
    ValueError
        For an ID :func:`check_chain_sensors` refuses, or a bead whose contacts lie outside the
        result's window of force histories.
    """
    n = result.scene.n_beads
    check_chain_sensors(ids, n, result.scene.striker)
    window = result.forces.shape[1]
    out = np.zeros((result.forces.shape[0], len(ids)))
    for col, k in enumerate(ids):
        # contact c (0-based) joins beads c+1 and c+2: bead k's are c = k-2 and k-1
        if min(k - 1, n - 2) >= window:
            raise ValueError(f"bead {k}'s contacts are outside the kept window of {window} "
                             "contacts: run with a window reaching it")
        if k < n:
            right = result.forces[:, k - 1]
        else:
            right = 0.0 if result.wall is None else result.wall.force
        out[:, col] = 0.5 * (result.forces[:, k - 2] + right)
    return out
