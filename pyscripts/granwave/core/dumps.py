"""The readers of the dump files written by the granwave inputs, one per kind of dump.

``dump local`` files (per-contact output, e.g. of ``inputs/chain.in``) are read with numpy,
one snapshot at a time (:func:`read_local`); MDAnalysis cannot read them.
:func:`contact_frames` turns them into the frames of the streaming analysis
(:mod:`granwave.core.streaming`). Per-atom ``dump custom`` files are read by
:func:`read_atoms`, in float64 and in the file's own coordinates.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.core.contacts import ContactIndex
from granwave.core.law import library
from granwave.core.streaming import Frame


class _Table:
    """Named columns of one snapshot (``columns`` and ``data`` of the frame types below)."""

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


@dataclass(frozen=True)
class LocalFrame(_Table):
    """One snapshot of a ``dump local`` file.

    Attributes
    ----------
    step : int
        Time step of the snapshot.
    columns : tuple of str
        Column names as written after ``ITEM: ENTRIES``.
    data : ndarray, shape (rows, len(columns))
        The entries.
    time : float or None
        Simulation time of the snapshot, if the dump writes it (``dump_modify time yes``, as
        the inputs do with an adaptive step); None otherwise.
    """

    step: int
    columns: tuple[str, ...]
    data: NDArray[np.float64]
    time: float | None = None


def _snapshots(path: str | Path, count_item: str, rows_item: str, kind: str,
               ) -> Iterator[tuple[int, float | None, list[str], tuple[str, ...],
                                   NDArray[np.float64]]]:
    """The snapshots of a LAMMPS text dump: step, time (None unless the dump writes
    ``ITEM: TIME``), the header lines between the count and the rows, the column names and the
    rows (float64, each number as ``float()`` parses it).

    ``count_item`` is what follows ``ITEM: NUMBER OF`` (``ENTRIES`` or ``ATOMS``),
    ``rows_item`` the item that names the columns (``ENTRIES`` or ``ATOMS``) and ``kind`` the
    name of such a dump in messages.
    """
    count, rows_head = f"ITEM: NUMBER OF {count_item}".encode(), f"ITEM: {rows_item}".encode()
    with open(path, "rb") as fh:
        while True:
            line = fh.readline()
            if not line:
                return
            time = None
            if line.startswith(b"ITEM: TIME") and not line.startswith(b"ITEM: TIMESTEP"):
                time = float(fh.readline())
                line = fh.readline()
            if not line.startswith(b"ITEM: TIMESTEP"):
                raise ValueError(f"{path}: expected 'ITEM: TIMESTEP', got "
                                 f"{line.decode(errors='replace').strip()!r}")
            step = int(fh.readline())
            if not fh.readline().startswith(count):
                raise ValueError(f"{path}: step {step} is not a {kind} snapshot")
            rows = int(fh.readline())
            header: list[str] = []
            line = fh.readline()
            while not line.startswith(rows_head):
                if not line:
                    raise ValueError(f"{path}: step {step} has no {rows_item} header")
                header.append(line.decode())
                line = fh.readline()
            columns = tuple(line.decode().split()[2:])
            text = b"".join(itertools.islice(fh, rows))
            yield step, time, header, columns, _rows(text, rows, len(columns), path, step)


def _rows(text: bytes, rows: int, width: int, path: str | Path, step: int,
          ) -> NDArray[np.float64]:
    """The ``rows`` lines of ``width`` numbers in ``text``, as an array (parsed in C)."""
    data = np.empty((rows, width), dtype=np.float64)
    whole = library().gw_parse_rows(text, rows, width, data.ctypes.data)
    if whole < rows:
        line = text.split(b"\n")[whole].decode(errors="replace").strip()
        what = "is truncated" if not line and whole == text.count(b"\n") else (
            f"has no {width} numbers on its row {whole + 1}: {line[:80]!r}")
        raise ValueError(f"{path}: step {step} {what}")
    return data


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
    for step, time, _, columns, data in _snapshots(path, "ENTRIES", "ENTRIES", "dump local"):
        yield LocalFrame(step, columns, data, time)


# what the granwave inputs write per contact: compute property/local patom1 patom2 as c_pid[1..2]
# and compute pair/local p1..p5 of pair gran/ep (single()'s outputs) as c_contact[1..5]
PAIR_COLUMNS = ("c_pid[1]", "c_pid[2]")
CONTACT_COLUMNS = {
    "alpha": "c_contact[1]",
    "alpha_max": "c_contact[2]",
    "force": "c_contact[3]",
    "dissipated": "c_contact[4]",
    "alpha_r": "c_contact[5]",
}


def contact_values(
    frame: LocalFrame, index: ContactIndex, quantity: str
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """One per-contact quantity of a snapshot, by the contact's column in ``index``.

    Parameters
    ----------
    frame : LocalFrame
        A snapshot of a per-contact dump of a granwave input (e.g. ``contacts.dump``).
    index : ContactIndex
        The contacts: rows of pairs it does not hold are left out (or added, if it grows).
    quantity : {"alpha", "alpha_max", "force", "dissipated", "alpha_r"}
        Which value of ``pair gran/ep``'s ``single()`` (p1..p5).

    Returns
    -------
    columns : ndarray of int
        The column of each row kept.
    values : ndarray
        The quantity on those rows.

    Raises
    ------
    KeyError
        For an unknown quantity, or a dump without the granwave per-contact columns.
    """
    if quantity not in CONTACT_COLUMNS:
        raise KeyError(f"unknown quantity {quantity!r}: expected one of "
                       f"{sorted(CONTACT_COLUMNS)}")
    columns, rows = index.columns(frame.column(PAIR_COLUMNS[0]), frame.column(PAIR_COLUMNS[1]))
    return columns, frame.column(CONTACT_COLUMNS[quantity])[rows]


def contact_frames(path: str | Path, index: ContactIndex, dt: float) -> Iterator[Frame]:
    """The snapshots of a per-contact dump as streaming-analysis frames, in time order.

    Each frame holds the force, the dissipated energy and alpha_max of every contact of
    ``index`` (force 0, the others NaN for contacts not listed, i.e. not touching). A snapshot whose
    step is not after the previous one's is skipped: a run issued in chunks writes each chunk
    boundary twice.

    Parameters
    ----------
    path : str or Path
        The dump file.
    index : ContactIndex
        The contacts (a growing index takes in new pairs as they appear; the frames then get
        longer).
    dt : float
        The time step (s): a frame's time is its step times ``dt``, unless the dump writes
        its times (an adaptive step), which are then used.
    """
    last_step: int | None = None
    count = 0
    for snap in read_local(path):
        if last_step is not None and snap.step <= last_step:
            continue
        last_step = snap.step
        k = np.zeros(0, dtype=np.int64)
        f = d = am = np.zeros(0)
        if snap.data.size:
            k, f = contact_values(snap, index, "force")
            _, d = contact_values(snap, index, "dissipated")
            _, am = contact_values(snap, index, "alpha_max")
        force = np.zeros(len(index))            # sized after a growing index took in new pairs
        dissipated = np.full(len(index), np.nan)
        alpha_max = np.full(len(index), np.nan)
        force[k] = f
        dissipated[k] = d
        alpha_max[k] = am
        time = snap.step * dt if snap.time is None else snap.time
        yield Frame(count, time, force, dissipated, alpha_max)
        count += 1


@dataclass(frozen=True)
class AtomFrame(_Table):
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
    for step, _, header, columns, data in _snapshots(path, "ATOMS", "ATOMS", "per-atom"):
        if not header or not header[0].startswith("ITEM: BOX BOUNDS"):
            raise ValueError(f"{path}: step {step} has no BOX BOUNDS")
        flags = header[0].split()[3:]
        boundary = tuple(f for f in flags if f not in ("xy", "xz", "yz", "abc", "origin"))
        box = np.array([[float(v) for v in line.split()[:2]] for line in header[1:4]])
        yield AtomFrame(step, boundary, box, columns, data)
