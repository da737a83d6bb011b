"""What a packing run shows: where its contacts are, and how the wave crossed them.

Everything here is computed from a :class:`~granwave.packing.results.PackingResult` (the initial
positions of the beads and one value per contact) and needs no dump:

- :func:`impact_of` finds where the load acts, from what LAMMPS loaded: the loaded bead of a
  ``bead`` load, the striker's line on row 0, the line of row 0 for a ``row`` load;
- :func:`contact_map` places each contact at the midpoint of its two beads (initial positions:
  the beads move by less than an overlap, ~1e-4 d) with its distance and angle from the impact;
- :func:`by_direction` groups contacts into angle bins; :func:`front_speeds` fits distance
  against arrival time in each bin, over the whole bin and in bands of distance (the front
  slows as the pulse spreads and decays, so one speed per direction is not the whole story);
- :func:`energy_balance` gives the thermo columns as an energy budget.

Angles are degrees from +x, measured at the impact point; a load along +y sees the packing in
[0, 180] and its mirror line at 90. In a hexagonal lattice with rows along x the lines of
touching beads through a bead run at 0, 60 and 120 degrees; 30, 90 and 150 lie between them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from granwave.core.wall import wall_energy
from granwave.packing.results import Loaded, PackingResult

FloatArray = NDArray[np.float64]

# the angle bins of figures and summaries: every 30 degrees across the half-plane of a +y load
DIRECTIONS = (0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0)
HALF_WIDTH = 15.0


@dataclass(frozen=True)
class Impact:
    """Where the load acts.

    Attributes
    ----------
    x, y : float
        The impact point (m): the loaded bead's centre; for a striker its x on row 0's mean y;
        for a row load (and none) the middle of row 0.
    line : bool
        A ``row`` load: the load acts on the whole of row 0, and distance is measured along +y
        from its centre line (every contact then lies at 90 degrees).
    bead : int
        ID of the loaded bead (``bead`` load), else 0.
    """

    x: float
    y: float
    line: bool = False
    bead: int = 0

    def distance_angle(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Distance (m) and angle (degrees from +x, in (-180, 180]) of points from the impact."""
        dx, dy = np.asarray(x) - self.x, np.asarray(y) - self.y
        if self.line:
            return dy, np.full(dy.shape, 90.0)
        return np.hypot(dx, dy), np.degrees(np.arctan2(dy, dx))


def impact_of(load: str, loaded: Loaded) -> Impact:
    """The impact of a ``load`` (bead, row, striker or none) on what LAMMPS loaded.

    A bead load acts at its bead's centre; a row load along row 0's centre line (distances
    along +y from its mean y); a striker at the striker's x on row 0's mean y; no load at the
    middle of row 0.
    """
    y0 = float(np.mean(loaded.row0_y))
    if load in ("bead", "striker") and loaded.ids.size != 1:
        raise ValueError(f"a {load} load acts on one atom, but LAMMPS loaded "
                         f"{loaded.ids.size}: {loaded.ids.tolist()[:10]}")
    if load == "bead":
        return Impact(float(loaded.x[0]), float(loaded.y[0]), bead=int(loaded.ids[0]))
    if load == "striker":
        return Impact(float(loaded.x[0]), y0)
    x0 = 0.5 * float(np.min(loaded.row0_x) + np.max(loaded.row0_x))
    return Impact(x0, y0, line=load == "row")


@dataclass(frozen=True)
class ContactMap:
    """Every contact of a run that carried force, placed in the packing.

    Attributes
    ----------
    id1, id2 : ndarray of int
        Atom IDs of each contact.
    x, y : ndarray
        Midpoint of the two beads' initial centres (m).
    x1, y1, x2, y2 : ndarray
        The two beads' initial centres (m), e.g. to draw the contact as a segment.
    distance, angle : ndarray
        From the impact (m; degrees from +x).
    peak, arrival, dissipated, alpha_max : ndarray
        Per contact: largest force (N), arrival of the wave (s, 1 % of the peak; NaN if not
        reached), energy dissipated (J), largest overlap (m).
    reached : ndarray of bool
        Contacts the wave reached (peak above 1e-6 of the largest; the others only carry the
        round-off forces of beads placed just touching).
    impact : Impact
        Where the load acts.
    diameter : float
        Mean bead diameter of the packing (m).
    """

    id1: NDArray[np.int64]
    id2: NDArray[np.int64]
    x: FloatArray
    y: FloatArray
    x1: FloatArray
    y1: FloatArray
    x2: FloatArray
    y2: FloatArray
    distance: FloatArray
    angle: FloatArray
    peak: FloatArray
    arrival: FloatArray
    dissipated: FloatArray
    alpha_max: FloatArray
    reached: NDArray[np.bool_]
    impact: Impact
    diameter: float

    def __len__(self) -> int:
        return int(self.peak.size)

    def select(self, mask: NDArray[np.bool_]) -> ContactMap:
        """The contacts where ``mask`` holds."""
        values = {name: getattr(self, name)[mask] for name in self.__dataclass_fields__
                  if name not in ("impact", "diameter")}
        return ContactMap(**values, impact=self.impact, diameter=self.diameter)


