"""Checkpoints of a run in pieces, and the resume of a killed run from the last complete one.

A checkpoint is a LAMMPS restart file ``checkpoint-<step>.restart`` in the run's LAMMPS
directory and the manifest ``checkpoint.json`` beside it, replaced atomically once the restart
file is complete: the step and time, the restart file, the sizes of the log and the dumps then,
and the run's ``-var`` settings. A resume checks the settings, cuts the log and the dumps back
to those sizes (a run killed after the checkpoint wrote past it) and starts LAMMPS from the
restart file (``-var resume 1 -var restart FILE``, see ``inputs/chain.in`` and
``inputs/packing.in``). When the run ends, the restart file is removed and the manifest marks
the run finished (with its LAMMPS version): a kill during the analysis that follows is resumed
by reading the files again, without running LAMMPS. :func:`granwave.core.runtime.run_input`
writes and reads them.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from granwave.core.wall import SAMPLES

MANIFEST = "checkpoint.json"
# layout of the manifest (a resume refuses another)
FORMAT = 1
# settings that say where a run writes or how it is driven, not what it computes
NOT_IDENTITY = ("out", "run", "resume", "restart")


@dataclass(frozen=True)
class Checkpointing:
    """How a run is checkpointed.

    Attributes
    ----------
    every : float or None
        Simulated seconds between checkpoints; None on a resume: the interrupted run's.
    resume : bool
        Go on from the last checkpoint in the run's LAMMPS directory.
    """

    every: float | None = None
    resume: bool = False

    def __post_init__(self) -> None:
        if self.every is not None and not self.every > 0:
            raise ValueError(f"the checkpoint interval must be > 0 s, got {self.every}")
        if self.every is None and not self.resume:
            raise ValueError("a checkpointed run needs its interval (--checkpoint-every S)")


@dataclass(frozen=True)
class Checkpoint:
    """The last complete checkpoint of a run (what its manifest holds).

    ``finished`` is the LAMMPS version of a run that ended (then nothing is left to run and
    ``restart`` is not used), else None.
    """

    step: int
    time: float
    restart: Path
    every: float
    next_time: float
    finished: int | None = None


def identity(variables: dict[str, str], work: Path) -> dict[str, str]:
    """The ``-var`` settings that decide what a run computes (those a resume must repeat); a
    path inside the run's directory ``work`` (a prepared packing) is kept relative to it."""
    inside = str(work) + os.sep
    return {k: ("WORK" + os.sep + v[len(inside):] if v.startswith(inside) else v)
            for k, v in sorted(variables.items()) if k not in NOT_IDENTITY}


def _tracked(work: Path) -> list[Path]:
    """The files a run appends to: its log, its dumps, its ranks' per-contact sample spools
    and a wall's samples (if any)."""
    walls = [work / SAMPLES] if (work / SAMPLES).exists() else []
    return sorted([*work.glob("*.dump"), *work.glob("*.samples"), work / "log.lammps", *walls])


def write(lmp: Any, work: Path, variables: dict[str, str], every: float, rank: int = 0,
          ) -> float:
    """Write a checkpoint of ``lmp`` (between two runs) and return the next one's time.

    The restart file is written first; the manifest that names it replaces the previous one
    atomically only then, and the previous restart file is removed after that, so a kill at
    any moment leaves one complete checkpoint. Every rank calls this (write_restart is
    collective); rank 0 writes the manifest.
    """
    step = int(lmp.get_thermo("step"))
    time = float(lmp.get_thermo("time"))
    restart = work / f"checkpoint-{step}.restart"
    lmp.command(f"write_restart {restart}")
    lmp.flush_buffers()
    next_time = (math.floor(time / every) + 1) * every
    if rank == 0:
        _replace_manifest(work, {"step": step, "time": time, "restart": restart.name,
                                 "every": every, "next_time": next_time}, variables)
    return next_time


