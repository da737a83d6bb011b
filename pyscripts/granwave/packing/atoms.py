"""Per-atom fields of a packing run (speed, kinetic energy, the front), read with MDAnalysis.

``PackingScene(atoms_every=N)`` makes ``inputs/packing.in`` write ``lammps/atoms.dump``: a
standard ``dump custom`` with ``id x y z vx vy radius`` every N steps (sorted by id), which
OVITO and MDAnalysis open as it is. :func:`open_atoms` opens it as an MDAnalysis ``Universe``
and the analyses here are ``MDAnalysis.analysis.base.AnalysisBase`` subclasses.

Two things of MDAnalysis' LAMMPS dump reader matter: it stores positions in float32 and shifts
them so that the box starts at zero. The analyses therefore never use ``ts.positions``: the
columns ``x``, ``y``, ``vx``, ``vy`` and ``radius`` are read as ``additional_columns`` (float64,
in the file's own coordinates, so they line up with ``atoms.csv`` and the contact map).
Velocities are not read by MDAnalysis itself either (it wants vx, vy and vz, and a planar dump
has no vz).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import MDAnalysis as mda
import numpy as np
from MDAnalysis.analysis.base import AnalysisBase
from numpy.typing import NDArray

from granwave.packing.analysis import DIRECTIONS, HALF_WIDTH, Impact, angle_gap

FloatArray = NDArray[np.float64]

# the float64 columns every analysis reads (see the module docstring)
COLUMNS = ("x", "y", "vx", "vy", "radius")


def open_atoms(path: str | Path, dt: float) -> mda.Universe:
    """Open a per-atom dump of ``inputs/packing.in`` (``id x y z vx vy radius``).

    ``dt`` is the run's time step (s); MDAnalysis' own ``ts.time`` is then in ps, as it wants.
    Its guesses about a dump without masses or types (masses 1, type 1) are silenced: the
    analyses take masses from the radius and times from the step.
    """
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Guessed all Masses", category=UserWarning)
        warnings.filterwarnings("ignore", message="Set all atom types", category=UserWarning)
        universe = mda.Universe(str(path), format="LAMMPSDUMP",
                                additional_columns=list(COLUMNS), dt=dt * 1e12)
    missing = [c for c in COLUMNS if c not in universe.trajectory.ts.data]
    if missing:
        raise ValueError(f"{path}: no column(s) {missing} (expected id x y z vx vy radius)")
    return universe


def _step(ts: object) -> int:
    return int(ts.data["step"])  # type: ignore[attr-defined]


class AtomFields(AnalysisBase):
    """Kinetic energy, largest speed and the wave front by direction, frame by frame.

    The front along a direction is the farthest bead, within ``half_width`` degrees of it as
    seen from the impact, whose speed exceeds ``threshold``.

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`open_atoms`.
    density : float
        Bead density (kg/m^3): masses are 4/3 pi r^3 density, as ``set density`` gives.
    dt : float
        Time step of the run (s): a frame's time is its step times ``dt``.
    impact : Impact
        Where the load acts (:func:`granwave.packing.analysis.impact_of`).
    threshold : float
        Speed that marks a bead as moving (m/s).
    directions, half_width : sequence of float, float
        Angle bins of the front (degrees).

    Results
    -------
    time, kinetic, max_speed : ndarray, shape (frames,)
        s, J (translational, as ``compute ke``), m/s.
    front : ndarray, shape (frames, directions)
        Distance of the front from the impact (m); NaN where no bead of the bin moves.
    moving : ndarray of int, shape (frames,)
        Beads above the threshold.
    """

    def __init__(self, universe: mda.Universe, density: float, dt: float, impact: Impact,
                 threshold: float, directions: Sequence[float] = DIRECTIONS,
                 half_width: float = HALF_WIDTH, **kwargs: object) -> None:
        super().__init__(universe.trajectory, **kwargs)
        for name, value in (("density", density), ("dt", dt), ("threshold", threshold),
                            ("half_width", half_width)):
            if not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        self.density, self.dt, self.impact = density, dt, impact
        self.threshold = threshold
        self.directions = np.asarray(directions, dtype=float)
        self.half_width = half_width

    def _prepare(self) -> None:
        n = self.n_frames
        self.results.time = np.zeros(n)
        self.results.kinetic = np.zeros(n)
        self.results.max_speed = np.zeros(n)
        self.results.moving = np.zeros(n, dtype=int)
        self.results.front = np.full((n, self.directions.size), np.nan)

    def _single_frame(self) -> None:
        i, data = self._frame_index, self._ts.data
        speed2 = data["vx"] ** 2 + data["vy"] ** 2
        mass = 4.0 / 3.0 * np.pi * data["radius"] ** 3 * self.density
        self.results.time[i] = _step(self._ts) * self.dt
        self.results.kinetic[i] = 0.5 * float(np.sum(mass * speed2))
        speed = np.sqrt(speed2)
        self.results.max_speed[i] = float(speed.max(initial=0.0))
        moving = speed > self.threshold
        self.results.moving[i] = int(moving.sum())
        if not moving.any():
            return
        distance, angle = self.impact.distance_angle(data["x"][moving], data["y"][moving])
        for k, centre in enumerate(self.directions):
            inside = angle_gap(angle, centre) <= self.half_width
            if inside.any():
                self.results.front[i, k] = float(distance[inside].max())


class Snapshots(AnalysisBase):
    """Positions and speeds of every bead at chosen frames, for pictures.

    Run it with ``frames=[...]`` (or ``step``) to keep only those; values are stored in
    float32 (pictures need no more), positions in the file's own coordinates.

    Results
    -------
    time : ndarray, shape (frames,)
        s.
    x, y, speed, radius : ndarray, shape (frames, atoms)
        m, m, m/s, m.
    """

    def __init__(self, universe: mda.Universe, dt: float, **kwargs: object) -> None:
        super().__init__(universe.trajectory, **kwargs)
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.dt = dt
        self.n_atoms = universe.atoms.n_atoms

    def _prepare(self) -> None:
        shape = (self.n_frames, self.n_atoms)
        self.results.time = np.zeros(self.n_frames)
        for name in ("x", "y", "speed", "radius"):
            self.results[name] = np.zeros(shape, dtype=np.float32)

    def _single_frame(self) -> None:
        i, data = self._frame_index, self._ts.data
        self.results.time[i] = _step(self._ts) * self.dt
        self.results.x[i] = data["x"]
        self.results.y[i] = data["y"]
        self.results.radius[i] = data["radius"]
        self.results.speed[i] = np.hypot(data["vx"], data["vy"])


def reference_speed(P: float | None, T: float | None, v: float | None, mass: float) -> float:
    """A speed scale of the load (m/s): the striker's speed, or the pulse's impulse over the
    loaded bead's mass (2 P T / pi / m), the speed the bead would take alone."""
    if v is not None:
        return float(v)
    if P is None or T is None:
        raise ValueError("need a striker speed v or a pulse P, T")
    return 2.0 * P * T / np.pi / mass


def evenly(n_frames: int, count: int) -> list[int]:
    """``count`` frame indices spread evenly over ``n_frames`` (the last included)."""
    if n_frames < 1 or count < 1:
        return []
    return sorted({int(round(k)) for k in np.linspace(0, n_frames - 1, min(count, n_frames))})