def contact_map(result: PackingResult) -> ContactMap:
    """Place the contacts of ``result`` that carried force (those of ``contacts.csv``).

    Contacts with a bead outside the initial packing (a striker) are left out: they have no
    initial position.
    """
    atoms, c = result.atoms, result.contacts
    ids = atoms["id"].astype(np.int64)
    order = np.argsort(ids)
    keep = result.carried_force()
    pairs = c.pairs[keep]
    where = np.searchsorted(ids, pairs, sorter=order)
    where = np.minimum(where, ids.size - 1)
    rows = order[where]
    known = np.all(ids[rows] == pairs, axis=1)
    rows, pairs = rows[known], pairs[known]
    x1, x2 = atoms["x"][rows[:, 0]], atoms["x"][rows[:, 1]]
    y1, y2 = atoms["y"][rows[:, 0]], atoms["y"][rows[:, 1]]
    x, y = 0.5 * (x1 + x2), 0.5 * (y1 + y2)
    impact = impact_of(result.scene.load, result.loaded)
    distance, angle = impact.distance_angle(x, y)
    sel = np.nonzero(keep)[0][known]
    return ContactMap(pairs[:, 0], pairs[:, 1], x, y, x1, y1, x2, y2, distance, angle,
                      c.peak[sel], c.arrival[sel], c.dissipated[sel], result.alpha_max[sel],
                      c.reached()[sel], impact, 2.0 * float(np.mean(atoms["radius"])))


def angle_gap(angle: FloatArray, centre: float) -> FloatArray:
    """|angle - centre| in degrees, the short way round the circle."""
    return np.abs((np.asarray(angle) - centre + 180.0) % 360.0 - 180.0)


def by_direction(cmap: ContactMap, centres: Sequence[float] = DIRECTIONS,
                 half_width: float = HALF_WIDTH) -> dict[float, ContactMap]:
    """The reached contacts within ``half_width`` degrees of each centre, by centre.

    A contact may fall into two bins if they overlap. A contact at the impact itself (nearer
    than 1e-3 of the farthest contact; its angle means nothing) belongs to every bin.
    """
    if not 0 < half_width <= 180:
        raise ValueError(f"half_width must be in (0, 180] degrees, got {half_width}")
    near = cmap.distance < 1e-3 * np.max(cmap.distance, initial=0.0)
    return {float(c): cmap.select(cmap.reached & ((angle_gap(cmap.angle, c) <= half_width)
                                                  | near))
            for c in centres}


@dataclass(frozen=True)
class FrontSpeed:
    """The wave front along one direction.

    Attributes
    ----------
    direction : float
        Centre of the angle bin (degrees).
    speed : float
        Slope of distance against arrival time over the whole bin (m/s): the Theil-Sen
        estimate (the median of the slopes between pairs of contacts), which a few contacts
        reached late by a trailing wave do not pull; NaN with fewer than 3 contacts.
    intercept : float
        Distance at time zero of that fit (m).
    contacts : int
        Contacts in the fit.
    band_distance, band_speed : ndarray
        The same slope in consecutive bands of distance (their middles, m; m/s): how the speed
        changes along the way.
    reach : float
        Farthest contact in the fit (m).
    """

    direction: float
    speed: float
    intercept: float
    contacts: int
    band_distance: FloatArray
    band_speed: FloatArray
    reach: float


# the most contacts one Theil-Sen fit takes (it holds all n^2/2 pairwise slopes); more are
# thinned evenly in distance
MAX_FIT_POINTS = 2000


def _slope(t: FloatArray, r: FloatArray) -> tuple[float, float]:
    """Theil-Sen r = a + v t; (v, a), NaN with fewer than 3 points or no spread in t."""
    from scipy.stats import theilslopes  # noqa: PLC0415

    if t.size < 3 or np.ptp(t) <= 0:
        return float("nan"), float("nan")
    if t.size > MAX_FIT_POINTS:
        keep = np.argsort(r)[np.linspace(0, t.size - 1, MAX_FIT_POINTS).astype(int)]
        t, r = t[keep], r[keep]
    fit = theilslopes(r, t)
    return float(fit[0]), float(fit[1])


