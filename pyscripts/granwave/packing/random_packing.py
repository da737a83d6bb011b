"""What every random packing shares, compressed (:mod:`granwave.packing.prepare`), deposited
(:mod:`granwave.packing.deposit`) or jammed (:mod:`granwave.packing.jam`): its radii and box
width, the unit of its overlaps (alpha_y of the smallest pair), the minimisation that relaxes
it before it is stored, and the run of the LAMMPS input that stores it."""

from __future__ import annotations

import math
import re
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from granwave.core.alerts import OscillationWarning
from granwave.core.plugin import input_path
from granwave.core.runtime import new_lammps, pass_on_warnings, raise_input_error

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from granwave.packing.scene import PackingScene

# overlaps, in units of alpha_y of the smallest pair (the smallest alpha_y of the packing):
REST = 0.01         # stored: every overlap below this
# minimisation: stop when no force component exceeds the Hertz force at 1e-3 alpha_y
FTOL_OVERLAP = 1e-3
MIN_STEPS = 20000
# FIRE's first step: 0.1 / omega for the smallest pair at an overlap of 0.05 R* (far beyond what
# the compression reaches), FIRE grows it tenfold at most
DT_OVERLAP = 0.05


def radii_range(scene: PackingScene) -> tuple[float, float]:
    """Smallest and largest radius a random packing of the scene can hold (m)."""
    return scene.radius * (1.0 - scene.polydispersity), scene.radius * (1.0 + scene.polydispersity)


def drawn_radii(scene: PackingScene) -> tuple[np.random.Generator, NDArray[np.float64]]:
    """The radii of a deposited or jammed packing, uniform in R (1 +- polydispersity): the
    first draws of numpy's PCG64 seeded with the scene's seed, which is returned too, for what
    the preparation draws next (the compression draws its own in LAMMPS)."""
    rng = np.random.default_rng(scene.seed)
    rmin, rmax = radii_range(scene)
    return rng, rmin + (rmax - rmin) * rng.random(scene.across * scene.rows)


def box_width(scene: PackingScene) -> float:
    """Width of a random packing: ``across`` mean diameters (m)."""
    return scene.across * 2.0 * scene.radius


def smallest_alpha_y(scene: PackingScene) -> float:
    """alpha_y of two of the smallest beads (the material's yield, whatever the impact model)."""
    rmin, _ = radii_range(scene)
    return scene.material.law("pag", scene.pag_form).alpha_y(rmin / 2.0)


def hertz_stiffness(scene: PackingScene, alpha: float) -> float:
    """dF/dalpha of the Hertz law of two of the smallest beads at overlap alpha (N/m)."""
    rmin, _ = radii_range(scene)
    return 2.0 * scene.material.estar * math.sqrt(rmin / 2.0 * alpha)


def relaxation_variables(scene: PackingScene) -> dict[str, Any]:
    """The material, FIRE's first step, the tolerance and the rest criterion of the
    minimisations (``-var`` values of both preparation inputs)."""
    m = scene.material
    rmin, _ = radii_range(scene)
    rstar, mstar = rmin / 2.0, float(m.bead_mass(rmin)) / 2.0
    alpha_y = smallest_alpha_y(scene)
    ftol = 4.0 / 3.0 * m.estar * math.sqrt(rstar) * (FTOL_OVERLAP * alpha_y) ** 1.5
    return {"rho": m.rho, "E": m.E, "nu": m.nu,
            "dt": 0.1 / math.sqrt(hertz_stiffness(scene, DT_OVERLAP * rstar) / mstar),
            "overlap_rest": REST * alpha_y, "ftol": ftol, "min_steps": MIN_STEPS}


def as_variables(values: dict[str, Any]) -> dict[str, str]:
    """``-var`` strings: floats exactly (repr), the rest as str."""
    return {k: repr(v) if isinstance(v, float) else str(v) for k, v in values.items()}


def run_preparation(name: str, variables: dict[str, str], path: Path, log: Path,
                    self_comm: Any, report: re.Pattern[str]) -> tuple[re.Match[str], float]:
    """Run the preparation input ``name`` in this process, which writes the packing ``path``.

    Returns
    -------
    match, float
        The input's report line matched by ``report``, and the input's wall time (s).

    Raises
    ------
    RuntimeError
        With the input's printed reason if it stopped, or if it wrote no packing or report.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    args = ["-log", str(log), "-screen", "none", "-nocite"]
    for key, value in variables.items():
        args += ["-var", key, value]
    start = time.perf_counter()
    lmp = new_lammps(args, self_comm)
    failure: Exception | None = None
    try:
        lmp.file(input_path(name))
    except Exception as exc:  # noqa: BLE001  (LAMMPS errors are plain Exceptions)
        failure = exc
    finally:
        lmp.close()
    wall = time.perf_counter() - start
    # too few steps per contact period means nothing in a minimisation, whose step is FIRE's
    pass_on_warnings(log, (OscillationWarning,))
    found = report.search(log.read_text())
    if failure is not None or not path.is_file() or found is None:
        path.unlink(missing_ok=True)
        if failure is not None:
            raise_input_error(log, failure)
        raise RuntimeError(f"{name} wrote no packing or no report (see {log})")
    return found, wall
