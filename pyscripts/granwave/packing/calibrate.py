"""A packing's time step measured on the packing itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

import tempfile
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from granwave.chain.calibrate import FINAL_BEFORE, FRAMES, PILOT_WARNINGS
from granwave.chain.reference import peak_force
from granwave.core.calibrate import Calibration, Peaks, calibrate
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames
from granwave.core.material import reduced
from granwave.core.streaming import Frame, LargestOverlap
from granwave.core.timestep import suggest_timestep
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


def _until(frames: Iterator[Frame], cut: float) -> Iterator[Frame]:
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
    early = np.asarray(LargestOverlap(len(pairs)).run(_until(frames, cut))["alpha_max"])
    return Peaks(pairs, force, yielded & (early >= last * (1.0 - 1e-12)) & (last > 0))


def calibrated_scene(scene: PackingScene, target_error: float,
                     workdir: str | Path | None = None,
                     progress: Callable[[str], None] | None = None
                     ) -> tuple[PackingScene, Calibration]:
    """``scene`` at the step measured for ``target_error``, and the calibration.

    As :func:`granwave.chain.calibrated_scene`: pilot runs at 8x and 4x the rule's step,
    compared on the final peaks of the yielded contacts (matched by atom IDs); serial.
    """
    if scene.model == "hertz":
        raise ValueError("calibration compares the peaks of yielded contacts; a hertz packing "
                         "has none (use target_error's rule)")
    if scene.adaptive:
        raise ValueError("calibration measures a fixed step; give adaptive = False")
    base = scene.with_(dt=None, target_error=None)
    rule = suggest_timestep(base.impact_load(), target_error)

    def measure(dt: float) -> Peaks:
        steps = max(1, round(base.t_end / dt))
        run = base.with_(dt=dt, sample_every=max(1, steps // FRAMES),
                         thermo_every=max(1, steps // FRAMES), atoms_every=0)
        with tempfile.TemporaryDirectory(dir=workdir) as tmp:
            result = run_packing(run, tmp)
            assert result is not None           # serial: rank 0's result
            return final_peaks(result, tmp, dt)

    with warnings.catch_warnings():
        for message in PILOT_WARNINGS:
            warnings.filterwarnings("ignore", message=message)
        cal = calibrate(rule, target_error, measure, progress)
        measured = base.with_(dt=cal.dt)
    return measured, cal