def finish(work: Path, variables: dict[str, str], every: float, version: int) -> None:
    """Mark the run in ``work`` finished (by LAMMPS ``version``) and remove its restart file:
    a resume then only reads its files again. Rank 0 alone calls this."""
    _replace_manifest(work, {"step": -1, "time": -1.0, "restart": "", "every": every,
                             "next_time": -1.0, "finished": version}, variables)


def _replace_manifest(work: Path, fields: dict[str, Any], variables: dict[str, str]) -> None:
    """Replace the manifest atomically, then remove the restart file the old one named."""
    old = _read(work) if (work / MANIFEST).is_file() else None
    manifest = {"format": FORMAT, **fields,
                "sizes": {p.name: p.stat().st_size for p in _tracked(work) if p.is_file()},
                "variables": identity(variables, work)}
    tmp = work / (MANIFEST + ".tmp")
    with open(tmp, "w") as fh:
        json.dump(manifest, fh, indent=1)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, work / MANIFEST)
    if old is not None and old["restart"] and old["restart"] != fields["restart"]:
        (work / old["restart"]).unlink(missing_ok=True)
    if not fields["restart"]:
        _remove_restarts(work, keep="")


def _remove_restarts(work: Path, keep: str) -> None:
    """Remove the restart files in ``work`` but ``keep`` (e.g. one a kill left half written)."""
    for path in work.glob("checkpoint-*.restart"):
        if path.name != keep:
            path.unlink()


def _read(work: Path) -> dict[str, Any]:
    manifest = work / MANIFEST
    if not manifest.is_file():
        raise ValueError(f"no checkpoint in {work} ({MANIFEST} is missing): the run was not "
                         "started with --checkpoint-every, or not in this directory")
    try:
        data = json.loads(manifest.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{manifest} is not a checkpoint manifest: {exc}") from None
    if data.get("format") != FORMAT:
        raise ValueError(f"{manifest} has layout {data.get('format')!r}; this granwave reads "
                         f"layout {FORMAT}")
    return data


def resume(work: Path, variables: dict[str, str], every: float | None) -> Checkpoint:
    """Check that the last checkpoint in ``work`` is of this run, and cut its log and dumps
    back to that checkpoint.

    Raises
    ------
    ValueError
        If there is no checkpoint, its restart file is gone, it is of a run with other
        settings (each difference named) or another interval, or a file it needs is shorter
        than at the checkpoint.
    """
    data = _read(work)
    stored, wanted = data["variables"], identity(variables, work)
    if stored != wanted:
        diffs = [f"{k} = {stored.get(k, '(unset)')} there, {wanted.get(k, '(unset)')} here"
                 for k in sorted(set(stored) | set(wanted)) if stored.get(k) != wanted.get(k)]
        raise ValueError(f"the checkpoint in {work} is of another run: {'; '.join(diffs)}")
    if every is not None and every != data["every"]:
        raise ValueError(f"the checkpoint in {work} was written every {data['every']:g} s "
                         f"of simulated time, not {every:g} s: resume with the same "
                         "--checkpoint-every, or without it")
    restart = work / data["restart"]
    finished = data.get("finished")
    if finished is None and not restart.is_file():
        raise ValueError(f"the checkpoint in {work} names {restart.name}, which is missing")
    for name, size in data["sizes"].items():
        path = work / name
        if not path.is_file() or path.stat().st_size < size:
            raise ValueError(f"{path} is shorter than at the checkpoint ({size} bytes): it "
                             "was changed since, the run cannot be resumed")
        os.truncate(path, size)
    _remove_restarts(work, keep=data["restart"])
    return Checkpoint(int(data["step"]), float(data["time"]), restart, float(data["every"]),
                      float(data["next_time"]), None if finished is None else int(finished))


def clear(work: Path) -> None:
    """Remove the checkpoints in ``work`` (before a fresh start)."""
    (work / MANIFEST).unlink(missing_ok=True)
    (work / (MANIFEST + ".tmp")).unlink(missing_ok=True)
    _remove_restarts(work, keep="")
