"""A packing's time step measured on the packing itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from granwave.core import calibrate as core
from granwave.core.calibrate import FRAMES, Calibration
from granwave.core.contacts import ContactIndex
from granwave.core.material import reduced
from granwave.core.peaks import Peaks, compared, final_alpha_max
from granwave.packing.results import PackingResult
from granwave.packing.run import run_packing
from granwave.packing.scene import PackingScene


def bead_radii(result: PackingResult) -> dict[int, float]:
    """Radius of every bead of a run by atom ID, a striker (the ID after the packing's, of its
    ``striker_radius`` or, by default, the largest radius, as ``inputs/packing.in`` sizes it)
    included."""
    ids = result.atoms["id"].astype(int)
    radius = {int(i): float(r) for i, r in zip(ids, result.atoms["radius"], strict=True)}
    if result.scene.load == "striker":
        given = result.scene.striker_radius
        radius[int(ids.max()) + 1] = (float(result.atoms["radius"].max()) if given is None
                                      else float(given))
    return radius


def final_peaks(result: PackingResult, workdir: str | Path, dt: float) -> Peaks:
    """The :class:`Peaks` of a packing run written into ``workdir`` (contacts matched by atom
    IDs; a striker's radius included)."""
    radius = bead_radii(result)
    pairs = result.contacts.pairs
    rstar = np.array([reduced(radius[int(i)], radius[int(j)]) for i, j in pairs])
    last, settled = final_alpha_max(Path(workdir) / "lammps",
                                    ContactIndex(pairs), dt, result.scene.t_end)
    return compared(result.scene.law(), pairs, rstar, last, settled)


def _pilot(run: PackingScene, directory: Path) -> Peaks:
    assert run.dt is not None
    every = max(1, round(run.t_end / run.dt) // FRAMES)
    result = run_packing(run.with_(sample_every=every, thermo_every=every, atoms_every=0),
                         directory)
    assert result is not None           # serial: rank 0's result
    return final_peaks(result, directory, run.dt)


def calibrated_scene(scene: PackingScene, target_error: float,
                     workdir: str | Path | None = None,
                     progress: Callable[[str], None] | None = None
                     ) -> tuple[PackingScene, Calibration]:
    """``scene`` at the step measured for ``target_error``, and the calibration.

    As :func:`granwave.chain.calibrated_scene`: pilot runs at 8x and 4x the rule's step,
    compared on the final peaks of the yielded contacts (matched by atom IDs); serial.
    """
    return core.calibrated_scene(scene, target_error, _pilot, "packing", workdir, progress)
