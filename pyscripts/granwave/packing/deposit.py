"""Disordered packings deposited from a seed (``preparation="deposit"``), in O(N).

Each sphere, in turn, is dropped at a random x above the packing, falls along -y and rolls
without friction on the spheres it meets until two of them, the floor (y = 0) or a side wall
hold it against gravity (sequential deposition, the rule of Visscher and Bolsterli, 1972;
``gw_deposit`` in pair_style/deposition.cpp). Every sphere then just touches its supports,
``GAP_REL`` of their radii's sum apart, and overlaps none: a packing at rest without any
stress, stored by ``inputs/packing_deposited.in`` as ``inputs/packing_prepare.in`` stores a
compressed one (docs/packing.md, "Deposited packings").

It runs on one rank (rank 0 of a communicator), so a seed gives the same packing whatever the
number of ranks of the impact run.
"""

from __future__ import annotations

import ctypes
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from granwave.core.law import library
from granwave.packing.random_packing import (
    as_variables,
    box_width,
    drawn_radii,
    radii_range,
    relaxation_variables,
    run_preparation,
    smallest_alpha_y,
)
from granwave.packing.scene import check_deposit_width
from granwave.packing.stored import STRIKER_GAP_REL

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from granwave.packing.scene import PackingScene

# spheres are deposited as if their radii were (1 + GAP_REL) times larger, so that neighbours
# end up (1 + GAP_REL) (r_i + r_j) apart: just touching, as packing.in's lattices (gap_rel)
# and a striker (STRIKER_GAP_REL), which rounding never presses together
GAP_REL = STRIKER_GAP_REL


@dataclass(frozen=True)
class Deposition:
    """How a packing was deposited (from the input's report line).

    Attributes
    ----------
    path : Path
        The data file written.
    height : float
        Height of the box that holds the deposit, the largest y + r (m).
    overlap_rest : float
        Largest overlap of the stored packing (m).
    alpha_y : float
        alpha_y of the smallest pair (m); the stored overlaps are below
        :data:`granwave.packing.random_packing.REST` times it.
    wall_time : float
        Wall time of the deposition and storing (s).
    """

    path: Path
    height: float
    overlap_rest: float
    alpha_y: float
    wall_time: float


def deposit(radius: NDArray[np.float64], drop: NDArray[np.float64], width: float,
            periodic: bool) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centres of spheres deposited in order (pair_style/deposition.cpp).

    Parameters
    ----------
    radius : array
        Radii, in the order the spheres are dropped (m, > 0).
    drop : array
        The x each is dropped at: in [r, width - r] between walls, in [0, width) periodic.
    width : float
        Distance between the side walls at x = 0 and x = width (> 4 rmax), or the period
        (> 8 rmax) (m).
    periodic : bool
        Periodic along x instead of walls.

    Returns
    -------
    x, y : arrays
        The centres (y = r on the floor).

    Raises
    ------
    ValueError
        If a radius or drop point is out of range.
    RuntimeError
        If a sphere finds no rest or would overlap another (the sphere and why).
    """
    radius = np.ascontiguousarray(radius, dtype=np.float64)
    drop = np.ascontiguousarray(drop, dtype=np.float64)
    if radius.ndim != 1 or radius.shape != drop.shape or radius.size == 0:
        raise ValueError(f"radius and drop must be equal 1-d arrays, got shapes {radius.shape} "
                         f"and {drop.shape}")
    if not np.all(np.isfinite(radius)) or radius.min() <= 0.0:
        raise ValueError(f"every radius must be finite and > 0, got min {radius.min()}")
    check_deposit_width(width, float(radius.max()), periodic)
    low, high = (np.zeros_like(radius), np.full_like(radius, width)) if periodic else (
        radius, width - radius)
    outside = ~((drop >= low) & ((drop < high) if periodic else (drop <= high)))
    if outside.any():
        k = int(np.argmax(outside))
        raise ValueError(f"sphere {k + 1} is dropped at x = {drop[k]}, outside "
                         f"[{low[k]}, {high[k]}{')' if periodic else ']'}")
    n = radius.size
    x, y = np.empty(n), np.empty(n)
    why = ctypes.create_string_buffer(256)
    placed = library().gw_deposit(radius.ctypes.data, drop.ctypes.data, n, width,
                                  int(periodic), x.ctypes.data, y.ctypes.data, why, len(why))
    if placed != n:
        raise RuntimeError(f"the deposition stopped at sphere {placed + 1} of {n}: "
                           f"{why.value.decode()}")
    return x, y


def draw(scene: PackingScene) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The scene's radii, uniform in R (1 +- polydispersity), and drop points, uniform in
    the box across (for the radii :func:`deposit` is given, ``(1 + GAP_REL)`` times these),
    drawn from its seed (numpy's PCG64)."""
    rng, radius = drawn_radii(scene)
    width = box_width(scene)
    u = rng.random(radius.size)
    reach = radius * (1.0 + GAP_REL)
    drop = u * width if scene.periodic_across else reach + u * (width - 2.0 * reach)
    return radius, drop


