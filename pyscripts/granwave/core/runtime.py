"""Run LAMMPS in-process with the granwave plugin loaded: start it, run an input in chunks
with progress, and pass on its warnings.

``import lammps`` alone suffices to load the plugin (:mod:`granwave.core.plugin`);
:func:`new_lammps` adds a check that ``gran/ep`` is there and quiet defaults.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from granwave.core import checkpoint as checkpoints
from granwave.core.alerts import category_of
from granwave.core.checkpoint import Checkpointing
from granwave.core.plugin import preload_mpi
from granwave.core.samples import remove_spools


def new_lammps(args: list[str] | None = None, comm: Any = None) -> Any:
    """Create a ``lammps.lammps`` instance that has the granwave plugin loaded.

    Parameters
    ----------
    args : list of str, optional
        LAMMPS command-line arguments; defaults to ``["-log", "none", "-screen", "none"]``.
    comm : mpi4py communicator, optional
        Communicator for a run under ``mpiexec``.

    Returns
    -------
    lammps.lammps
        The LAMMPS instance.

    Raises
    ------
    RuntimeError
        If LAMMPS starts but the ``gran/ep`` pair style is not available.
    """
    preload_mpi()       # also done by the entry point, unless the plugin path was set by hand
    import lammps  # noqa: PLC0415  (imports set LAMMPS_PLUGIN_PATH from our entry point)

    cmdargs = ["-log", "none", "-screen", "none"] if args is None else list(args)
    lmp = lammps.lammps(cmdargs=cmdargs, comm=comm) if comm else lammps.lammps(cmdargs=cmdargs)
    if not lmp.has_style("pair", "gran/ep"):
        lmp.close()
        raise RuntimeError(
            "LAMMPS started without pair style gran/ep: granwaveplugin.so was not loaded "
            f"(LAMMPS_PLUGIN_PATH={os.environ.get('LAMMPS_PLUGIN_PATH', '')!r})"
        )
    return lmp


def run_input(
    input_file: str | Path,
    variables: dict[str, str],
    steps: int,
    log: Path,
    progress: Callable[[int, int], None] | None = None,
    chunks: int = 20,
    comm: Any = None,
    t_end: float | None = None,
    quiet: Sequence[type[Warning]] = (),
    checkpoint: Checkpointing | None = None,
) -> int:
    """Run a granwave input in-process, its ``run`` split into chunks for progress output.

    The input must honour ``-var run no`` (set everything up, leave the run to the caller);
    the run is then issued here as ``chunks`` pieces with ``start 0 stop steps``, which gives the
    same trajectory as one ``run steps``. LAMMPS' warnings, written only to the log in-process,
    are re-issued as Python warnings afterwards (:func:`pass_on_warnings`).

    Parameters
    ----------
    input_file : str or Path
        The LAMMPS input (e.g. ``input_path("chain.in")``).
    variables : dict of str to str
        ``-var`` settings.
    steps : int
        Time steps to run.
    log : Path
        LAMMPS log file.
    progress : callable, optional
        Called as ``progress(done_steps, total_steps)`` after each chunk.
    chunks : int
        Number of pieces the run is split into (results do not depend on it).
    comm : mpi4py communicator, optional
        Run one LAMMPS across its ranks (under ``mpiexec``); every rank must call this.
        Warnings are passed on by rank 0 only, which also writes the log.
    t_end : float, optional
        For an adaptive time step (``fix dt/gran_ep ... end t_end`` in the input): run until
        the simulation time reaches ``t_end`` (at the first step that does; the fix ends the
        pieces there) instead of ``steps`` steps; ``steps`` is then only the estimate that
        sizes the pieces and the progress. The pieces give the same trajectory as one run.
    quiet : sequence of Warning categories
        LAMMPS warnings not to pass on (:func:`pass_on_warnings`).
    checkpoint : Checkpointing, optional
        Write a checkpoint (:mod:`granwave.core.checkpoint`, in the log's directory) at the
        first step whose time reaches each multiple of ``checkpoint.every`` and that is a
        multiple of ``thermo_every`` (so that no thermo line is added); the piece after a
        checkpoint starts with a full setup, as a resumed run does, so that a run resumed
        from it takes the same steps. With ``checkpoint.resume``, go on from the last one.
        When the run ends the manifest marks it finished (a resume then runs nothing).

    Returns
    -------
    int
        The version of the LAMMPS that ran it.
    """
    work = log.parent
    rank = 0 if comm is None else comm.Get_rank()
    variables = {**variables, "run": "no"}
    resumed = None
    if checkpoint is not None and checkpoint.resume:
        # rank 0 checks and cuts the files; the others wait and read the manifest
        error = None
        if rank == 0:
            try:
                resumed = checkpoints.resume(work, variables, checkpoint.every)
            except ValueError as exc:
                error = exc
        if comm is not None:
            error = comm.bcast(error, root=0)
            resumed = comm.bcast(resumed, root=0)
        if error is not None:
            raise error
        assert resumed is not None
        variables.update(resume="1", restart=str(resumed.restart))
    elif rank == 0 and work.is_dir():
        checkpoints.clear(work)         # a fresh start: no checkpoint of an older run stays
        remove_spools(work)             # nor samples of an older run's ranks
    if comm is not None:
        comm.Barrier()                  # the spools are cleared before any rank starts one
    every = None if checkpoint is None else (
        resumed.every if resumed is not None else checkpoint.every)
    if resumed is not None and resumed.finished is not None:
        # the run had ended (killed during the analysis): its files are complete
        if rank == 0:
            pass_on_warnings(log, quiet)
        return resumed.finished
    args = ["-log", "none" if resumed else str(log), "-screen", "none", "-nocite"]
    for key, value in variables.items():
        args += ["-var", key, value]
    lmp = new_lammps(args, comm)
    try:
        if resumed:
            lmp.command(f"log {log} append")
        try:
            lmp.file(str(input_file))
        except Exception as exc:  # noqa: BLE001  (LAMMPS errors are plain Exceptions)
            raise_input_error(log, exc)
        pieces = _Pieces(lmp, work, variables, every, resumed, rank)
        if t_end is not None:
            _run_until(lmp, t_end, steps, progress, chunks, pieces)
        else:
            edges = set(np.linspace(0, steps, max(1, min(chunks, steps)) + 1).round()
                        .astype(int).tolist())
            saves = pieces.fixed_step_checkpoints(steps)
            a = pieces.step
            for b in sorted(e for e in edges | saves if e > a):
                lmp.command(f"run {b - a} start 0 stop {steps} pre {pieces.pre()} post no")
                if b in saves:
                    pieces.save()
                if progress:
                    progress(int(b), steps)
                a = b
        version = int(lmp.version())
    finally:
        lmp.close()
    if every is not None and rank == 0:
        checkpoints.finish(work, variables, every, version)
    if rank == 0:
        pass_on_warnings(log, quiet)
    return version


class _Pieces:
    """The pieces of a run and its checkpoints: where they fall, and the setup each needs."""

    def __init__(self, lmp: Any, work: Path, variables: dict[str, str], every: float | None,
                 resumed: checkpoints.Checkpoint | None, rank: int) -> None:
        self.lmp, self.work, self.variables, self.rank = lmp, work, variables, rank
        self.every = every              # simulated seconds between checkpoints (None: none)
        self.align = int(variables.get("thermo_every", "1"))
        self.step = int(lmp.get_thermo("step"))
        self.next_time = resumed.next_time if resumed is not None else (self.every or 0.0)
        self.full_setup = True          # the first piece, and the one after a checkpoint

    def pre(self) -> str:
        """``pre`` of the next run command: a full setup for the first piece and after a
        checkpoint (a resumed run sets up in full from the restart file), else none."""
        pre, self.full_setup = ("yes" if self.full_setup else "no"), False
        return pre

    def fixed_step_checkpoints(self, steps: int) -> set[int]:
        """At a fixed step: the steps of the checkpoints, before the last step."""
        if self.every is None:
            return set()
        dt = float(self.variables["dt"])
        per = self.every / (dt * self.align)     # thermo intervals per checkpoint interval
        # the first multiple of align whose time k * dt reaches each multiple of every
        # (1e-9 of an interval absorbs the rounding of k * every / dt)
        saves = (self.align * math.ceil(k * per - 1e-9) for k in range(1, math.ceil(
            steps / (self.align * per)) + 1))
        return {s for s in saves if self.step < s < steps}

    def stop(self, piece: int) -> int:
        """Adaptive step: the steps of the next piece, to the next multiple of ``piece`` (as
        without checkpoints) or, when checkpointing, of ``align`` (a thermo step: a piece
        ending there adds no thermo line; the time a step reaches is not known before)."""
        step = int(self.lmp.get_thermo("step"))
        stop = (step // piece + 1) * piece
        if self.every is not None:
            stop = min(stop, (step // self.align + 1) * self.align)
        return stop - step

    def due(self, t_end: float) -> bool:
        """Adaptive step: whether the step reached (a thermo step before t_end) takes a
        checkpoint."""
        if self.every is None:
            return False
        step, time = int(self.lmp.get_thermo("step")), float(self.lmp.get_thermo("time"))
        return step % self.align == 0 and self.next_time <= time < t_end

    def save(self) -> None:
        """Write a checkpoint now; the next piece then sets up in full."""
        assert self.every is not None
        self.next_time = checkpoints.write(self.lmp, self.work, self.variables,
                                           self.every, self.rank)
        self.full_setup = True


def _run_until(lmp: Any, t_end: float, steps: int,
               progress: Callable[[int, int], None] | None, chunks: int,
               pieces: _Pieces) -> None:
    """Run in pieces of about ``steps / chunks`` steps until LAMMPS' time reaches ``t_end``.

    The input's ``fix dt/gran_ep ... end t_end`` ends a run at the first step whose time
    reaches ``t_end``, so the steps taken do not depend on the pieces.
    """
    piece = max(1, math.ceil(steps / max(1, chunks)))
    while float(lmp.get_thermo("time")) < t_end:
        before = int(lmp.get_thermo("step"))
        lmp.command(f"run {pieces.stop(piece)} pre {pieces.pre()} post no")
        if int(lmp.get_thermo("step")) == before:
            raise RuntimeError(f"the run stopped at time {lmp.get_thermo('time')} before "
                               f"t_end = {t_end}: does the input end it (fix dt/gran_ep end)?")
        if pieces.due(t_end):
            pieces.save()
        if progress:
            progress(min(steps, round(steps * float(lmp.get_thermo("time")) / t_end)), steps)
    # a run ended by the fix skips the output of its last step: a run of 0 steps writes it
    lmp.command("run 0 post no")


# the command a granwave input stops at, after printing why (an unknown command: an error that
# lmp -in exits on and the Python module raises, where quit would end the Python process)
STOP_COMMAND = "stop_with_error"
_SAID = re.compile(r"^granwave [\w.]+\.in: .*$", re.MULTILINE)


def raise_input_error(log: Path, error: Exception) -> NoReturn:
    """Raise a LAMMPS error of a granwave input (``log`` its log): where the input stopped (it
    refused a setting or a stage failed, printed why, then stopped at :data:`STOP_COMMAND`) a
    RuntimeError with what it printed last, any other error as LAMMPS raised it."""
    if STOP_COMMAND not in str(error):
        raise error
    said = _SAID.findall(log.read_text()) if log.is_file() else []
    raise RuntimeError(said[-1] if said else f"{error} (see {log})") from error


def pass_on_warnings(log: Path, skip: Sequence[type[Warning]] = ()) -> None:
    """Re-issue LAMMPS' warnings (written only to the log in-process) as Python warnings of
    their category (:func:`granwave.core.alerts.category_of`).

    Warnings of a category in ``skip`` are left out: the caller knows they do not apply (e.g.
    fix halfsine's steps-per-pulse warning at a step the time-step rule chose for the accuracy
    asked).
    """
    seen: set[str] = set()
    for line in log.read_text().splitlines():
        if line.startswith("WARNING:") and line not in seen:
            seen.add(line)
            category = category_of(line.removeprefix("WARNING:").strip())
            if not issubclass(category, tuple(skip)):
                warnings.warn(f"LAMMPS {line}", category, stacklevel=4)
