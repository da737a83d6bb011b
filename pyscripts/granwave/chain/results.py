"""Results of one chain run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from granwave.chain.scene import ChainScene
from granwave.core.contacts import ContactIndex, ContactResults
from granwave.core.logs import energy_closure, striker_velocity
from granwave.core.streaming import Analysed, analyse_contacts, frames_from_history
from granwave.core.wall import WallRecord


@dataclass
class ChainResult:
    """Results of one chain run.

    Per-contact quantities (peaks, arrivals, the leading pulse, dissipation) are in
    ``contacts``, found by the streaming analysis for every contact of the chain; the force
    history itself is kept only for a window of the first contacts (for figures), so that a
    result's size is set by the chain's length, not by its length times its samples.

    Attributes
    ----------
    scene : ChainScene
        What was run.
    times : ndarray, shape (samples,)
        Sample times of the per-contact output (s).
    forces : ndarray, shape (samples, window)
        Normal force at the first ``window`` contacts (N); contact k (0-based) joins beads k+1
        and k+2. All ``n_beads - 1`` of them unless the run was given a smaller window.
    dissipated : ndarray, shape (n_beads - 1,)
        Energy dissipated in each contact by the end of the run (J).
    contact_x : ndarray, shape (n_beads - 1,)
        Initial position of each contact point along the chain, from the centre of bead 1 (m).
    thermo : dict of str to list of float
        Thermo columns: Time, c_ke, PotEng, v_dissipated, v_work, v_balance.
    lammps_version : int
        LAMMPS version that ran the scene.
    contacts : ContactResults, optional
        The per-contact results; if not given, they are computed from ``forces`` and
        ``dissipated``, which must then cover every contact (e.g. for a synthetic history).
    alpha_max : ndarray, shape (n_beads - 1,), optional
        Largest overlap of each contact (m; as the pair style reports it), read from the
        run's dump as the packing reads it; needed only for ``contacts.csv``
        (:func:`granwave.chain.tables.write_tables`).
    wall : WallRecord, optional
        What the wall measured (a scene with a wall).
    """

    scene: ChainScene
    times: NDArray[np.float64]
    forces: NDArray[np.float64]
    dissipated: NDArray[np.float64]
    contact_x: NDArray[np.float64]
    thermo: dict[str, list[float]]
    lammps_version: int
    contacts: ContactResults = None  # type: ignore[assignment]
    alpha_max: NDArray[np.float64] | None = None
    wall: WallRecord | None = None

    def __post_init__(self) -> None:
        if self.contacts is None:
            self.contacts = self._analyse().contacts
        n = np.asarray(self.contact_x).size
        if len(self.contacts) != n or self.forces.shape[1] > n:
            raise ValueError(f"{len(self.contacts)} contact results and a window of "
                             f"{self.forces.shape[1]} contacts for {n} contacts")
        if self.alpha_max is not None and np.asarray(self.alpha_max).size != n:
            raise ValueError(f"{np.asarray(self.alpha_max).size} alpha_max values for {n} "
                             "contacts")

    def _analyse(self, fraction: float = 0.01) -> Analysed:
        """The streaming analysis of the window (which must hold every contact)."""
        n = np.asarray(self.contact_x).size
        if self.forces.shape[1] != n:
            raise ValueError(f"the force history holds {self.forces.shape[1]} of the {n} "
                             "contacts: this needs the whole history (run with a window of "
                             "every contact)")
        return analyse_contacts(
            lambda: frames_from_history(self.times, self.forces, self.dissipated),
            ContactIndex.chain(n + 1).pairs, fraction=fraction)

    @classmethod
    def from_analysis(cls, scene: ChainScene, analysed: Analysed, contact_x: NDArray[np.float64],
                      thermo: dict[str, list[float]], lammps_version: int,
                      alpha_max: NDArray[np.float64] | None = None,
                      wall: WallRecord | None = None) -> ChainResult:
        """A result from the streaming analysis of a run's dump."""
        c = analysed.contacts
        return cls(scene, analysed.times, analysed.window, c.dissipated, contact_x, thermo,
                   lammps_version, c, alpha_max, wall)

    def peak_forces(self) -> NDArray[np.float64]:
        """Largest force sampled at each contact (N)."""
        return self.contacts.peak

    def reached(self) -> NDArray[np.bool_]:
        """Contacts the wave reached: peak force above 1e-6 of the largest peak.

        Contacts ahead of the wave only carry the rounding-level forces (~1e-15 N) of beads
        placed just touching.
        """
        return self.contacts.reached()

    def arrival_times(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Time at which the leading front reaches each contact (s; NaN if it never did).

        The front has arrived when the force first exceeds ``fraction`` of that contact's peak
        force; the crossing is interpolated linearly between samples. The streaming analysis
        found it at ``contacts.fraction`` (0.01); another fraction needs the whole history.
        """
        if not 0 < fraction < 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        if fraction == self.contacts.fraction:
            return self.contacts.arrival
        return self._analyse(fraction).contacts.arrival

    def leading_velocity(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Leading-wave velocity between adjacent contacts (m/s), length n_beads - 2."""
        dt = np.diff(self.arrival_times(fraction))
        dx = np.diff(self.contact_x)
        out = np.full(dt.shape, np.nan)
        ok = dt > 0
        out[ok] = dx[ok] / dt[ok]
        return out

    def to_arrays(self) -> dict[str, NDArray[np.float64]]:
        """The arrays a sweep stores (:mod:`granwave.core.store`): the sample times, the
        window of force histories, the contact positions and the per-contact results."""
        arrays = {name: np.asarray(getattr(self, name), dtype=np.float64)
                  for name in ("times", "forces", "contact_x")}
        return {**arrays, **self.contacts.to_arrays()}

    @classmethod
    def from_arrays(cls, scene: ChainScene, arrays: dict[str, NDArray[np.float64]],
                    thermo: dict[str, list[float]], lammps_version: int) -> ChainResult:
        """Inverse of :meth:`to_arrays`, with the scene, thermo columns and LAMMPS version."""
        contacts = ContactResults.from_arrays(arrays)
        return cls(scene, arrays["times"], arrays["forces"], contacts.dissipated,
                   arrays["contact_x"], thermo, lammps_version, contacts)

    def energy_closure(self) -> float:
        """Largest |kinetic + pe + dissipated - work| over the run, relative to the final work
        (:func:`granwave.core.logs.energy_closure`)."""
        return energy_closure(self.thermo)

    def striker_rebound_velocity(self) -> float:
        """The striker's final velocity, signed along the load (+x; m/s;
        :func:`granwave.core.logs.striker_velocity`)."""
        return striker_velocity(self.thermo, self.scene.load)


def bead_centres(radii: list[float], gap: float = 0.0) -> NDArray[np.float64]:
    """Initial centres of the beads, bead 1 at 0: ``x(i+1) - x(i) = R(i) + R(i+1) + gap`` (m)."""
    r = np.asarray(radii, dtype=np.float64)
    return np.concatenate([[0.0], np.cumsum(r[:-1] + r[1:] + gap)])


def contact_positions(radii: list[float]) -> NDArray[np.float64]:
    """Contact points of a just-touching chain, measured from the centre of bead 1."""
    r = np.asarray(radii, dtype=np.float64)
    return bead_centres(radii)[:-1] + r[:-1]
