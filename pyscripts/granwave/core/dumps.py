"""Readers for LAMMPS dump files written by the granwave inputs.

``dump local`` files (per-contact output of ``inputs/chain.in``) are read with numpy; MDAnalysis
cannot read them.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class LocalFrame:
    """One snapshot of a ``dump local`` file.

    Attributes
    ----------
    step : int
        Time step of the snapshot.
    columns : tuple of str
        Column names as written after ``ITEM: ENTRIES``.
    data : ndarray, shape (rows, len(columns))
        The entries.
    """

    step: int
    columns: tuple[str, ...]
    data: NDArray[np.float64]

    def column(self, name: str) -> NDArray[np.float64]:
        """Return one column by name.

        Raises
        ------
        KeyError
            If the file has no such column; the message lists the ones it has.
        """
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r} in dump; columns are {self.columns}") from None


def read_local(path: str | Path) -> Iterator[LocalFrame]:
    """Iterate over the snapshots of a ``dump local`` file.

    Parameters
    ----------
    path : str or Path
        The dump file.

    Yields
    ------
    LocalFrame
        One per snapshot, in file order.

    Raises
    ------
    ValueError
        If the file is not a ``dump local`` file or a snapshot is truncated.
    """
    with open(path) as fh:
        while True:
            line = fh.readline()
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                raise ValueError(f"{path}: expected 'ITEM: TIMESTEP', got {line.strip()!r}")
            step = int(fh.readline())
            if not fh.readline().startswith("ITEM: NUMBER OF ENTRIES"):
                raise ValueError(f"{path}: step {step} is not a dump local snapshot")
            rows = int(fh.readline())
            header = fh.readline()
            while not header.startswith("ITEM: ENTRIES"):
                header = fh.readline()
                if not header:
                    raise ValueError(f"{path}: step {step} has no ENTRIES header")
            columns = tuple(header.split()[2:])
            text = [fh.readline() for _ in range(rows)]
            if rows and not text[-1]:
                raise ValueError(f"{path}: step {step} is truncated")
            data = (
                np.loadtxt(text, ndmin=2) if rows else np.empty((0, len(columns)), dtype=float)
            )
            yield LocalFrame(step, columns, data)


# what inputs/chain.in writes per contact (compute pair/local p1..p5 of pair gran/ep)
CHAIN_CONTACT_COLUMNS = {
    "alpha": "c_contact[1]",
    "alpha_max": "c_contact[2]",
    "force": "c_contact[3]",
    "dissipated": "c_contact[4]",
    "alpha_r": "c_contact[5]",
}


def chain_contact_values(
    frame: LocalFrame, quantity: str
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """One per-contact quantity of a chain dump (``inputs/chain.in``), by contact index.

    Parameters
    ----------
    frame : LocalFrame
        A snapshot of ``contacts.dump``.
    quantity : {"alpha", "alpha_max", "force", "dissipated", "alpha_r"}
        Which value of ``pair gran/ep``'s ``single()`` (p1..p5).

    Returns
    -------
    k : ndarray of int
        0-based contact index of each row between adjacent beads (contact k joins beads k+1
        and k+2); rows of non-adjacent pairs are left out.
    values : ndarray
        The quantity on those rows.

    Raises
    ------
    KeyError
        For an unknown quantity, or a dump without the chain's columns.
    """
    if quantity not in CHAIN_CONTACT_COLUMNS:
        raise KeyError(f"unknown quantity {quantity!r}: expected one of "
                       f"{sorted(CHAIN_CONTACT_COLUMNS)}")
    i1, i2 = frame.column("c_pid[1]"), frame.column("c_pid[2]")
    adjacent = np.abs(i1 - i2) == 1
    k = np.minimum(i1, i2)[adjacent].astype(np.int64) - 1
    return k, frame.column(CHAIN_CONTACT_COLUMNS[quantity])[adjacent]


@dataclass(frozen=True)
class AtomFrame:
    """One snapshot of a per-atom ``dump custom`` (or ``dump atom``) file.

    Attributes
    ----------
    step : int
        Time step of the snapshot.
    boundary : tuple of str
        The boundary flags after ``ITEM: BOX BOUNDS``, e.g. ``("ss", "ff", "ff")``.
    box : ndarray, shape (3, 2)
        Lower and upper box bounds along x, y, z (for a triclinic box: the bounding box as
        written; the tilt factors are not kept).
    columns : tuple of str
        Column names as written after ``ITEM: ATOMS``.
    data : ndarray, shape (atoms, len(columns))
        The rows in file order (sorted by id only with ``dump_modify sort id``).
    """

    step: int
    boundary: tuple[str, ...]
    box: NDArray[np.float64]
    columns: tuple[str, ...]
    data: NDArray[np.float64]

    def column(self, name: str) -> NDArray[np.float64]:
        """Return one column by name.

        Raises
        ------
        KeyError
            If the file has no such column; the message lists the ones it has.
        """
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r} in dump; columns are {self.columns}") from None


def read_atoms(path: str | Path) -> Iterator[AtomFrame]:
    """Iterate over the snapshots of a per-atom ``dump custom`` file.

    Positions are read as written (unlike MDAnalysis, which shifts them to a box origin at
    zero and stores float32), as float64.

    Parameters
    ----------
    path : str or Path
        The dump file.

    Yields
    ------
    AtomFrame
        One per snapshot, in file order.

    Raises
    ------
    ValueError
        If the file is not a per-atom dump or a snapshot is truncated.
    """
    with open(path) as fh:
        while True:
            line = fh.readline()
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                raise ValueError(f"{path}: expected 'ITEM: TIMESTEP', got {line.strip()!r}")
            step = int(fh.readline())
            if not fh.readline().startswith("ITEM: NUMBER OF ATOMS"):
                raise ValueError(f"{path}: step {step} is not a per-atom snapshot")
            rows = int(fh.readline())
            bounds = fh.readline()
            if not bounds.startswith("ITEM: BOX BOUNDS"):
                raise ValueError(f"{path}: step {step} has no BOX BOUNDS")
            flags = bounds.split()[3:]
            boundary = tuple(f for f in flags if f not in ("xy", "xz", "yz", "abc", "origin"))
            box = np.array([[float(v) for v in fh.readline().split()[:2]] for _ in range(3)])
            header = fh.readline()
            if not header.startswith("ITEM: ATOMS"):
                raise ValueError(f"{path}: step {step} has no ATOMS header")
            columns = tuple(header.split()[2:])
            text = [fh.readline() for _ in range(rows)]
            if rows and not text[-1]:
                raise ValueError(f"{path}: step {step} is truncated")
            data = (
                np.loadtxt(text, ndmin=2) if rows else np.empty((0, len(columns)), dtype=float)
            )
            yield AtomFrame(step, boundary, box, columns, data)
