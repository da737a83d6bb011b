"""Stored packings (LAMMPS data files of spheres): reading them, checking them, and the
``-var`` settings that ``inputs/packing.in`` needs to load one (``rmax``, ``ylow``,
``load_id``, ``ystrike``, ``data_types``).

Row 0 is defined as in ``inputs/packing.in``: every bead whose lowest point lies within
``rmax/2`` of the lowest point of the packing (``rmax``: its largest radius).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# the gap left between a striker and the bead it meets first, relative to the striker's
# diameter: as packing.in's lattices (gap_rel), just touching without an initial overlap
STRIKER_GAP_REL = 1e-10


@dataclass(frozen=True)
class Layout:
    """What a stored packing holds: the lattices it fits (a single row fits both ``hex`` and
    ``square``) and its beads per row and rows, as :class:`~granwave.packing.scene.PackingScene`
    counts them."""

    lattices: tuple[str, ...]
    across: int
    rows: int


@dataclass(frozen=True)
class StoredPacking:
    """The beads of a LAMMPS data file (atom style sphere), sorted by ID.

    Attributes
    ----------
    ids : ndarray of int
        Atom IDs.
    x, y, z, radius : ndarray
        Centres and radii (m).
    box : tuple of float
        ``(xlo, xhi, ylo, yhi)`` of the data file.
    types : int
        The atom types its header declares (a striker of its own material is the next).
    """

    ids: NDArray[np.int64]
    x: FloatArray
    y: FloatArray
    z: FloatArray
    radius: FloatArray
    box: tuple[float, float, float, float]
    types: int = 1

    @property
    def grains(self) -> int:
        """Number of beads."""
        return int(self.ids.size)

    @property
    def rmax(self) -> float:
        """The largest radius (m)."""
        return float(self.radius.max())

    @property
    def ylow(self) -> float:
        """The lowest point of the packing, min(y - r) (m)."""
        return float(np.min(self.y - self.radius))

    @property
    def ytop(self) -> float:
        """The highest point of the packing, max(y + r) (m): where a top wall touches it."""
        return float(np.max(self.y + self.radius))

    def row0(self) -> NDArray[np.bool_]:
        """Beads of row 0 (as ``inputs/packing.in`` selects them)."""
        return (self.y - self.radius) < (self.ylow + 0.5 * self.rmax)

    @property
    def xload(self) -> float:
        """The load line: the middle of the centres' x range, as packing.in computes it (m)."""
        return (float(self.x.min()) + float(self.x.max())) / 2.0

    def load_bead(self) -> int:
        """ID of the row-0 bead nearest the load line (the left one of two, then the lower ID)."""
        row = np.nonzero(self.row0())[0]
        dx = np.abs(self.x[row] - self.xload)
        order = np.lexsort((self.ids[row], self.x[row], dx))
        return int(self.ids[row[order[0]]])

    def striker_y(self, radius: float | None = None) -> float:
        """Centre y of a striker of ``radius`` (default rmax) on the load line that just
        touches the beads it meets first when it moves along +y (m)."""
        rs = self.rmax if radius is None else float(radius)
        reach = rs + self.radius
        dx = self.x - self.xload
        met = np.abs(dx) < reach
        touch = self.y[met] - np.sqrt(reach[met] ** 2 - dx[met] ** 2)
        return float(touch.min()) - STRIKER_GAP_REL * 2.0 * rs

    def layout(self, radius: float) -> Layout:
        """What the packing is, as :class:`~granwave.packing.scene.PackingScene` names it.

        Equal, touching beads (``a`` one diameter, within ``1e-6 a``) whose centres lie on rows,
        each ``a`` apart along x, are a ``square`` lattice (rows ``a`` apart) or a ``hex`` one (rows
        ``sqrt(3)/2 a`` apart, odd rows shifted by ``a/2``, with ``across`` or ``across - 1``
        beads); one row is either. Anything else is ``random``: ``across`` is the box's width
        in diameters ``2 radius`` (the width :mod:`granwave.packing.prepare` gives it) and
        ``rows`` the grains over that, or ``across`` the grains and one row if that is not a
        whole number.
        """
        lattice = self._lattice()
        if lattice is not None:
            return lattice
        across = max(1, round((self.box[1] - self.box[0]) / (2.0 * radius)))
        if self.grains % across:
            return Layout(("random",), self.grains, 1)
        return Layout(("random",), across, self.grains // across)

    def _lattice(self) -> Layout | None:
        """The lattice the centres lie on, or None."""
        r = self.radius
        if float(r.max() - r.min()) > 1e-9 * float(r.max()):
            return None
        order = np.lexsort((self.x, self.y))
        x, y = self.x[order], self.y[order]
        breaks = np.nonzero(np.diff(y) > 1e-6 * float(r.max()))[0] + 1
        rows = np.split(np.arange(x.size), breaks)
        ys = np.array([y[k[0]] for k in rows])
        spacing = float(np.diff(x[rows[0]]).mean()) if rows[0].size > 1 else None
        gaps = np.diff(ys)
        if spacing is None:                 # one bead per row: a column
            if gaps.size == 0:
                return Layout(("hex", "square"), 1, 1)
            spacing = float(gaps[0])
        tol = 1e-6 * spacing
        if abs(spacing - 2.0 * float(r.max())) > tol:     # a lattice's neighbours touch
            return None
        for k in rows:
            if k.size > 1 and np.abs(np.diff(x[k]) - spacing).max() > tol:
                return None
        counts = [k.size for k in rows]
        if gaps.size == 0:
            return Layout(("hex", "square"), counts[0], 1)
        x0 = x[rows[0][0]]
        starts = np.array([x[k[0]] - x0 for k in rows])
        square = (np.abs(gaps - spacing).max() <= tol and np.abs(starts).max() <= tol
                  and len(set(counts)) == 1)
        if square:
            return Layout(("square",), counts[0], len(rows))
        shift = 0.5 * spacing * (np.arange(len(rows)) % 2)
        odd = set(counts[1::2])
        hexagonal = (np.abs(gaps - math.sqrt(3.0) / 2.0 * spacing).max() <= tol
                     and np.abs(starts - shift).max() <= tol and len(set(counts[::2])) == 1
                     and odd <= {counts[0], counts[0] - 1} and len(odd) == 1)
        if hexagonal:
            return Layout(("hex",), counts[0], len(rows))
        return None

    def overlaps(self) -> tuple[NDArray[np.int64], FloatArray]:
        """Touching pairs (index pairs into the arrays) and their overlaps r_i + r_j - d (m).

        Periodic images are not considered (see :func:`contact_overlaps` for those).
        """
        return contact_overlaps(self.x, self.y, self.radius, None)


def contact_overlaps(x: FloatArray, y: FloatArray, radius: FloatArray,
                     period_x: float | None, gap: float = 0.0,
                     ) -> tuple[NDArray[np.int64], FloatArray]:
    """Pairs of spheres that overlap (index pairs) and their overlaps (m), with x periodic of
    length ``period_x`` if given; with ``gap`` > 0 also the pairs closer than ``gap`` to
    touching (their overlaps then negative, down to -gap)."""
    from scipy.spatial import cKDTree  # noqa: PLC0415  (only here)

    pts = np.column_stack([x, y])
    if period_x is not None:
        pts[:, 0] = np.mod(pts[:, 0], period_x)
        span = float(pts[:, 1].max() - pts[:, 1].min()) + 4.0 * float(radius.max()) + 1.0
        tree = cKDTree(pts - [0.0, pts[:, 1].min()], boxsize=[period_x, span])
    else:
        tree = cKDTree(pts)
    pairs = tree.query_pairs(2.0 * float(radius.max()) + gap, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    dx = x[i] - x[j]
    if period_x is not None:
        dx -= period_x * np.round(dx / period_x)
    d = np.hypot(dx, y[i] - y[j])
    alpha = radius[i] + radius[j] - d
    keep = alpha > -gap
    return pairs[keep], alpha[keep]


def coordination(x: FloatArray, y: FloatArray, radius: FloatArray, period_x: float | None,
                 gap: float) -> tuple[float, float, float]:
    """How well a packing is jammed: its mean coordination z all (2 contacts / grains, a
    contact being a pair closer than ``gap`` to touching, :func:`contact_overlaps`), that of
    the grains left once the rattlers (fewer than 3 contacts) are removed until none is left
    (0 if none is left), and the rattlers' share of the grains."""
    pairs, _ = contact_overlaps(x, y, radius, period_x, gap=gap)
    grains = radius.size
    alive = np.ones(grains, dtype=bool)
    while True:
        keep = alive[pairs[:, 0]] & alive[pairs[:, 1]]
        z = np.bincount(pairs[keep].ravel(), minlength=grains)
        drop = alive & (z < 3)
        if not drop.any():
            break
        alive &= ~drop
    left = int(alive.sum())
    return (2.0 * len(pairs) / grains, 2.0 * int(keep.sum()) / max(1, left),
            1.0 - left / grains)


def read_packing(path: str | os.PathLike[str]) -> StoredPacking:
    """Read a LAMMPS data file of spheres (``Atoms # sphere``: id type diameter density x y z).

    Raises
    ------
    ValueError
        If the file is missing, is not a LAMMPS data file, or does not hold spheres.
    """
    path = os.fspath(path)
    check_packing_file(path)
    with open(path) as fh:
        lines = fh.read().splitlines()
    count = 0
    types = 1
    box: dict[str, tuple[float, float]] = {}
    start = -1
    for k, line in enumerate(lines):
        words = line.split()
        if len(words) == 2 and words[1] == "atoms":
            count = int(words[0])
        elif len(words) == 3 and words[1:] == ["atom", "types"]:
            types = int(words[0])
        elif len(words) == 4 and words[2:] in (["xlo", "xhi"], ["ylo", "yhi"]):
            box[words[2]] = (float(words[0]), float(words[1]))
        elif line.startswith("Atoms"):
            start = k + 1
            break
    rows: list[list[float]] = []
    for line in lines[start:]:
        words = line.split("#")[0].split()
        if not words:
            if rows:
                break
            continue
        rows.append([float(w) for w in words[:7]])
    if len(rows) != count or count == 0:
        raise ValueError(f"{path!r}: the Atoms section holds {len(rows)} beads, the header "
                         f"{count}")
    a = np.array(rows)
    order = np.argsort(a[:, 0], kind="stable")
    a = a[order]
    return StoredPacking(a[:, 0].astype(np.int64), a[:, 4].copy(), a[:, 5].copy(),
                         a[:, 6].copy(), 0.5 * a[:, 2], (*box["xlo"], *box["ylo"]), types)


def check_packing_file(path: str) -> None:
    """A stored packing must exist and be a LAMMPS data file of spheres (``Atoms # sphere``)."""
    if not os.path.isfile(path):
        raise ValueError(f"no packing file {path!r}")
    with open(path, errors="replace") as fh:
        head = fh.read(4096)
        fh.seek(0)
        atoms = next((line for line in fh if line.startswith("Atoms")), None)
    if " atoms" not in head or "xlo xhi" not in head:
        raise ValueError(f"{path!r} is not a LAMMPS data file (no atom count or box bounds in "
                         "its header)")
    if atoms is None or "sphere" not in atoms:
        raise ValueError(f"{path!r} does not hold spheres: a packing is a data file of atom "
                         f"style sphere ('Atoms # sphere', as write_data writes it), its "
                         f"Atoms section is {atoms.strip() if atoms else 'missing'!r}")


def load_variables(packing: StoredPacking, load: str,
                   striker_radius: float | None = None, wall: bool = False) -> dict[str, str]:
    """``-var`` settings of ``inputs/packing.in`` for a data packing: ``rmax``, ``ylow`` and,
    for a bead load, ``load_id`` or, for a striker (of ``striker_radius``, default rmax),
    ``ystrike`` and the atom types the file declares, ``data_types`` (if more than 1); with a
    ``wall``, its highest point ``ytop``."""
    values: dict[str, float | int] = {"rmax": packing.rmax, "ylow": packing.ylow}
    if wall:
        values["ytop"] = packing.ytop
    if load == "bead":
        values["load_id"] = packing.load_bead()
    elif load == "striker":
        values["ystrike"] = packing.striker_y(striker_radius)
        if packing.types > 1:
            values["data_types"] = packing.types
    return {k: repr(v) if isinstance(v, float) else str(v) for k, v in values.items()}

