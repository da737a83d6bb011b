"""Run a packing scene through ``inputs/packing.in`` in-process, serially or across MPI ranks.

Under ``mpiexec -n N`` every rank calls :func:`run_packing` with the same scene and an mpi4py
communicator: one LAMMPS runs across the ranks, each rank spools its per-contact samples
(:mod:`granwave.core.samples`), and rank 0 alone merges them, analyses them (frame by frame,
:mod:`granwave.core.streaming`) and writes the files; the other ranks return None.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from granwave.core.alerts import PulseStepsWarning
from granwave.core.checkpoint import Checkpointing
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import read_atoms
from granwave.core.logs import parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import run_input
from granwave.core.samples import SampleFrames, read_samples, sample_variables
from granwave.core.sensors import write_sensors
from granwave.core.streaming import analyse_contacts
from granwave.core.wall import WallRecord
from granwave.packing.deposit import Deposition
from granwave.packing.jam import Jamming
from granwave.packing.materials import write_materials
from granwave.packing.prepare import Preparation, prepare
from granwave.packing.results import Loaded, PackingResult
from granwave.packing.scene import PackingScene
from granwave.packing.sensors import (
    check_packing_sensors,
    sensor_columns,
    sensor_forces,
    sensor_variables,
)
from granwave.packing.stored import read_packing


def run_packing(
    scene: PackingScene,
    out: str | Path,
    progress: Callable[[int, int], None] | None = None,
    comm: Any = None,
    chunks: int = 20,
    checkpoint: Checkpointing | None = None,
    sensors: Sequence[int] = (),
    dump: bool = False,
    say: Callable[[str], None] | None = None,
) -> PackingResult | None:
    """Run one packing scene and write its files into ``out``.

    ``out`` receives ``packing.data`` (the packing before the load), ``atoms.csv``,
    ``contacts.csv`` and ``summary.json`` (see :meth:`PackingResult.write`); LAMMPS' own log
    and dumps go to ``out/lammps``. A random scene without a stored packing is first prepared
    (:func:`granwave.packing.prepare.prepare`, on rank 0; its data file is
    ``out/lammps/prepared.data``, its report ``out/preparation.json``).

    Parameters
    ----------
    scene : PackingScene
        The run.
    out : str or Path
        Output directory (created if needed).
    progress : callable, optional
        Called as ``progress(done_steps, total_steps)`` after each chunk (rank 0 only).
    comm : mpi4py communicator, optional
        Run across its ranks (every rank must call this).
    chunks : int
        Pieces the run is split into (results do not depend on it).
    checkpoint : Checkpointing, optional
        Write checkpoints into ``out/lammps`` during the run, or resume from the last one
        (:func:`granwave.core.runtime.run_input`); a resumed random scene keeps the packing
        prepared before.
    sensors : sequence of int
        Sensor beads (atom IDs, 1..grains): ``out/sensors.csv`` gets ``time_s`` and
        ``fx_ID,fy_ID`` of each, their net force m a, at every per-contact sample
        (:mod:`granwave.packing.sensors`).
    dump : bool
        Also write the per-contact text dump ``out/lammps/contacts.dump`` (OVITO); the results
        are taken in-process either way (:mod:`granwave.core.samples`, gathered over ranks).
    say : callable, optional
        Given a line of progress as each stage of a jammed packing's preparation ends (rank 0
        only).

    Returns
    -------
    PackingResult or None
        The result on rank 0 (or in a serial run); None on the other ranks.
    """
    check_packing_sensors(sensors, scene.grains)
    rank = 0 if comm is None else comm.Get_rank()
    ranks = 1 if comm is None else comm.Get_size()
    out = Path(out)
    work = out / "lammps"
    if rank == 0:
        work.mkdir(parents=True, exist_ok=True)
        if scene.atom_types():          # -var materials (scene.variables)
            base = read_packing(scene.packing).types if scene.packing else 1
            write_materials(scene, work / "materials.in", base)
    if comm is not None:
        comm.Barrier()
    packing: str | None = None
    resuming = checkpoint is not None and checkpoint.resume
    if scene.lattice == "random" and scene.packing is None:
        packing = str(work / "prepared.data")
    if packing is not None and not resuming:
        # prepared on rank 0 alone: the packing does not depend on the number of ranks
        preparation = prepare(scene, packing, comm=comm, say=say)
        if rank == 0:
            write_preparation(preparation, out / "preparation.json")
        if comm is not None:
            comm.Barrier()
    start = time.perf_counter()
    variables = {**scene.variables(str(work), packing), **sensor_variables(sensors),
                 **sample_variables(dump)}
    version = run_input(input_path("packing.in"), variables,
                        scene.steps, work / "log.lammps", progress if rank == 0 else None,
                        chunks, comm, t_end=scene.t_end if scene.adaptive else None,
                        quiet=(PulseStepsWarning,) if scene.target_error is not None else (),
                        checkpoint=checkpoint)
    wall = time.perf_counter() - start
    if rank != 0:
        return None
    shutil.copyfile(work / "packing.data", out / "packing.data")
    result = collect(scene, work, version, ranks, wall)
    result.write(out)
    if sensors:
        values = sensor_forces(work / "sensors.dump", sensors)
        if len(values) != len(result.times):
            raise RuntimeError(f"{len(values)} sensor samples for {len(result.times)} "
                               f"per-contact samples in {work}")
        result.sensors = (sensor_columns(sensors), values)
        write_sensors(out / "sensors.csv", result.times, *result.sensors)
    return result


def write_preparation(preparation: Preparation | Deposition | Jamming, path: Path) -> None:
    """The preparation's report as JSON (its numbers; the data file is packing.data)."""
    report = asdict(preparation)
    report["path"] = preparation.path.name
    path.write_text(json.dumps(report, indent=1))


def collect(scene: PackingScene, work: Path, version: int, ranks: int = 1,
            wall_time: float = 0.0) -> PackingResult:
    """Read a finished run's files in ``work`` into a :class:`PackingResult`."""
    (frame,) = list(read_atoms(work / "atoms0.dump"))
    atoms = {name: frame.column(name) for name in ("id", "x", "y", "z", "radius")}
    samples = read_samples(work)
    dt = None if scene.adaptive else scene.dt
    index = ContactIndex(grow=True)
    index.columns(samples.rows[:, 0], samples.rows[:, 1])  # every contact that ever touched
    index.grow = False
    analysed = analyse_contacts(SampleFrames(samples, index, dt), index.pairs,
                                window_contacts=0, overlaps=True)
    thermo = parse_thermo((work / "log.lammps").read_text(), last_only=False)
    (load0,) = list(read_atoms(work / "load0.dump"))
    loaded = Loaded.from_columns(*(load0.column(name)
                                   for name in ("id", "x", "y", "v_isloaded", "v_isrow0")))
    assert analysed.alpha_max is not None
    wall = None if scene.wall is None else WallRecord.from_run(work, thermo, analysed.times)
    return PackingResult(scene, atoms, analysed.contacts, analysed.alpha_max,
                         analysed.times, thermo, version, ranks, wall_time, loaded, wall)
