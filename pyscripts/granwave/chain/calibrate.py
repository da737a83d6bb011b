"""A chain's time step measured on the chain itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core import calibrate as core
from granwave.core.calibrate import FRAMES, Calibration
from granwave.core.contacts import ContactIndex
from granwave.core.material import reduced
from granwave.core.peaks import Peaks, compared, final_alpha_max


def final_peaks(scene: ChainScene, workdir: str | Path) -> Peaks:
    """The :class:`Peaks` of a chain run written into ``workdir``."""
    assert scene.dt is not None
    index = ContactIndex.chain(scene.n_beads)
    last, settled = final_alpha_max(Path(workdir), index, scene.dt,
                                    scene.t_end)
    r = np.asarray(scene.radii(), dtype=float)
    return compared(scene.contact_laws(), index.pairs, reduced(r[:-1], r[1:]), last, settled)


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