def front_speed(cmap: ContactMap, direction: float, band: float, start: float = 0.0,
                until: float = np.inf) -> FrontSpeed:
    """Fit distance against arrival time of the contacts of one bin (:func:`by_direction`).

    Parameters
    ----------
    cmap : ContactMap
        The bin's contacts.
    direction : float
        Its centre (degrees), for the record.
    band : float
        Width of the distance bands of the local speeds (m).
    start : float
        Contacts nearer than this are left out (m): near the impact the front is still being
        formed by the pulse.
    until : float
        Contacts reached later than this are left out (s): at the end of a run a contact's
        force may still be rising, so that its peak, and 1 % of it, are not yet known.
    """
    ok = np.isfinite(cmap.arrival) & (cmap.distance >= start) & (cmap.arrival <= until)
    t, r = cmap.arrival[ok], cmap.distance[ok]
    speed, intercept = _slope(t, r)
    mids, speeds = [], []
    if r.size:
        edges = np.arange(start, r.max() + band, band)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            inside = (r >= lo) & (r < hi)
            v, _ = _slope(t[inside], r[inside])
            if np.isfinite(v):
                mids.append(0.5 * (lo + hi))
                speeds.append(v)
    return FrontSpeed(float(direction), speed, intercept, int(r.size), np.array(mids),
                      np.array(speeds), float(r.max()) if r.size else float("nan"))


# the end of a run whose arrivals front_speeds leaves out (a fraction of the run)
LATE = 0.1


def front_speeds(cmap: ContactMap, t_end: float, centres: Sequence[float] = DIRECTIONS,
                 half_width: float = HALF_WIDTH, band: float | None = None,
                 start: float | None = None) -> list[FrontSpeed]:
    """:func:`front_speed` of each angle bin, for a run that ended at ``t_end`` (s).

    ``band`` defaults to 4 bead diameters and ``start`` to 2 (the first two contacts along a
    lattice line, where the pulse is still forming the front); arrivals in the last
    :data:`LATE` of the run are left out.
    """
    d = cmap.diameter
    band = 4.0 * d if band is None else band
    start = 2.0 * d if start is None else start
    until = (1.0 - LATE) * t_end
    return [front_speed(sub, c, band, start, until)
            for c, sub in by_direction(cmap, centres, half_width).items()]


@dataclass(frozen=True)
class EnergyBalance:
    """The energy budget of a run, from its thermo (J against s).

    ``closure`` is the largest |kinetic + potential + dissipated + wall - work| over the run,
    divided by the final work; ``wall`` is the energy a wall's contacts store and dissipated
    (zero without a wall).
    """

    time: FloatArray
    kinetic: FloatArray
    potential: FloatArray
    dissipated: FloatArray
    work: FloatArray
    balance: FloatArray
    closure: float
    wall: FloatArray


def energy_balance(result: PackingResult) -> EnergyBalance:
    """The energy budget of ``result``."""
    th = {k: np.asarray(v, dtype=float) for k, v in result.thermo.items()}
    return EnergyBalance(th["Time"], th["c_ke"], th["PotEng"], th["v_dissipated"],
                         th["v_work"], th["v_balance"], result.energy_closure(),
                         wall_energy(result.thermo))


def summary(result: PackingResult, centres: Sequence[float] = DIRECTIONS,
            half_width: float = HALF_WIDTH) -> dict[str, object]:
    """Front speeds by direction, dissipation and energy closure, as plain data.

    ``dissipated_J`` is the run's total (the thermo sum, summary.json's ``dissipated``);
    ``dissipated_in_packing_J`` the sum over the contacts between beads of the packing (a
    striker's contacts left out).
    """
    cmap = contact_map(result)
    fronts = front_speeds(cmap, result.scene.t_end, centres, half_width)
    e = energy_balance(result)
    return {
        "impact": {"x": cmap.impact.x, "y": cmap.impact.y, "bead": cmap.impact.bead,
                   "line": cmap.impact.line},
        "contacts_reached": int(cmap.reached.sum()),
        "front_speed_m_per_s": {f"{f.direction:g}": f.speed for f in fronts},
        "front_contacts": {f"{f.direction:g}": f.contacts for f in fronts},
        "dissipated_J": float(e.dissipated[-1]),
        "dissipated_in_packing_J": float(cmap.dissipated[np.isfinite(cmap.dissipated)].sum()),
        "largest_peak_force_N": float(cmap.peak.max()) if len(cmap) else 0.0,
        "energy_closure": e.closure,
    }
