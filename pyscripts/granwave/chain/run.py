"""Run a chain scene through ``inputs/chain.in`` in-process and collect its results as arrays.

The chain is defined once, in ``inputs/chain.in``: the driver only sets its variables, runs it
in chunks (for progress output) and reads back the thermo log and the per-contact dump.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from tqdm import tqdm

from granwave.chain.results import ChainResult, contact_positions
from granwave.chain.scene import ChainScene
from granwave.core.dumps import chain_contact_values, read_local
from granwave.core.logs import parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import run_input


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
    version = run_input(input_path("chain.in"), scene.variables(str(work)), scene.steps,
                        work / "log.lammps", progress, chunks)
    return _collect(scene, work, version)


def run_with_progress(scene: ChainScene, workdir: str | Path, label: str) -> ChainResult:
    """:func:`run_scene` with a progress bar over the time steps (on stderr, terminals only)."""
    with tqdm(total=scene.steps, desc=label, unit="step", unit_scale=True,
              disable=None) as bar:
        def advance(done: int, _total: int) -> None:
            bar.update(done - bar.n)

        return run_scene(scene, workdir, progress=advance)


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
