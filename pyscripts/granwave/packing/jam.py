"""Disordered packings jammed from a seed (``preparation="jam"``): as well jammed as compressed
ones, 1e5 grains in minutes.

The spheres start at random centres (overlapping) at area fraction ``PHI_START`` between a
floor (y = 0), side walls (or periodic across) and a lid. The lid's height is a degree of
freedom pressed down by a pressure; FIRE minimises the enthalpy of harmonic overlaps at each
of ``PRESSURES`` in turn, each from where the last ended, down towards the jamming point
(``gw_jam`` in pair_style/jamming.cpp). The jammed packing is then expanded about the origin
by the least factor that leaves no overlap (its contacts' overlaps are about 1e-8 of a
diameter, so the factor is about 1 + 1e-7): every contact then just touches, and the packing is
stored by ``inputs/packing_deposited.in`` as a deposit is (docs/packing.md, "Jammed
packings").

It runs on one rank (rank 0 of a communicator), so a seed gives the same packing whatever the
number of ranks of the impact run.
"""

from __future__ import annotations

import ctypes
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from granwave.core.law import JAM_STAGE_DONE, library
from granwave.packing.deposit import GAP_REL, store_touching
from granwave.packing.random_packing import (
    box_width,
    drawn_radii,
    radii_range,
    smallest_alpha_y,
)
from granwave.packing.scene import check_deposit_width
from granwave.packing.stored import contact_overlaps

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import NDArray

    from granwave.packing.scene import PackingScene

PHI_START = 0.84    # area fraction of the random start, about the jamming point's
# the lid's pressures, in contact stiffness (harmonic, force = stiffness x overlap) per mean
# diameter: a contact's overlap is about the pressure times a diameter; the expansion leaves
# gaps of about the largest overlap, about 1e-7 D at the last (1e-3 alpha_y, as the
# compression's release leaves), where stopping at 1e-6 left 0.1 alpha_y
PRESSURES = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
# a stage ends when every force is below this share of a contact's force at its pressure:
# looser than a force balance needs, since the stored packing keeps only the contacts'
# geometry; 0.1 jammed 1600 grains less well than compress, 0.01 about as well as this at
# twice the iterations (docs/packing.md, "Jammed packings")
FTOL = 0.03
MAX_ITERATIONS = 200_000    # FIRE iterations of one stage before giving up


@dataclass(frozen=True)
class Jamming:
    """How a packing was jammed (from the jamming and the input's report line).

    Attributes
    ----------
    path : Path
        The data file written.
    height : float
        The lid's height at the last pressure, before the expansion (m).
    iterations : tuple of int
        FIRE iterations of each pressure's stage.
    expansion : float
        The factor (minus 1) the jammed packing was expanded by to leave no overlap.
    overlap_rest : float
        Largest overlap of the stored packing (m).
    alpha_y : float
        alpha_y of the smallest pair (m); the stored overlaps are below
        :data:`granwave.packing.random_packing.REST` times it.
    wall_time : float
        Wall time of the jamming and storing (s).
    """

    path: Path
    height: float
    iterations: tuple[int, ...]
    expansion: float
    overlap_rest: float
    alpha_y: float
    wall_time: float


