"""A chain's time step measured on the chain itself (:mod:`granwave.core.calibrate`)."""

from __future__ import annotations

import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from granwave.chain.reference import peak_force
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core.calibrate import Calibration, Peaks, calibrate
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_values, read_local
from granwave.core.material import reduced
from granwave.core.timestep import suggest_timestep

# a contact's peak is final when its alpha_max at this fraction of t_end is its last one
FINAL_BEFORE = 0.8
# what the pilot runs (and a run at the measured step) warn about but is the point: coarse
# steps, the pulse over few steps (the scene's advice to give target_error instead of dt would
# be untrue)
PILOT_WARNINGS = ("the time step dt", "LAMMPS WARNING: Fix halfsine",
                  "LAMMPS WARNING: Pair gran/ep: the contact .* oscillates with omega dt")
# per-contact samples over the run (alpha_max is updated at every step: the frames only say
# when it stopped growing)
FRAMES = 50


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


def calibrated_scene(scene: ChainScene, target_error: float, workdir: str | Path | None = None,
                     progress: Callable[[str], None] | None = None
                     ) -> tuple[ChainScene, Calibration]:
    """``scene`` at the step measured for ``target_error``, and the calibration.

    Runs the chain at 8x and 4x the rule's step (and finer while the estimate is out of the
    ``h^2`` range), compares the final peaks of the yielded contacts, and returns the scene with
    that step as its ``dt`` (no ``target_error``: the step is a measurement, stored as such).
    Needs a law that yields (``pag`` or ``thornton``) and a load above yield.
    """
    if scene.model == "hertz":
        raise ValueError("calibration compares the peaks of yielded contacts; a hertz chain "
                         "has none (use target_error's rule)")
    if scene.adaptive:
        raise ValueError("calibration measures a fixed step; give adaptive = False")
    base = scene.with_(dt=None, target_error=None)
    rule = suggest_timestep(base.impact_load(), target_error)

    def measure(dt: float) -> Peaks:
        run = base.with_(dt=dt, sample_every=max(1, round(base.t_end / dt / FRAMES)),
                         thermo_every=max(1, round(base.t_end / dt / FRAMES)))
        with tempfile.TemporaryDirectory(dir=workdir) as tmp:
            run_scene(run, tmp, window_contacts=0)
            return final_peaks(run, tmp)

    with warnings.catch_warnings():
        for message in PILOT_WARNINGS:
            warnings.filterwarnings("ignore", message=message)
        cal = calibrate(rule, target_error, measure, progress)
        measured = base.with_(dt=cal.dt)
    return measured, cal
