"""Run a chain scene through ``inputs/chain.in`` in-process and collect its results.

The chain is defined once, in ``inputs/chain.in``: this module only sets its variables, runs
it in chunks (for progress output, :func:`granwave.core.runtime.run_input`) and reads back the
thermo log and the per-contact samples it took in-process (:mod:`granwave.core.samples`),
frame by frame (:mod:`granwave.core.streaming`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from tqdm import tqdm

from granwave.chain.data import write_chain_data
from granwave.chain.results import ChainResult, contact_positions
from granwave.chain.scene import ChainScene
from granwave.core.alerts import PulseStepsWarning
from granwave.core.checkpoint import Checkpointing
from granwave.core.contacts import ContactIndex
from granwave.core.logs import parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import run_input
from granwave.core.samples import SampleFrames, read_samples, sample_variables
from granwave.core.streaming import analyse_contacts
from granwave.core.wall import WallRecord

# contacts whose whole force history a result keeps (for figures), by default
WINDOW_CONTACTS = 200


def run_scene(
    scene: ChainScene,
    workdir: str | Path,
    progress: Callable[[int, int], None] | None = None,
    chunks: int = 20,
    window_contacts: int | None = WINDOW_CONTACTS,
    comm: Any = None,
    checkpoint: Checkpointing | None = None,
    dump: bool = False,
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
    window_contacts : int or None
        Contacts (the first ones) whose whole force history the result keeps, for figures;
        None for all. Every other result is found for every contact, frame by frame, so memory
        is set by the contacts plus this window, not by contacts x samples.
    comm : mpi4py communicator, optional
        The communicator of the run's LAMMPS (``COMM_SELF`` on a rank of an MPI sweep); by
        default LAMMPS' own (``COMM_WORLD``).
    checkpoint : Checkpointing, optional
        Write checkpoints into ``workdir`` during the run, or resume from the last one
        (:func:`granwave.core.runtime.run_input`).
    dump : bool
        Also write the per-contact text dump ``contacts.dump`` (for OVITO and other readers);
        the results are taken in-process either way (:mod:`granwave.core.samples`).

    Returns
    -------
    ChainResult
    """
    if scene.sample_every < 1:
        raise ValueError("run_scene needs per-contact samples: sample_every must be >= 1")
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    if scene.beads is not None and not (checkpoint is not None and checkpoint.resume):
        write_chain_data(scene, work / "chain.data")    # -var beads (scene.variables)
    # at a step the rule chose for target_error, fix halfsine's "fewer than 20 steps per
    # pulse" warning does not apply: the rule has accounted for the pulse's shape
    quiet = (PulseStepsWarning,) if scene.target_error is not None else ()
    variables = {**scene.variables(str(work)), **sample_variables(dump)}
    version = run_input(input_path("chain.in"), variables, scene.steps,
                        work / "log.lammps", progress, chunks,
                        comm=comm, t_end=scene.t_end if scene.adaptive else None, quiet=quiet,
                        checkpoint=checkpoint)
    return _collect(scene, work, version, window_contacts)


def run_with_progress(scene: ChainScene, workdir: str | Path, label: str,
                      window_contacts: int | None = WINDOW_CONTACTS,
                      checkpoint: Checkpointing | None = None, dump: bool = False,
                      ) -> ChainResult:
    """:func:`run_scene` with a progress bar over the time steps (on stderr, terminals only)."""
    with tqdm(total=scene.steps, desc=label, unit="step", unit_scale=True,
              disable=None) as bar:
        def advance(done: int, _total: int) -> None:
            bar.update(done - bar.n)

        return run_scene(scene, workdir, progress=advance, window_contacts=window_contacts,
                         checkpoint=checkpoint, dump=dump)


def _collect(scene: ChainScene, work: Path, version: int, window_contacts: int | None,
             ) -> ChainResult:
    index = ContactIndex.chain(scene.n_beads)
    samples = read_samples(work)
    dt = None if scene.adaptive else scene.dt
    # with the largest overlaps, read as the packing reads them (for contacts.csv)
    analysed = analyse_contacts(SampleFrames(samples, index, dt), index.pairs,
                                window_contacts=window_contacts, overlaps=True)
    thermo = parse_thermo((work / "log.lammps").read_text(), last_only=False)
    wall = None if scene.wall is None else WallRecord.from_run(work, thermo, analysed.times)
    return ChainResult.from_analysis(scene, analysed, contact_positions(scene.radii()), thermo,
                                     version, analysed.alpha_max, wall)
