"""Disordered packings prepared inside LAMMPS (``inputs/packing_prepare.in``) from a seed.

The procedure (docs/packing.md, "Disordered packings"): insert ``across * rows`` spheres at
random centres in a box ``across`` mean diameters wide, with radii uniform in
``R (1 +- polydispersity)``; compress quasi-statically (affine strain steps along y, each
followed by an energy minimisation of the elastic hertz contacts of ``gran/ep``) until the
packing is jammed under a small confining pressure (largest overlap at rest between
``JAMMED`` and ``OVERLAP_MAX`` times alpha_y); remove the walls and minimise again, so that the
beads relax to contact (largest overlap below ``REST`` alpha_y); store velocities 0.

It always runs on one rank (rank 0 of a communicator), so a seed gives the same packing
whatever the number of ranks of the impact run.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from granwave.packing.deposit import Deposition, deposit_here
from granwave.packing.jam import Jamming, jam_here
from granwave.packing.random_packing import (
    as_variables,
    box_width,
    hertz_stiffness,
    radii_range,
    relaxation_variables,
    run_preparation,
    smallest_alpha_y,
)

if TYPE_CHECKING:
    from collections.abc import Callable

    from granwave.packing.scene import PackingScene

# insertion: area fraction of the exclusion discs (radius rmax, centres >= 2 rmax apart) in the
# initial box; random sequential addition saturates at 0.547, so 0.35 inserts in few tries
INSERT_FRACTION = 0.35
# first strain step of the compression (halved at each overshoot); 1 % keeps an overshooting
# step's overlaps below the pair style's warn_overlap (0.2 R*)
FIRST_STRAIN = 0.01
# overlaps, in units of alpha_y of the smallest pair (the smallest alpha_y of the packing):
JAMMED = 0.02       # compression stops once the largest overlap at rest reaches this ...
OVERLAP_MAX = 0.5   # ... and stays below this (else the step is undone and halved): below yield
MAX_SQUEEZES = 400

@dataclass(frozen=True)
class Preparation:
    """How a packing was prepared (from the input's report line).

    Attributes
    ----------
    path : Path
        The data file written.
    strain_steps : int
        Compression steps until jammed.
    height_jammed : float
        Box height when jammed (m).
    overlap_jammed : float
        Largest overlap when jammed, at rest (m).
    overlap_rest : float
        Largest overlap of the stored packing (m).
    alpha_y : float
        alpha_y of the smallest pair, the unit of the overlap thresholds (m).
    wall_time : float
        Wall time of the preparation (s).
    """

    path: Path
    strain_steps: int
    height_jammed: float
    overlap_jammed: float
    overlap_rest: float
    alpha_y: float
    wall_time: float


def variables(scene: PackingScene, out: str | Path) -> dict[str, str]:
    """The ``-var`` settings of ``inputs/packing_prepare.in`` for the scene's random packing."""
    _, rmax = radii_range(scene)
    n = scene.across * scene.rows
    width = box_width(scene)
    height = n * math.pi * rmax**2 / (INSERT_FRACTION * width) + 2.0 * rmax
    alpha_y = smallest_alpha_y(scene)
    values: dict[str, Any] = {
        "n": n, "R": scene.radius, "poly": scene.polydispersity,
        "seed": scene.seed, "periodic": int(scene.periodic_across),
        "width": width, "height": height, **relaxation_variables(scene),
        # walls as stiff as a contact at OVERLAP_MAX alpha_y (force 2 k_wall d)
        "k_wall": hertz_stiffness(scene, OVERLAP_MAX * alpha_y) / 2.0,
        "strain": FIRST_STRAIN, "max_squeezes": MAX_SQUEEZES,
        "overlap_jammed": JAMMED * alpha_y, "overlap_max": OVERLAP_MAX * alpha_y,
        "thermo_every": 1000, "out": str(out),
    }
    return as_variables(values)


_REPORT = re.compile(
    r"granwave packing_prepare\.in: jammed after (\d+) strain steps at height (\S+) m, largest "
    r"overlap (\S+) m; released: largest overlap (\S+) m")


def prepare(scene: PackingScene, path: str | Path, log: str | Path | None = None,
            comm: Any = None, say: Callable[[str], None] | None = None,
            ) -> Preparation | Deposition | Jamming | None:
    """Prepare the scene's random packing and write it to ``path`` (a LAMMPS data file):
    compressed, deposited (:mod:`granwave.packing.deposit`) or jammed
    (:mod:`granwave.packing.jam`) as ``scene.preparation`` says.

    Parameters
    ----------
    scene : PackingScene
        A scene with ``lattice="random"`` (its across, rows, polydispersity, seed, radius,
        material, periodic_across).
    path : str or Path
        The data file to write.
    log : str or Path, optional
        LAMMPS log (default: ``path`` with suffix ``.log``).
    comm : mpi4py communicator, optional
        Every rank calls this; rank 0 prepares alone (``COMM_SELF``), the others wait.
    say : callable, optional
        Given a line of progress as each stage of a jam ends (rank 0 only; the other
        preparations say nothing).

    Returns
    -------
    Preparation, Deposition, Jamming or None
        The report on rank 0, None on the other ranks.

    Raises
    ------
    RuntimeError
        If a stage of the preparation fails (its message from the input), on every rank.
    """
    if scene.lattice != "random":
        raise ValueError(f"only random packings are prepared, got lattice {scene.lattice!r}")
    path = Path(path)
    log = path.with_suffix(".log") if log is None else Path(log)
    rank = 0 if comm is None else comm.Get_rank()
    report: Preparation | Deposition | Jamming | None = None
    error = ""
    if rank == 0:
        try:
            report = _prepare_here(scene, path, log, comm, say)
        except Exception as exc:  # noqa: BLE001  (LAMMPS raises plain Exceptions; every rank must hear)
            error = str(exc)
    if comm is not None:
        error = comm.bcast(error, root=0)
    if error:
        raise RuntimeError(error)
    return report


def _prepare_here(scene: PackingScene, path: Path, log: Path, comm: Any,
                  say: Callable[[str], None] | None) -> Preparation | Deposition | Jamming:
    """Run the preparation in this process (one rank)."""
    self_comm = None
    if comm is not None:
        from mpi4py import MPI  # noqa: PLC0415  (only under mpiexec)

        self_comm = MPI.COMM_SELF
    if scene.preparation == "deposit":
        return deposit_here(scene, path, log, self_comm)
    if scene.preparation == "jam":
        return jam_here(scene, path, log, self_comm, say)
    found, wall = run_preparation("packing_prepare.in", variables(scene, path), path, log,
                                  self_comm, _REPORT)
    return Preparation(path, int(found[1]), float(found[2]), float(found[3]), float(found[4]),
                       smallest_alpha_y(scene), wall)


