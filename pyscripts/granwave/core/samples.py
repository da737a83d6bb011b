"""Per-contact samples taken in-process, in binary, instead of through a text dump.

With ``-var samples 1`` the granwave inputs define ``fix samples all external pf/callback
${dump_every} ...``: every ``dump_every`` steps LAMMPS calls :meth:`SampleSpool.callback`,
which takes the per-contact computes ``pid`` (patom1 patom2) and ``contact`` (p1..p5 of
``pair gran/ep``) of its rank through the C library and appends them, as float64, to its
rank's spool file ``contacts.r<rank>.samples``. A record is one sample: ``step, time, rows``,
then the ``rows`` x 2 IDs and the ``rows`` x 5 values, written in one ``write`` (a
checkpoint's recorded size is always a record boundary).

:func:`read_samples` merges the ranks' spools into the snapshots ``dump local`` would have
written (rows in rank order, each step once) and :func:`sample_frames` turns them into the
frames of the streaming analysis, with the values rounded as the dump rounds them
(:func:`round_like_dump`), so the analysis sees the same numbers bit for bit.
"""

from __future__ import annotations

import ctypes
import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from granwave.core.contacts import ContactIndex
from granwave.core.streaming import Frame

FloatArray = NDArray[np.float64]

# what a merged row holds, from the computes pid (c_pid[1..2]) and contact (c_contact[2..4])
SPOOL_COLUMNS = ("id1", "id2", "alpha_max", "force", "dissipated")
# the columns of compute contact (pair/local p1..p5: alpha, alpha_max, force, dissipated,
# alpha_r), all spooled
CONTACT_WIDTH = 5
# the significant digits of the inputs' dump_modify contacts format float %.12g, and of the
# ITEM: TIME line of a dump (written with 16)
DUMP_DIGITS = 12
TIME_DIGITS = 16
SUFFIX = ".samples"
# values per array of a block of frames built at once by sample_frames (8 bytes each)
BLOCK_VALUES = 2_000_000
# the powers of ten exact in double: 10**k for k <= 22
_TENS = np.array([float(10**k) for k in range(23)])


def sample_variables(dump: bool) -> dict[str, str]:
    """The ``-var`` settings of a granwave input that take the samples in-process, with the
    text dump ``contacts.dump`` too or not."""
    return {"samples": "1", "contacts_dump": "yes" if dump else "no"}


def spool_path(work: Path, rank: int) -> Path:
    """The spool file of one rank in ``work``."""
    return work / f"contacts.r{rank}{SUFFIX}"


