"""A contact's peak: when it has yielded, when its peak is final, and where a run's largest
overlaps are read. The one definition of each, for the calibration, the benchmarks and the tests.

- **Yielded**: its largest overlap exceeds alpha_y (Eq. 2) of its R*: it left the Hertz branch.
  Only then is LAMMPS' ``alpha_max`` (p2 of the per-contact dump) the running maximum of the
  overlap, updated at every step; a contact that never yielded reports its current overlap.
- **Final**: the largest overlap it reached by :data:`FINAL_BEFORE` ``t_end`` is its largest of
  the whole run (and it touched): later waves did not raise it, so a longer run would not move
  it either.
- **Compared**: yielded and final; the contacts whose peak forces the time-step studies and the
  calibration compare between runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames
from granwave.core.law import ContactLaw
from granwave.core.samples import SampleFrames, read_samples
from granwave.core.streaming import LargestOverlap

# a contact's peak is final when its alpha_max at this fraction of t_end is its last one
FINAL_BEFORE = 0.8


@dataclass(frozen=True)
class Peaks:
    """The peaks of one run, per contact.

    Attributes
    ----------
    pairs : ndarray of int, shape (contacts, 2)
        Atom IDs of each contact (either order).
    force : ndarray, shape (contacts,)
        Its peak force (N), from its largest overlap through the law (:func:`peak_force`).
    final : ndarray of bool, shape (contacts,)
        Whether to compare it: yielded, with a final peak (:func:`compared`).
    rstar : ndarray, shape (contacts,)
        Its reduced radius R* (m).
    """

    pairs: NDArray[np.int64]
    force: NDArray[np.float64]
    final: NDArray[np.bool_]
    rstar: NDArray[np.float64]


def peak_force(law: ContactLaw, rstar: float, alpha_max: float) -> float:
    """Largest force a contact carried, given the largest overlap it reached.

    ``sup F_load(a)`` for ``0 <= a <= alpha_max``: the loading force at ``alpha_max``, or, for
    the printed PAG law, whose force drops by 1.6 % at the area-law switch ``a0 alpha_y``, the
    force just below the switch if ``alpha_max`` lies beyond it and that force is larger.
    """
    if not alpha_max > 0:
        return 0.0
    top = float(law.loading_force(rstar, alpha_max)[0])
    if law.model == "pag":
        switch = law.area_switch() * law.alpha_y(rstar)
        if alpha_max > switch:
            below = float(law.loading_force(rstar, np.nextafter(switch, 0.0))[0])
            top = max(top, below)
    return top


def peak_forces(law: ContactLaw, rstar: ArrayLike, alpha_max: ArrayLike) -> NDArray[np.float64]:
    """:func:`peak_force` of each contact (N)."""
    return np.array([peak_force(law, float(r), float(a))
                     for r, a in zip(np.ravel(rstar), np.ravel(alpha_max), strict=True)])


def yielded(law: ContactLaw, rstar: ArrayLike, alpha_max: ArrayLike) -> NDArray[np.bool_]:
    """Whether each contact yielded: its largest overlap exceeds its alpha_y (Eq. 2)."""
    return np.array([float(a) > law.alpha_y(float(r))
                     for r, a in zip(np.ravel(rstar), np.ravel(alpha_max), strict=True)],
                    dtype=bool)


def final(early: ArrayLike, last: ArrayLike) -> NDArray[np.bool_]:
    """Whether each contact's peak is final: the largest overlap it reached by
    ``FINAL_BEFORE * t_end`` (``early``) is its largest of the run (``last``), and it touched."""
    early, last = np.asarray(early, dtype=float), np.asarray(last, dtype=float)
    return (early >= last) & (last > 0)


def final_alpha_max(source: str | Path, index: ContactIndex, dt: float, t_end: float
                    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The largest alpha_max of each contact of ``index`` over a run's per-contact samples (0
    if never listed), and whether its peak is :func:`final` (one pass over the samples).

    ``source`` is a per-contact dump, or a run's directory holding its in-process samples
    (:mod:`granwave.core.samples`).
    """
    frames = (SampleFrames(read_samples(Path(source)), index, dt) if Path(source).is_dir()
              else contact_frames(source, index, dt))
    seen = LargestOverlap(len(index), until=FINAL_BEFORE * t_end).run(frames)
    last = np.asarray(seen["alpha_max"])
    return last, final(np.asarray(seen["alpha_max_until"]), last)


def history_alpha_max(times: ArrayLike, alpha_max: ArrayLike, t_end: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """As :func:`final_alpha_max`, for a running maximum sampled at ``times`` (shape (steps,
    contacts), e.g. the reference solver's ``alpha_max``)."""
    t, am = np.asarray(times, dtype=float), np.asarray(alpha_max, dtype=float)
    upto = int(np.searchsorted(t, FINAL_BEFORE * t_end, side="right"))
    early = am[upto - 1] if upto > 0 else np.zeros(am.shape[1])
    return am[-1], final(early, am[-1])


def compared(law: ContactLaw | Sequence[ContactLaw], pairs: NDArray[np.int64],
             rstar: ArrayLike, alpha_max: ArrayLike, settled: NDArray[np.bool_]) -> Peaks:
    """The :class:`Peaks` of contacts with these largest overlaps, compared where they
    :func:`yielded` and their peak is ``settled`` (:func:`final`); ``law`` is every contact's,
    or one per contact (beads of more than one kind)."""
    r = np.asarray(rstar, dtype=float)
    a = np.asarray(alpha_max, dtype=float)
    if isinstance(law, ContactLaw):
        forces, done = peak_forces(law, r, a), yielded(law, r, a)
    else:
        forces = np.array([peak_force(k, float(ri), float(ai))
                           for k, ri, ai in zip(law, r, a, strict=True)])
        done = np.array([float(ai) > k.alpha_y(float(ri))
                         for k, ri, ai in zip(law, r, a, strict=True)], dtype=bool)
    return Peaks(np.asarray(pairs), forces, done & np.asarray(settled, dtype=bool), r)
