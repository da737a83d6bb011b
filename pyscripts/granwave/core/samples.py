"""Per-contact samples taken in-process, in binary, instead of through a text dump.

With ``-var samples 1`` the granwave inputs define ``fix samples all samples/gran_ep
${dump_every} ${out}/contacts.r%.samples`` (the plugin's fix, docs/fix_samples_gran_ep.md):
every ``dump_every`` steps each rank appends, as float64, the touching pairs of its part of
the pair's neighbour list to its spool file ``contacts.r<rank>.samples``, the rows compute
property/local patom1 patom2 and compute pair/local p1..p5 (``cutoff radius``) would list,
in their order and with their values. A record is one sample: rows of 7 doubles, a header
``step, time, rows, 0, 0, 0, 0``, then ``rows`` rows of the two IDs and the five values; the
fix flushes the spool at the end of every ``run`` (a checkpoint's recorded size is always a
record boundary).

:func:`read_samples` merges the ranks' spools into the snapshots ``dump local`` would have
written (rows in rank order, each step once) and :func:`sample_frames` turns them into the
frames of the streaming analysis, with the values rounded as the dump rounds them
(:func:`round_like_dump`), so the analysis sees the same numbers bit for bit.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.core.contacts import ContactIndex
from granwave.core.streaming import Block, Frame

FloatArray = NDArray[np.float64]

# what a merged row holds: the IDs (patom1 patom2) and p2..p4 of pair gran/ep's single()
SPOOL_COLUMNS = ("id1", "id2", "alpha_max", "force", "dissipated")
# a spooled row: the two IDs and pair gran/ep's single() values (alpha, alpha_max, force,
# dissipated, alpha_r: the dump's c_pid[1..2] and c_contact[1..5]); a record's header row is
# step, time, rows, then zeros
SPOOL_WIDTH = 7
# the columns of a spooled row that SPOOL_COLUMNS keeps
_KEPT = np.array([0, 1, 3, 4, 5])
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


def _records(path: Path) -> tuple[FloatArray, list[tuple[int, float, int, int]]]:
    """The rows of one spool file, and its records: step, time, the row after the record's
    header, and its rows."""
    data = np.fromfile(path, dtype=np.float64)
    if data.size % SPOOL_WIDTH:
        raise ValueError(f"{path}: truncated record ({data.size} values, not a multiple of "
                         f"{SPOOL_WIDTH})")
    data = data.reshape(-1, SPOOL_WIDTH)
    out = []
    at = 0
    while at < data.shape[0]:
        step, time, rows = data[at, :3].tolist()
        end = at + 1 + int(rows)
        if end > data.shape[0]:
            raise ValueError(f"{path}: the record of step {int(step)} is truncated")
        out.append((int(step), float(time), at + 1, int(rows)))
        at = end
    return data, out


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
    blocks, base = [], 0
    merged: dict[int, tuple[float, list[tuple[int, int]]]] = {}
    for path in paths:
        data, records = _records(path)
        seen: set[int] = set()
        for step, time, at, n in records:
            if step in seen:
                continue
            seen.add(step)
            merged.setdefault(step, (time, []))[1].append((base + at, n))
        blocks.append(data)
        base += data.shape[0]
    flat = np.concatenate(blocks) if len(blocks) > 1 else blocks[0]
    steps = np.array(sorted(merged), dtype=np.int64)
    times = np.array([merged[s][0] for s in steps.tolist()])
    parts = [part for s in steps.tolist() for part in merged[s][1]]
    firsts = np.array([a for a, _ in parts], dtype=np.int64)
    sizes = np.array([n for _, n in parts], dtype=np.int64)
    start = np.zeros(steps.size + 1, dtype=np.int64)
    start[1:] = np.cumsum([sum(n for _, n in merged[s][1]) for s in steps.tolist()])
    # the rows of every kept record, in snapshot order, gathered at once
    where = np.repeat(firsts - (np.cumsum(sizes) - sizes), sizes) + np.arange(
        int(sizes.sum()), dtype=np.int64)
    rows = flat[where[:, None], _KEPT[None, :]]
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
        self._whole: Block | None = None

    def __call__(self) -> Iterator[Frame]:
        for block in self.blocks():
            yield from block.frames()

    def blocks(self) -> Iterator[Block]:
        """The frames a block at a time (the analyses take them so, :class:`Block`); a run
        that fits in one block is filled once for all the passes."""
        if self._whole is not None:
            yield self._whole
            return
        built = list(self._build()) if self.times.size * self.n <= BLOCK_VALUES else None
        if built is not None and len(built) == 1:
            self._whole = built[0]
        yield from built if built is not None else self._build()

    def _build(self) -> Iterator[Block]:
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
            yield Block(j0, self.times[j0:j1], force, dissipated, alpha_max)


def sample_frames(samples: Samples, index: ContactIndex, dt: float | None,
                  round_values: bool = True) -> Iterator[Frame]:
    """One pass of :class:`SampleFrames` over the samples."""
    return SampleFrames(samples, index, dt, round_values)()


def spool_sizes(work: Path) -> dict[str, int]:
    """Sizes of the spools in ``work`` (for messages and tests)."""
    return {p.name: os.path.getsize(p) for p in work.glob(f"contacts.r*{SUFFIX}")}