class SampleSpool:
    """The callback of ``fix samples`` on one rank: each sample appended to its spool file.

    The callback reads the computes' arrays through the C library directly (two calls per
    compute, no numpy views): it runs inside LAMMPS' time-step loop, once per sample.

    Parameters
    ----------
    work : Path
        The run's directory.
    rank : int
        This rank (0 in a serial run).
    resume : bool
        Append to the spool (cut back to the checkpoint by the resume) instead of starting it.
    """

    def __init__(self, work: Path, rank: int = 0, resume: bool = False) -> None:
        self.path = spool_path(work, rank)
        self.resume = resume
        self.fh: Any = None

    def attach(self, lmp: Any) -> None:
        """Open the spool and hand :meth:`callback` to ``fix samples`` of ``lmp``."""
        from lammps.constants import (  # noqa: PLC0415
            LMP_SIZE_ROWS,
            LMP_STYLE_LOCAL,
            LMP_TYPE_ARRAY,
        )

        lib = lmp.lib
        sizes = lib["lammps_extract_compute"]         # a function object of its own per type
        sizes.restype = ctypes.POINTER(ctypes.c_int)
        arrays = lib["lammps_extract_compute"]
        arrays.restype = ctypes.POINTER(ctypes.POINTER(ctypes.c_double))
        thermo = lib["lammps_get_thermo"]
        thermo.restype = ctypes.c_double
        handle = lmp.lmp

        def rows() -> int:
            n = int(sizes(handle, b"contact", LMP_STYLE_LOCAL, LMP_SIZE_ROWS)[0])
            ids = int(sizes(handle, b"pid", LMP_STYLE_LOCAL, LMP_SIZE_ROWS)[0])
            if ids != n:
                raise RuntimeError(f"fix samples: compute pid lists {ids} pairs, compute "
                                   f"contact {n}: they must list the same pairs")
            return n

        def block(compute: bytes, n: int, width: int) -> bytes:
            ptr = arrays(handle, compute, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
            if not ptr:
                raise RuntimeError(f"fix samples: no local compute {compute.decode()}")
            return ctypes.string_at(ptr[0], n * width * 8)

        self._rows, self._block = rows, block
        self._time = lambda: float(thermo(handle, b"time"))
        self.fh = open(self.path, "ab" if self.resume else "wb", buffering=0)  # noqa: SIM115
        lmp.set_fix_external_callback("samples", self.callback)

    def close(self) -> None:
        """Close the spool file."""
        if self.fh is not None:
            self.fh.close()
            self.fh = None

    def callback(self, _caller: Any, step: int, _nlocal: int, _tag: Any, _x: Any,
                 f: FloatArray) -> None:
        """Append this rank's per-contact rows at ``step``; the forces fix external would add
        are zero."""
        f[:] = 0.0
        n = self._rows()
        head = struct.pack("3d", step, self._time(), n)
        body = (self._block(b"pid", n, 2) + self._block(b"contact", n, CONTACT_WIDTH)
                if n else b"")
        self.fh.write(head + body)


def remove_spools(work: Path) -> None:
    """Remove the spools in ``work`` (before a fresh start: ranks of an older run)."""
    for path in work.glob(f"contacts.r*{SUFFIX}"):
        path.unlink()


@dataclass(frozen=True)
class Samples:
    """Every sample of a run, merged over ranks: snapshot ``j`` is rows
    ``start[j]:start[j + 1]`` of ``rows`` (columns :data:`SPOOL_COLUMNS`, exact doubles)."""

    steps: NDArray[np.int64]
    times: FloatArray
    start: NDArray[np.int64]
    rows: FloatArray


def _records(path: Path) -> list[tuple[int, float, NDArray[np.float64]]]:
    """The records of one spool file: step, time and rows."""
    data = np.fromfile(path, dtype=np.float64)
    out = []
    at = 0
    while at < data.size:
        if at + 3 > data.size:
            raise ValueError(f"{path}: truncated record header at value {at}")
        step, time, rows = data[at:at + 3]
        n = int(rows)
        end = at + 3 + n * (2 + CONTACT_WIDTH)
        if end > data.size:
            raise ValueError(f"{path}: the record of step {int(step)} is truncated")
        pid = data[at + 3:at + 3 + 2 * n].reshape(n, 2)
        contact = data[at + 3 + 2 * n:end].reshape(n, CONTACT_WIDTH)
        out.append((int(step), float(time), np.column_stack([pid, contact[:, 1:4]])))
        at = end
    return out


def read_samples(work: Path) -> Samples:
    """Merge the spools of every rank in ``work`` into the snapshots of the run, in step order.

    As ``dump local`` does, a snapshot lists rank 0's rows, then rank 1's, ...; a step met again
    (a piece of a run that starts with a full setup samples its first step twice) keeps its
    first record, as :func:`granwave.core.dumps.contact_frames` keeps a dump's first snapshot.

    Raises
    ------
    ValueError
        If ``work`` has no spool, or a record is truncated.
    """
    paths = sorted(work.glob(f"contacts.r*{SUFFIX}"),
                   key=lambda p: int(p.name.removeprefix("contacts.r").removesuffix(SUFFIX)))
    if not paths:
        raise ValueError(f"no per-contact samples (contacts.r*{SUFFIX}) in {work}")
    merged: dict[int, tuple[float, list[FloatArray]]] = {}
    for path in paths:
        seen: set[int] = set()
        for step, time, rows in _records(path):
            if step in seen:
                continue
            seen.add(step)
            merged.setdefault(step, (time, []))[1].append(rows)
    steps = np.array(sorted(merged), dtype=np.int64)
    times = np.array([merged[s][0] for s in steps.tolist()])
    blocks = [np.concatenate(merged[s][1]) for s in steps.tolist()]
    sizes = np.array([b.shape[0] for b in blocks], dtype=np.int64)
    start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    rows = (np.concatenate(blocks) if blocks else np.zeros((0, len(SPOOL_COLUMNS))))
    return Samples(steps, times, start, rows)


def round_like_dump(x: FloatArray, digits: int = DUMP_DIGITS) -> FloatArray:
    """``float(f"{v:.{digits}g}")`` of every element: what a value is once written by a LAMMPS
    dump with ``format float %.<digits>g`` and read back.

    Vectorized: the nearest ``digits``-digit decimal m * 10**-p is found from the double
    a * 10**p and turned into the nearest double by one correctly rounded division or product
    of exact doubles (so for ``digits`` <= 15 only);
    the few elements where that cannot be exact (a decimal near a tie, a power of ten beyond
    1e22, subnormal values) are formatted by Python.
    """
    if digits > 15:
        raise ValueError(f"round_like_dump: digits must be <= 15, got {digits}")
    v = np.asarray(x, dtype=np.float64)
    out = v.copy()
    finite = np.isfinite(v) & (v != 0.0)
    a = np.abs(v[finite])
    e = np.floor(np.log10(a)).astype(np.int64)
    shift = digits - 1 - e                        # the decimal is m * 10**-shift
    ok = np.abs(shift) <= 22
    p = np.where(ok, shift, 0)
    up = p >= 0
    tens = _TENS[np.abs(p)]                       # exact doubles for |p| <= 22
    scaled = np.where(up, a * tens, a / tens)
    m = np.rint(scaled)
    # a fractional part near 1/2 (the rounded product or quotient errs by < 1.2e-4 below
    # 1e12), or an m outside [10**(digits-1), 10**digits) (log10 rounded across a power of
    # ten): by Python
    ok &= np.abs(np.abs(scaled - m) - 0.5) > 1e-3
    ok &= (m >= 10 ** (digits - 1)) & (m < 10 ** digits)
    r = np.where(up, m / tens, m * tens)          # m exact (< 2**53): one correct rounding
    r = np.copysign(r, v[finite])
    bad = np.flatnonzero(~ok)
    if bad.size:
        vals = v[finite][bad]
        r[bad] = [float(f"{t:.{digits}g}") for t in vals.tolist()]
    out[finite] = r
    return out


class SampleFrames:
    """The snapshots of :func:`read_samples` as streaming-analysis frames, as
    :func:`granwave.core.dumps.contact_frames` makes them of a dump: each call gives a fresh
    iterator over them (the analysis passes over them three times; the columns and the
    rounding are found once).

    Parameters
    ----------
    samples : Samples
        The run's samples.
    index : ContactIndex
        The contacts (a growing index takes in every pair of the run at once, in the order
        met, as a dump read frame by frame would add them).
    dt : float or None
        A fixed time step (s): a frame's time is its step times ``dt``, as for a dump without
        times; None (an adaptive step): the time LAMMPS had, rounded as a dump writes it.
    round_values : bool
        Round the values as the inputs' dump does (%.12g), so that the results equal those
        of the dump bit for bit; False keeps LAMMPS' exact doubles.
    """

    def __init__(self, samples: Samples, index: ContactIndex, dt: float | None,
                 round_values: bool = True) -> None:
        rows = samples.rows
        columns, found = index.columns(rows[:, 0], rows[:, 1])
        self.col = np.full(rows.shape[0], -1, dtype=np.int64)
        self.col[found] = columns
        self.values = round_like_dump(rows[:, 2:5]) if round_values else rows[:, 2:5]
        self.times = (samples.steps * dt if dt is not None else
                      np.array([float(f"{t:.{TIME_DIGITS}g}") for t in samples.times.tolist()]))
        self.start = samples.start
        self.n = len(index)

    def __call__(self) -> Iterator[Frame]:
        n, frames = self.n, self.times.size
        sizes = np.diff(self.start)
        # frames are filled a block at a time (one scatter per block), its memory bounded
        per_block = max(1, BLOCK_VALUES // max(1, n))
        for j0 in range(0, frames, per_block):
            j1 = min(frames, j0 + per_block)
            a, b = int(self.start[j0]), int(self.start[j1])
            frame = np.repeat(np.arange(j1 - j0), sizes[j0:j1])
            keep = self.col[a:b] >= 0
            at, k, v = frame[keep], self.col[a:b][keep], self.values[a:b][keep]
            force = np.zeros((j1 - j0, n))
            dissipated = np.full((j1 - j0, n), np.nan)
            alpha_max = np.full((j1 - j0, n), np.nan)
            force[at, k] = v[:, 1]
            dissipated[at, k] = v[:, 2]
            alpha_max[at, k] = v[:, 0]
            for j in range(j1 - j0):
                yield Frame(j0 + j, float(self.times[j0 + j]), force[j], dissipated[j],
                            alpha_max[j])


def sample_frames(samples: Samples, index: ContactIndex, dt: float | None,
                  round_values: bool = True) -> Iterator[Frame]:
    """One pass of :class:`SampleFrames` over the samples."""
    return SampleFrames(samples, index, dt, round_values)()


def spool_sizes(work: Path) -> dict[str, int]:
    """Sizes of the spools in ``work`` (for messages and tests)."""
    return {p.name: os.path.getsize(p) for p in work.glob(f"contacts.r*{SUFFIX}")}