def jam(radius: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
        width: float, periodic: bool, height: float,
        pressures: tuple[float, ...] = PRESSURES, ftol: float = FTOL,
        max_iterations: int = MAX_ITERATIONS,
        stage_done: Callable[[int, int], None] | None = None,
        ) -> tuple[NDArray[np.float64], NDArray[np.float64], float, tuple[int, ...]]:
    """Centres of disks jammed under a lid at each pressure in turn (pair_style/jamming.cpp).

    Units: unit contact stiffness and masses; lengths as given (best in mean diameters, which
    ``pressures`` are then per).

    Parameters
    ----------
    radius, x, y : arrays
        Radii (> 0) and starting centres, overlapping or not.
    width : float
        Distance between the side walls at x = 0 and x = width (> 4 rmax), or the period
        (> 8 rmax): the deposit's bound, :func:`granwave.packing.scene.deposit_min_width`.
    periodic : bool
        Periodic along x instead of walls.
    height : float
        The lid's starting height.
    pressures : tuple of float
        The lid's pressures (> 0), in the order applied.
    ftol : float
        A stage ends when every force component (and the lid's net force over the width)
        is below ``ftol`` times its pressure (> 0).
    max_iterations : int
        FIRE iterations of a stage at most (> 0).
    stage_done : callable, optional
        Called as ``stage_done(stage, iterations)`` as each stage ends (stage from 0).

    Returns
    -------
    x, y : arrays
        The jammed centres (x in [0, width) if periodic).
    height : float
        The lid's height at the last pressure.
    iterations : tuple of int
        Each stage's FIRE iterations.

    Raises
    ------
    ValueError
        If an argument is out of range.
    RuntimeError
        If a stage does not come to rest (the stage and why).
    """
    radius = np.ascontiguousarray(radius, dtype=np.float64)
    x = np.array(x, dtype=np.float64)
    y = np.array(y, dtype=np.float64)
    if radius.ndim != 1 or radius.size == 0 or x.shape != radius.shape or y.shape != radius.shape:
        raise ValueError(f"radius, x and y must be equal 1-d arrays, got shapes {radius.shape}, "
                         f"{x.shape} and {y.shape}")
    if not (np.all(np.isfinite(radius)) and np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("radius, x and y must be finite")
    if radius.min() <= 0.0:
        raise ValueError(f"every radius must be > 0, got min {radius.min()}")
    check_deposit_width(width, float(radius.max()), periodic)
    if not height > 0.0:
        raise ValueError(f"height must be > 0, got {height}")
    if not pressures or min(pressures) <= 0.0 or not all(map(np.isfinite, pressures)):
        raise ValueError(f"pressures must be finite and > 0, got {pressures}")
    if not ftol > 0.0 or max_iterations < 1:
        raise ValueError(f"ftol must be > 0 and max_iterations >= 1, got {ftol} and "
                         f"{max_iterations}")
    h = ctypes.c_double(height)
    p = np.ascontiguousarray(pressures, dtype=np.float64)
    its = np.zeros(p.size, dtype=np.int64)
    why = ctypes.create_string_buffer(256)
    callback = JAM_STAGE_DONE(stage_done) if stage_done else JAM_STAGE_DONE()
    done = library().gw_jam(x.ctypes.data, y.ctypes.data, radius.ctypes.data, radius.size,
                            width, int(periodic), ctypes.byref(h), p.ctypes.data, p.size, ftol,
                            max_iterations, its.ctypes.data, callback, why, len(why))
    if done != p.size:
        raise RuntimeError(f"the jamming stopped at pressure {p[done]:g} (stage {done + 1} of "
                           f"{p.size}): {why.value.decode()}")
    return x, y, h.value, tuple(int(k) for k in its)


def expand(radius: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
           width: float, periodic: bool,
           ) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float]:
    """The packing expanded about the origin by the least factor ``1 + eps`` that leaves no
    sphere overlapping another, the floor (y = 0) or a side wall (x = 0, x = width), times
    ``1 + GAP_REL``: every contact then just touches. Returns the centres, the width (the box
    and the period grow with them) and eps."""
    pairs, alpha = contact_overlaps(x, y, radius, width if periodic else None)
    i, j = pairs[:, 0], pairs[:, 1]
    need = [np.max(alpha / (radius[i] + radius[j] - alpha), initial=0.0),    # alpha / distance
            np.max((radius - y) / y, initial=0.0)]
    if not periodic:
        need += [np.max((radius - x) / x, initial=0.0),
                 np.max((x + radius - width) / (width - x), initial=0.0)]
    scale = (1.0 + max(need)) * (1.0 + GAP_REL)
    return x * scale, y * scale, float(width * scale), float(scale - 1.0)


def draw(scene: PackingScene) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                       NDArray[np.float64], float]:
    """The scene's radii (the same as a deposit's of the seed) and random starting centres at
    area fraction ``PHI_START``, drawn from its seed (numpy's PCG64); and the lid's height."""
    rng, radius = drawn_radii(scene)
    _, rmax = radii_range(scene)
    width = box_width(scene)
    height = float(np.pi * np.sum(radius**2) / (PHI_START * width))
    height = max(height, 2.0 * rmax)
    u, v = rng.random(radius.size), rng.random(radius.size)
    x = u * width if scene.periodic_across else radius + u * (width - 2.0 * radius)
    y = radius + v * (height - 2.0 * radius)
    return radius, x, y, height


def jammed(scene: PackingScene, stage_done: Callable[[int, int], None] | None = None,
           ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float,
                      float, float, tuple[int, ...]]:
    """The scene's packing drawn, jammed and expanded (what is then stored), in metres: its
    radii and centres, the width it grew to, the expansion eps, the lid's height at the last
    pressure and each stage's FIRE iterations (``stage_done`` as for :func:`jam`)."""
    radius, x, y, height = draw(scene)
    unit = 2.0 * scene.radius    # the mean diameter
    x, y, height, iterations = jam(radius / unit, x / unit, y / unit, box_width(scene) / unit,
                                   scene.periodic_across, height / unit, stage_done=stage_done)
    x, y, width, eps = expand(radius, x * unit, y * unit, box_width(scene),
                              scene.periodic_across)
    return radius, x, y, width, eps, height * unit, iterations


def jam_here(scene: PackingScene, path: Path, log: Path, self_comm: Any,
             say: Callable[[str], None] | None = None) -> Jamming:
    """Jam the scene's packing and store it at ``path`` in this process (one rank); ``say``,
    if given, gets a line as each stage ends."""
    start = time.perf_counter()

    def stage_done(stage: int, iterations: int) -> None:
        if say is not None:
            say(f"jammed {scene.grains} grains at pressure {PRESSURES[stage]:g} "
                f"(stage {stage + 1} of {len(PRESSURES)}): {iterations} FIRE iterations, "
                f"{time.perf_counter() - start:.1f} s")

    radius, x, y, width, eps, height, iterations = jammed(scene, stage_done if say else None)
    _, overlap = store_touching(scene, radius, x, y, width, "jammed", path, log, self_comm)
    return Jamming(path, height, iterations, eps, overlap, smallest_alpha_y(scene),
                   time.perf_counter() - start)
