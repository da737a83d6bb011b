"""Results of one chain run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from granwave.chain.scene import ChainScene


@dataclass
class ChainResult:
    """Results of one chain run.

    Attributes
    ----------
    scene : ChainScene
        What was run.
    times : ndarray, shape (samples,)
        Sample times of the per-contact output (s).
    forces : ndarray, shape (samples, n_beads - 1)
        Normal force at each contact (N); contact k (0-based) joins beads k+1 and k+2.
    dissipated : ndarray, shape (n_beads - 1,)
        Energy dissipated in each contact by the end of the run (J).
    contact_x : ndarray, shape (n_beads - 1,)
        Initial position of each contact point along the chain, from the centre of bead 1 (m).
    thermo : dict of str to list of float
        Thermo columns: Time, c_ke, PotEng, v_dissipated, v_work, v_balance.
    lammps_version : int
        LAMMPS version that ran the scene.
    """

    scene: ChainScene
    times: NDArray[np.float64]
    forces: NDArray[np.float64]
    dissipated: NDArray[np.float64]
    contact_x: NDArray[np.float64]
    thermo: dict[str, list[float]]
    lammps_version: int

    def peak_forces(self) -> NDArray[np.float64]:
        """Largest force seen at each contact (N)."""
        return self.forces.max(axis=0)

    def reached(self) -> NDArray[np.bool_]:
        """Contacts the wave reached: peak force above 1e-6 of the largest peak.

        Contacts ahead of the wave only carry the rounding-level forces (~1e-15 N) of beads
        placed just touching.
        """
        peak = self.peak_forces()
        return peak > 1e-6 * peak.max()

    def arrival_times(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Time at which the leading front reaches each contact (s; NaN if it never did).

        The front has arrived when the force first exceeds ``fraction`` of that contact's peak
        force; the crossing is interpolated linearly between samples.
        """
        if not 0 < fraction < 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        out = np.full(self.forces.shape[1], np.nan)
        peak = self.peak_forces()
        reached = self.reached()
        for k in range(self.forces.shape[1]):
            if not reached[k]:
                continue
            level = fraction * peak[k]
            above = np.nonzero(self.forces[:, k] >= level)[0]
            j = int(above[0])
            if j == 0:
                out[k] = self.times[0]
                continue
            f0, f1 = self.forces[j - 1, k], self.forces[j, k]
            t0, t1 = self.times[j - 1], self.times[j]
            out[k] = t0 + (level - f0) / (f1 - f0) * (t1 - t0)
        return out

    def leading_velocity(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Leading-wave velocity between adjacent contacts (m/s), length n_beads - 2."""
        dt = np.diff(self.arrival_times(fraction))
        dx = np.diff(self.contact_x)
        out = np.full(dt.shape, np.nan)
        ok = dt > 0
        out[ok] = dx[ok] / dt[ok]
        return out

    def to_arrays(self) -> dict[str, NDArray[np.float64]]:
        """The arrays a sweep stores (:mod:`granwave.core.store`)."""
        return {name: np.asarray(getattr(self, name), dtype=np.float64)
                for name in ("times", "forces", "dissipated", "contact_x")}

    @classmethod
    def from_arrays(cls, scene: ChainScene, arrays: dict[str, NDArray[np.float64]],
                    thermo: dict[str, list[float]], lammps_version: int) -> ChainResult:
        """Inverse of :meth:`to_arrays`, with the scene, thermo columns and LAMMPS version."""
        return cls(scene, arrays["times"], arrays["forces"], arrays["dissipated"],
                   arrays["contact_x"], thermo, lammps_version)

    def energy_closure(self) -> float:
        """Largest |kinetic + pe + dissipated - work| over the run, relative to the final work."""
        work = np.asarray(self.thermo["v_work"])
        return float(np.max(np.abs(self.thermo["v_balance"])) / work[-1])


def contact_positions(radii: list[float]) -> NDArray[np.float64]:
    """Contact points of a just-touching chain, measured from the centre of bead 1."""
    r = np.asarray(radii)
    centres = np.concatenate([[0.0], np.cumsum(r[:-1] + r[1:])])
    return centres[:-1] + r[:-1]


