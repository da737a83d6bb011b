"""A packing's time step measured on the packing itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from granwave.chain.reference import peak_force
from granwave.core import calibrate as core
from granwave.core.calibrate import FINAL_BEFORE, FRAMES, Calibration, Peaks
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames
from granwave.core.material import reduced
from granwave.core.streaming import Frame, LargestOverlap
from granwave.packing.results import PackingResult
from granwave.packing.run import run_packing
from granwave.packing.scene import PackingScene


def bead_radii(result: PackingResult) -> dict[int, float]:
    """Radius of every bead of a run by atom ID, a striker (the ID after the packing's, given
    the largest radius by ``inputs/packing.in``) included."""
    ids = result.atoms["id"].astype(int)
    radius = {int(i): float(r) for i, r in zip(ids, result.atoms["radius"], strict=True)}
    if result.scene.load == "striker":
        radius[int(ids.max()) + 1] = float(result.atoms["radius"].max())
    return radius


def frames_until(frames: Iterator[Frame], cut: float) -> Iterator[Frame]:
    """The frames at or before ``cut`` (s)."""
    for frame in frames:
        if frame.time > cut:
            return
        yield frame


def final_peaks(result: PackingResult, workdir: str | Path, dt: float) -> Peaks:
    """Peak force of every contact of a run written into ``workdir`` (from alpha_max through
    the law) and which are final: yielded, with alpha_max already at its last value by 0.8
    t_end (read from the per-contact dump)."""
    law = result.scene.law()
    radius = bead_radii(result)
    pairs = result.contacts.pairs
    rstar = np.array([reduced(radius[int(i)], radius[int(j)]) for i, j in pairs])
    last = np.asarray(result.alpha_max, dtype=float)
    force = np.array([peak_force(law, float(r), float(a)) for r, a in zip(rstar, last,
                                                                         strict=True)])
    yielded = np.array([a > law.alpha_y(float(r)) for r, a in zip(rstar, last, strict=True)])
    frames = contact_frames(Path(workdir) / "lammps" / "contacts.dump", ContactIndex(pairs), dt)
    cut = FINAL_BEFORE * result.scene.t_end
    early = np.asarray(LargestOverlap(len(pairs)).run(frames_until(frames, cut))["alpha_max"])
    return Peaks(pairs, force, yielded & (early >= last * (1.0 - 1e-12)) & (last > 0))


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