def write_deposit(path: Path, radius: NDArray[np.float64], x: NDArray[np.float64],
                  y: NDArray[np.float64], width: float, rho: float) -> None:
    """The deposit as a LAMMPS data file (atom style sphere, one type, z = 0)."""
    n = radius.size
    top = float(np.max(y + radius))
    lines = ["granwave deposit", "", f"{n} atoms", "1 atom types", "",
             f"0 {width!r} xlo xhi", f"0 {top!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # sphere", ""]
    rows = np.column_stack([np.arange(1, n + 1), np.ones(n), 2.0 * radius, np.full(n, rho),
                            x, y, np.zeros(n)])
    with path.open("w") as f:
        f.write("\n".join(lines) + "\n")
        np.savetxt(f, rows, fmt=["%d", "%d", "%.17g", "%.17g", "%.17g", "%.17g", "%.17g"])


def variables(scene: PackingScene, deposit_file: Path, out: Path,
              made: str = "deposited") -> dict[str, str]:
    """The ``-var`` settings of ``inputs/packing_deposited.in`` (the minimisation as for a
    compressed packing's release; ``made`` names how, "deposited" or "jammed")."""
    _, rmax = radii_range(scene)
    return as_variables({"deposit": str(deposit_file), "made": made, "rmax": rmax,
                         "periodic": int(scene.periodic_across), "out": str(out),
                         **relaxation_variables(scene)})


# the printed line (the log also echoes the command, with its variables unexpanded)
_NUMBER = r"([0-9][-+0-9.eE]*)"
_REPORT = re.compile(rf"granwave packing_deposited\.in: (?:deposited|jammed) at height "
                     rf"{_NUMBER} m; stored: largest overlap {_NUMBER} m")


def store_touching(scene: PackingScene, radius: NDArray[np.float64], x: NDArray[np.float64],
                   y: NDArray[np.float64], width: float, made: str, path: Path, log: Path,
                   self_comm: Any) -> tuple[float, float]:
    """Store a packing whose neighbours just touch (deposited or jammed, ``made``) at ``path``
    through ``inputs/packing_deposited.in``, in this process (one rank): the height the input
    reports and the largest overlap left (m)."""
    raw = path.with_name(f"{path.stem}.{made}.data")
    path.parent.mkdir(parents=True, exist_ok=True)
    write_deposit(raw, radius, x, y, width, scene.material.rho)
    try:
        found, _ = run_preparation("packing_deposited.in", variables(scene, raw, path, made),
                                   path, log, self_comm, _REPORT)
    finally:
        raw.unlink(missing_ok=True)
    return float(found[1]), float(found[2])


def deposit_here(scene: PackingScene, path: Path, log: Path, self_comm: Any) -> Deposition:
    """Deposit the scene's packing and store it at ``path`` in this process (one rank)."""
    start = time.perf_counter()
    radius, drop = draw(scene)
    x, y = deposit(radius * (1.0 + GAP_REL), drop, box_width(scene), scene.periodic_across)
    height, overlap = store_touching(scene, radius, x, y, box_width(scene), "deposited", path,
                                     log, self_comm)
    return Deposition(path, height, overlap, smallest_alpha_y(scene),
                      time.perf_counter() - start)
