"""Contacts by atom-ID pair, and the per-contact results of a run.

A :class:`ContactIndex` gives every contact a column: a pair of atom IDs ``(i, j)``, ``i < j``.
A scene that knows its contacts in advance (a chain: beads k and k+1) fixes them; one that does
not (a packing) lets the index grow as new pairs touch. :class:`ContactResults` holds what the
streaming analysis (:mod:`granwave.core.streaming`) found for each contact: one value per
contact, never one per contact and sample.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

_SHIFT = np.int64(1) << np.int64(32)


class ContactIndex:
    """Columns of contacts, keyed by their pair of atom IDs (smaller ID first).

    Parameters
    ----------
    pairs : array of int, shape (contacts, 2), optional
        The contacts known in advance, in column order.
    grow : bool
        Whether pairs not known yet get new columns (appended in the order met); if False they
        are left out.
    """

    def __init__(self, pairs: NDArray[np.int64] | None = None, grow: bool = False) -> None:
        p = np.zeros((0, 2), dtype=np.int64) if pairs is None else np.asarray(pairs, np.int64)
        if p.ndim != 2 or p.shape[1] != 2:
            raise ValueError(f"pairs must have shape (contacts, 2), got {p.shape}")
        p = np.sort(p, axis=1)
        if np.unique(_keys(p)).size != p.shape[0]:
            raise ValueError("a contact is listed twice in pairs")
        self.grow = grow
        self._set_pairs(p)

    def _set_pairs(self, pairs: NDArray[np.int64]) -> None:
        self._pairs = pairs
        keys = _keys(pairs)
        self._order = np.argsort(keys, kind="stable")
        self._sorted = keys[self._order]

    @classmethod
    def chain(cls, n_beads: int) -> ContactIndex:
        """The contacts of a chain: column k joins beads k+1 and k+2 (IDs from 1)."""
        ids = np.arange(1, n_beads, dtype=np.int64)
        return cls(np.column_stack([ids, ids + 1]))

    def __len__(self) -> int:
        return int(self._pairs.shape[0])

    @property
    def pairs(self) -> NDArray[np.int64]:
        """Atom IDs of each column's contact, shape (contacts, 2), smaller ID first."""
        return self._pairs

    def columns(self, id1: NDArray[np.float64], id2: NDArray[np.float64]
                ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """Column of each row's pair of atom IDs (rows in either order of the two IDs).

        Returns
        -------
        columns : ndarray of int
            The column of each row that has one.
        rows : ndarray of bool
            Which rows have a column (all of them when the index grows).
        """
        a, b = np.asarray(id1).astype(np.int64), np.asarray(id2).astype(np.int64)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        keys = lo * _SHIFT + hi                         # _keys of the sorted pairs
        if keys.size == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool)
        if self._sorted.size == 0:
            found = np.zeros(keys.size, dtype=bool)
            pos = np.zeros(keys.size, dtype=np.int64)
        else:
            pos = np.minimum(np.searchsorted(self._sorted, keys), self._sorted.size - 1)
            found = self._sorted[pos] == keys
        if self.grow and not np.all(found):
            new, first = np.unique(keys[~found], return_index=True)
            met = np.sort(first)                         # in the order met
            ordered = np.column_stack([lo[~found][met], hi[~found][met]])
            self._set_pairs(np.concatenate([self._pairs, ordered]))
            return self.columns(lo, hi)
        return self._order[pos[found]].astype(np.int64), found


def _keys(pairs: NDArray[np.int64]) -> NDArray[np.int64]:
    """One integer per (smaller ID, larger ID) pair (IDs below 2^31, as LAMMPS' tagint)."""
    return pairs[:, 0] * _SHIFT + pairs[:, 1]


@dataclass
class ContactResults:
    """What the streaming analysis found for each contact (one value per contact).

    Attributes
    ----------
    pairs : ndarray of int, shape (contacts, 2)
        Atom IDs of each contact, smaller first.
    peak : ndarray
        Largest sampled force (N); 0 where the contact never carried force.
    peak_refined : ndarray
        ``peak`` refined by a parabola through the samples either side of it (where the
        three are concave and the maximum is not at either end of the run).
    arrival : ndarray
        Time the force first reached ``fraction`` of ``peak`` (s), interpolated linearly
        between samples; NaN where the wave did not reach the contact.
    fraction : float
        The fraction of the peak that marks the arrival.
    first_peak : ndarray
        Peak of the leading pulse (the first local maximum above 2 % of ``peak``), refined
        as ``peak_refined``; NaN where the contact never carried force.
    separated : ndarray of bool
        Whether the force falls to at most 5 % of the leading peak before rising again.
    overtaken : ndarray of bool
        Whether a later wave brings a force more than 1 % above the leading peak.
    dissipated : ndarray
        Energy dissipated in the contact, as last sampled (J).
    settle_time : float
        The time of the last sample at or before ``settle_at`` of the run (s): the end of the
        cut run that checks whether peaks are final.
    settle_peak, settle_peak_refined, settle_arrival : ndarray
        ``peak``, ``peak_refined`` and ``arrival`` of the run cut at ``settle_time``.
    """

    pairs: NDArray[np.int64]
    peak: NDArray[np.float64]
    peak_refined: NDArray[np.float64]
    arrival: NDArray[np.float64]
    fraction: float
    first_peak: NDArray[np.float64]
    separated: NDArray[np.bool_]
    overtaken: NDArray[np.bool_]
    dissipated: NDArray[np.float64]
    settle_time: float
    settle_peak: NDArray[np.float64]
    settle_peak_refined: NDArray[np.float64]
    settle_arrival: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.peak.size)

    def reached(self) -> NDArray[np.bool_]:
        """Contacts the wave reached: peak force above 1e-6 of the largest peak.

        Contacts ahead of the wave only carry the rounding-level forces (~1e-15 N) of beads
        placed just touching.
        """
        return reached(self.peak)

    def carried_force(self) -> NDArray[np.bool_]:
        """Contacts whose force was ever above zero (the rows of ``contacts.csv``)."""
        return self.peak > 0.0

    def to_arrays(self, prefix: str = "contacts_") -> dict[str, NDArray[np.float64]]:
        """Every field as a float array named ``prefix + field`` (for the sweep store)."""
        return {prefix + f.name: np.asarray(getattr(self, f.name), dtype=np.float64)
                for f in fields(self)}

    @classmethod
    def from_arrays(cls, arrays: dict[str, NDArray[np.float64]], prefix: str = "contacts_",
                    ) -> ContactResults:
        """Inverse of :meth:`to_arrays`."""
        kinds = {"pairs": np.int64, "separated": np.bool_, "overtaken": np.bool_}
        values: dict[str, object] = {}
        for f in fields(cls):
            a = arrays[prefix + f.name]
            if f.name in ("fraction", "settle_time"):
                values[f.name] = float(a)
            else:
                values[f.name] = a.astype(kinds.get(f.name, np.float64))
        return cls(**values)  # type: ignore[arg-type]

    def select(self, columns: slice) -> ContactResults:
        """The results of some contacts only."""
        return ContactResults(**{f.name: (getattr(self, f.name) if f.name in
                                          ("fraction", "settle_time")
                                          else getattr(self, f.name)[columns])
                                 for f in fields(self)})


def reached(peak: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Contacts whose peak force exceeds 1e-6 of the largest (:meth:`ContactResults.reached`)."""
    peak = np.asarray(peak)
    if peak.size == 0:
        return np.zeros(0, dtype=bool)
    return peak > 1e-6 * peak.max()
