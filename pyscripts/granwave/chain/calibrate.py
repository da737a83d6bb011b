"""A chain's time step measured on the chain itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from granwave.chain.reference import peak_force
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core import calibrate as core
from granwave.core.calibrate import FINAL_BEFORE, FRAMES, Calibration, Peaks
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_values, read_local
from granwave.core.material import reduced


def final_peaks(scene: ChainScene, workdir: str | Path) -> Peaks:
    """Peak force of every contact of a run in ``workdir`` (from alpha_max through the law),
    and which are final: yielded (alpha_max is the running maximum only once a contact
    yields), and with alpha_max already at its last value by 0.8 t_end."""
    assert scene.dt is not None
    n = scene.n_beads - 1
    index = ContactIndex.chain(scene.n_beads)
    last, early = np.zeros(n), np.zeros(n)
    for frame in read_local(Path(workdir) / "contacts.dump"):
        if frame.data.size == 0:
            continue
        k, am = contact_values(frame, index, "alpha_max")
        np.maximum.at(last, k, am)
        if frame.step * scene.dt <= FINAL_BEFORE * scene.t_end:
            np.maximum.at(early, k, am)
    law = scene.law()
    r = np.asarray(scene.radii(), dtype=float)
    rstar = reduced(r[:-1], r[1:])
    peaks = np.array([peak_force(law, float(rs), float(a)) for rs, a in zip(rstar, last,
                                                                           strict=True)])
    yielded = np.array([a > law.alpha_y(float(rs)) for rs, a in zip(rstar, last, strict=True)])
    return Peaks(index.pairs, peaks, yielded & (early == last) & (last > 0))


def _pilot(run: ChainScene, directory: Path) -> Peaks:
    assert run.dt is not None
    every = max(1, round(run.t_end / run.dt / FRAMES))
    run = run.with_(sample_every=every, thermo_every=every)
    run_scene(run, directory, window_contacts=0)
    return final_peaks(run, directory)


def calibrated_scene(scene: ChainScene, target_error: float, workdir: str | Path | None = None,
                     progress: Callable[[str], None] | None = None
                     ) -> tuple[ChainScene, Calibration]:
    """``scene`` at the step measured for ``target_error``, and the calibration.

    Runs the chain at 8x and 4x the rule's step (and finer while the estimate is out of the
    ``h^2`` range), compares the final peaks of the yielded contacts, and returns the scene with
    that step as its ``dt`` (no ``target_error``: the step is a measurement, stored as such).
    Needs a law that yields (``pag`` or ``thornton``) and a load above yield.
    """
    return core.calibrated_scene(scene, target_error, _pilot, "chain", workdir, progress)
