"""Run LAMMPS in-process with the granwave plugin loaded.

The PyPI ``lammps`` wheel's ``liblammps.so`` cannot find the ``mpich`` wheel's ``libmpi``
on its own (its RPATH does not reach it), so :func:`new_lammps` loads that library globally
first, once, instead of asking users to set ``LD_LIBRARY_PATH``.
"""

from __future__ import annotations

import ctypes
import importlib.metadata as md
import os
from typing import Any

_MPI_HANDLE: ctypes.CDLL | None = None


def mpi_library() -> str:
    """Return the path of the ``libmpi.so`` shipped by the ``mpich`` wheel.

    Raises
    ------
    RuntimeError
        If the ``mpich`` wheel is not installed or has no ``libmpi``.
    """
    try:
        files = md.files("mpich") or []
    except md.PackageNotFoundError as exc:
        raise RuntimeError("the mpich wheel is not installed (pip install 'lammps[mpi]')") from exc
    # the versioned shared object (libmpi.so itself is a linker script)
    libs = [f for f in files if os.path.basename(str(f)) == "libmpi.so.12"]
    if not libs:
        raise RuntimeError("the mpich wheel ships no libmpi.so.12")
    return os.path.realpath(str(libs[0].locate()))


def preload_mpi() -> None:
    """Load MPICH's ``libmpi`` with global symbols (idempotent)."""
    global _MPI_HANDLE
    if _MPI_HANDLE is None:
        _MPI_HANDLE = ctypes.CDLL(mpi_library(), mode=ctypes.RTLD_GLOBAL)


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
    preload_mpi()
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
