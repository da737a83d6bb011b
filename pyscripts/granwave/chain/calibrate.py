"""A chain's time step measured on the chain itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.chain.reference import peak_force
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core import calibrate as core
from granwave.core.calibrate import FRAMES, Calibration, Peaks, final_alpha_max
from granwave.core.contacts import ContactIndex
from granwave.core.law import ContactLaw
from granwave.core.material import reduced


def yielded_peaks(law: ContactLaw, pairs: NDArray[np.int64], rstar: NDArray[np.float64],
                  alpha_max: NDArray[np.float64], settled: NDArray[np.bool_]) -> Peaks:
    """Peak force of each contact from its alpha_max through the law, final where it yielded
    (alpha_max is the running maximum only once a contact yields) and its alpha_max was
    ``settled`` by 0.8 t_end (:func:`granwave.core.calibrate.final_alpha_max`)."""
    force = np.array([peak_force(law, float(r), float(a)) for r, a in zip(rstar, alpha_max,
                                                                         strict=True)])
    yielded = np.array([a > law.alpha_y(float(r)) for r, a in zip(rstar, alpha_max,
                                                                   strict=True)])
    return Peaks(pairs, force, yielded & settled)


def final_peaks(scene: ChainScene, workdir: str | Path) -> Peaks:
    """The :class:`Peaks` of a chain run written into ``workdir``."""
    assert scene.dt is not None
    index = ContactIndex.chain(scene.n_beads)
    last, settled = final_alpha_max(Path(workdir) / "contacts.dump", index, scene.dt,
                                    scene.t_end)
    r = np.asarray(scene.radii(), dtype=float)
    return yielded_peaks(scene.law(), index.pairs, reduced(r[:-1], r[1:]), last, settled)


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
