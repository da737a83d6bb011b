"""A plane wave across a periodic strip of a lattice, as the 1-D chain of its rows.

A hexagonal or square lattice periodic across (x), every bead of row 0 pushed along +y by the
same half-sine (``PackingScene(periodic_across=True, load="row")``), moves as its rows: by
symmetry every bead of a row has the same motion, along y only, and no two beads of one row
ever touch (they stay ``a`` apart). So the strip is the chain of the reference solver
(:mod:`granwave.chain.reference`) with one bead per row, whose contacts are those a bead has
with the next row, offset by ``s`` across and ``h`` along the wave (:class:`RowGeometry`):

========  ===============  ===============  ===
lattice   s                h                z
========  ===============  ===============  ===
hex       a / 2            sqrt(3) / 2 a    2
square    0                a                1
========  ===============  ===============  ===

with ``a = (1 + gap_rel) d`` the lattice constant of ``inputs/packing.in`` (neighbours just
over a diameter apart; ``gap_rel`` read from the installed input) and ``d = 2 R``.

>>> from granwave.packing import PackingScene
>>> scene = PackingScene(lattice="hex", periodic_across=True, across=4, rows=20, load="row")
>>> ref = solve_strip(scene, t_end=40e-6)
>>> am = ref.alpha_max[-1]      # largest overlap per row pair k (rows k and k + 1)
>>> bool(am[0] > am[1] > 0)
True
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from granwave.chain.reference import (
    DEFAULT_RTOL,
    ChainModel,
    ReferenceResult,
    RowGeometry,
    input_gap_rel,
    solve_chain,
)
from granwave.packing.results import PackingResult
from granwave.packing.scene import PackingScene

FloatArray = NDArray[np.float64]

# contacts of a bead with the next row
CONTACTS_PER_BEAD = {"hex": 2, "square": 1}


def lattice_constant(scene: PackingScene) -> float:
    """Distance of lattice neighbours, ``(1 + gap_rel) 2 R``, as ``inputs/packing.in`` sets it."""
    return 2.0 * scene.radius * (1.0 + input_gap_rel("packing.in"))


def strip_geometry(scene: PackingScene, small_strain: bool = False) -> RowGeometry:
    """The contacts between two rows of a strip (see the module docstring).

    Parameters
    ----------
    scene : PackingScene
        A hex or square lattice, periodic across, loaded on row 0.
    small_strain : bool
        The linearised mapping (contact angle frozen), to compare with.
    """
    check_strip(scene)
    a = lattice_constant(scene)
    d = 2.0 * scene.radius
    if scene.lattice == "hex":
        return RowGeometry(s=0.5 * a, h=0.5 * math.sqrt(3.0) * a, d=d, z=2,
                           small_strain=small_strain)
    return RowGeometry(s=0.0, h=a, d=d, z=1, small_strain=small_strain)


def check_strip(scene: PackingScene) -> None:
    """A ValueError unless ``scene`` is a strip that the chain of rows describes exactly."""
    problems = []
    if scene.lattice not in CONTACTS_PER_BEAD:
        problems.append(f"a hex or square lattice (got {scene.lattice!r})")
    if scene.packing is not None:
        problems.append(f"the lattice built by the input (got packing={scene.packing!r})")
    if not scene.periodic_across:
        problems.append("periodic_across=True (free sides break the symmetry)")
    if scene.load != "row":
        problems.append(f"load 'row' (got {scene.load!r})")
    if problems:
        raise ValueError("a plane wave across a strip needs " + "; ".join(problems))


def strip_model(scene: PackingScene, small_strain: bool = False) -> ChainModel:
    """The chain of rows of a strip: one bead per row, its contacts with the next row.

    Masses are the beads' (``4/3 pi R^3 rho``), R* = R/2, the scene's law, and the half-sine
    ``P sin(pi t / T)`` on the bead of row 0 (every bead of row 0 gets it in LAMMPS).
    """
    geometry = strip_geometry(scene, small_strain)
    assert scene.P is not None and scene.T is not None
    return ChainModel(masses=scene.material.bead_mass(np.full(scene.rows, scene.radius)),
                      rstar=np.full(scene.rows - 1, 0.5 * scene.radius), law=scene.law(),
                      P=float(scene.P), T=float(scene.T), geometry=geometry)


def solve_strip(scene: PackingScene, t_end: float | None = None, rtol: float = DEFAULT_RTOL,
                small_strain: bool = False) -> ReferenceResult:
    """Reference solution of a strip, per row (its ``dt`` is ignored).

    Returns
    -------
    ReferenceResult
        Contact k joins rows k and k + 1 (each of its ``z * across`` contacts in the
        packing); bead i is any bead of row i. Energies are per bead of a row: multiply by
        ``across`` for the strip's.
    """
    return solve_chain(strip_model(scene, small_strain),
                       scene.t_end if t_end is None else t_end, rtol=rtol)


def row_of_atoms(scene: PackingScene, y: FloatArray) -> NDArray[np.int64]:
    """Row of each bead of a strip from its y (rows ``h`` apart, row 0 at y = 0)."""
    g = strip_geometry(scene)
    rows = np.rint(np.asarray(y) / g.h).astype(np.int64)
    # lattice sites lie on their rows to round-off (1e-9 of a spacing is far beyond it)
    if np.any(np.abs(np.asarray(y) - rows * g.h) > 1e-9 * g.h):
        raise ValueError("beads off the lattice rows: not the strip of the scene")
    return rows


def row_alpha_max(result: PackingResult) -> FloatArray:
    """LAMMPS' largest overlap of every contact of a strip, by row pair.

    Returns
    -------
    ndarray, shape (rows - 1, z * across)
        Row k: the ``z * across`` contacts between rows k and k + 1 (largest first; 0 for contacts
        never listed). By symmetry every value of a row should be the same.

    Raises
    ------
    ValueError
        If a contact that carried force joins beads that are not in adjacent rows, or a row
        pair lists more contacts than the lattice has.
    """
    scene = result.scene
    z = CONTACTS_PER_BEAD[scene.lattice]
    row = dict(zip(result.atoms["id"].astype(np.int64).tolist(),
                   row_of_atoms(scene, result.atoms["y"]).tolist(), strict=True))
    pairs = result.contacts.pairs
    r1 = np.array([row[int(i)] for i in pairs[:, 0]], dtype=np.int64)
    r2 = np.array([row[int(i)] for i in pairs[:, 1]], dtype=np.int64)
    carried = result.alpha_max > 0.0
    stray = carried & (np.abs(r1 - r2) != 1)
    if np.any(stray):
        k = int(np.nonzero(stray)[0][0])
        raise ValueError(f"contact {tuple(pairs[k])} joins rows {r1[k]} and {r2[k]}: not a "
                         "plane wave")
    out = np.zeros((scene.rows - 1, z * scene.across))
    low = np.minimum(r1, r2)
    for k in range(scene.rows - 1):
        values = np.sort(result.alpha_max[(low == k) & (np.abs(r1 - r2) == 1)])[::-1]
        if values.size > out.shape[1]:
            raise ValueError(f"rows {k} and {k + 1} list {values.size} contacts, the lattice "
                             f"has {out.shape[1]}")
        out[k, :values.size] = values
    return out
