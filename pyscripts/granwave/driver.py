"""Run a chain scene through ``inputs/chain.in`` in-process and collect its results as arrays.

The chain is defined once, in ``inputs/chain.in``: the driver only sets its variables, runs it
in chunks (for progress output) and reads back the thermo log and the per-contact dump.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from granwave.dumps import chain_contact_values, read_local
from granwave.logs import parse_thermo
from granwave.plugin import input_path
from granwave.runtime import new_lammps
from granwave.scene import ChainScene


@dataclass
class ChainResult:
    """Results of one chain run.

    Attributes
    ----------
    scene : ChainScene
        What was run.
    times : ndarray, shape (samples,)
        Sample times of the per-contact output (s).
    forces : ndarray, shape (samples, n_beads - 1)
        Normal force at each contact (N); contact k (0-based) joins beads k+1 and k+2.
    dissipated : ndarray, shape (n_beads - 1,)
        Energy dissipated in each contact by the end of the run (J).
    contact_x : ndarray, shape (n_beads - 1,)
        Initial position of each contact point along the chain, from the centre of bead 1 (m).
    thermo : dict of str to list of float
        Thermo columns: Time, c_ke, PotEng, v_dissipated, v_work, v_balance.
    lammps_version : int
        LAMMPS version that ran the scene.
    """

    scene: ChainScene
    times: NDArray[np.float64]
    forces: NDArray[np.float64]
    dissipated: NDArray[np.float64]
    contact_x: NDArray[np.float64]
    thermo: dict[str, list[float]]
    lammps_version: int

    def peak_forces(self) -> NDArray[np.float64]:
        """Largest force seen at each contact (N)."""
        return self.forces.max(axis=0)

    def reached(self) -> NDArray[np.bool_]:
        """Contacts the wave reached: peak force above 1e-6 of the largest peak.

        Contacts ahead of the wave only carry the rounding-level forces (~1e-15 N) of beads
        placed just touching.
        """
        peak = self.peak_forces()
        return peak > 1e-6 * peak.max()

    def arrival_times(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Time at which the leading front reaches each contact (s; NaN if it never did).

        The front has arrived when the force first exceeds ``fraction`` of that contact's peak
        force; the crossing is interpolated linearly between samples.
        """
        if not 0 < fraction < 1:
            raise ValueError(f"fraction must be in (0, 1), got {fraction}")
        out = np.full(self.forces.shape[1], np.nan)
        peak = self.peak_forces()
        reached = self.reached()
        for k in range(self.forces.shape[1]):
            if not reached[k]:
                continue
            level = fraction * peak[k]
            above = np.nonzero(self.forces[:, k] >= level)[0]
            j = int(above[0])
            if j == 0:
                out[k] = self.times[0]
                continue
            f0, f1 = self.forces[j - 1, k], self.forces[j, k]
            t0, t1 = self.times[j - 1], self.times[j]
            out[k] = t0 + (level - f0) / (f1 - f0) * (t1 - t0)
        return out

    def leading_velocity(self, fraction: float = 0.01) -> NDArray[np.float64]:
        """Leading-wave velocity between adjacent contacts (m/s), length n_beads - 2."""
        dt = np.diff(self.arrival_times(fraction))
        dx = np.diff(self.contact_x)
        out = np.full(dt.shape, np.nan)
        ok = dt > 0
        out[ok] = dx[ok] / dt[ok]
        return out

    def energy_closure(self) -> float:
        """Largest |kinetic + pe + dissipated - work| over the run, relative to the final work."""
        work = np.asarray(self.thermo["v_work"])
        return float(np.max(np.abs(self.thermo["v_balance"])) / work[-1])


def contact_positions(radii: list[float]) -> NDArray[np.float64]:
    """Contact points of a just-touching chain, measured from the centre of bead 1."""
    r = np.asarray(radii)
    centres = np.concatenate([[0.0], np.cumsum(r[:-1] + r[1:])])
    return centres[:-1] + r[:-1]


def run_scene(
    scene: ChainScene,
    workdir: str | Path,
    progress: Callable[[int, int], None] | None = None,
    chunks: int = 20,
) -> ChainResult:
    """Run one chain scene in-process.

    Parameters
    ----------
    scene : ChainScene
        The run.
    workdir : str or Path
        Directory for the log and the dump (created if needed).
    progress : callable, optional
        Called as ``progress(done_steps, total_steps)`` after each chunk.
    chunks : int
        Number of pieces the run is split into (for progress; results do not depend on it).

    Returns
    -------
    ChainResult
    """
    if scene.sample_every < 1:
        raise ValueError("run_scene needs per-contact samples: sample_every must be >= 1")
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    args = ["-log", str(work / "log.lammps"), "-screen", "none", "-nocite"]
    for key, value in {**scene.variables(str(work)), "run": "no"}.items():
        args += ["-var", key, value]
    lmp = new_lammps(args)
    try:
        lmp.file(input_path("chain.in"))
        total = scene.steps
        edges = np.linspace(0, total, max(1, min(chunks, total)) + 1).round().astype(int)
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
            if b > a:
                pre = "yes" if k == 0 else "no"
                lmp.command(f"run {b - a} start 0 stop {total} pre {pre} post no")
            if progress:
                progress(int(b), total)
        version = int(lmp.version())
    finally:
        lmp.close()
    _pass_on_warnings(work / "log.lammps")
    return _collect(scene, work, version)


def run_with_progress(scene: ChainScene, workdir: str | Path, label: str) -> ChainResult:
    """:func:`run_scene` with a progress bar over the time steps (on stderr, terminals only)."""
    with tqdm(total=scene.steps, desc=label, unit="step", unit_scale=True,
              disable=None) as bar:
        def advance(done: int, _total: int) -> None:
            bar.update(done - bar.n)

        return run_scene(scene, workdir, progress=advance)


def _pass_on_warnings(log: Path) -> None:
    """Re-issue LAMMPS' warnings (written only to the log in-process) as Python warnings."""
    seen: set[str] = set()
    for line in log.read_text().splitlines():
        if line.startswith("WARNING:") and line not in seen:
            seen.add(line)
            warnings.warn(f"LAMMPS {line}", RuntimeWarning, stacklevel=3)


def _collect(scene: ChainScene, work: Path, version: int) -> ChainResult:
    n = scene.n_beads - 1
    frames = []
    for frame in read_local(work / "contacts.dump"):
        if not frames or frame.step > frames[-1].step:    # runs in chunks repeat boundaries
            frames.append(frame)
    forces = np.zeros((len(frames), n))
    dissipated = np.zeros(n)
    for row, frame in enumerate(frames):
        if frame.data.size == 0:
            continue
        k, force = chain_contact_values(frame, "force")
        forces[row, k] = force
        # dissipation changes only while touching, so its last value seen is final
        k, lost = chain_contact_values(frame, "dissipated")
        dissipated[k] = lost
    times = np.array([f.step for f in frames], dtype=float) * scene.dt
    thermo = parse_thermo((work / "log.lammps").read_text(), last_only=False)
    return ChainResult(scene, times, forces, dissipated, contact_positions(scene.radii()),
                       thermo, version)
