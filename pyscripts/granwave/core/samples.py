"""Per-contact samples taken in-process, in binary, instead of through a text dump.

With ``-var samples 1`` the granwave inputs define ``fix samples all samples/gran_ep
${dump_every} ${out}/contacts.r%.samples`` (the plugin's fix, docs/fix_samples_gran_ep.md):
every ``dump_every`` steps each rank appends, as float64, the touching pairs of its part of
the pair's neighbour list to its spool file ``contacts.r<rank>.samples``, the rows compute
property/local patom1 patom2 and compute pair/local p1..p5 (``cutoff radius``) would list,
in their order and with their values. A record is one sample: rows of 7 doubles, a header
``step, time, rows, -1, -1, -1, -1``, then ``rows`` rows of the two IDs and the five values; the
fix flushes the spool at the end of every ``run`` (a checkpoint's recorded size is always a
record boundary).

:func:`read_samples` merges the ranks' spools into the snapshots ``dump local`` would have
written (rows in rank order, each step once) and :class:`SampleFrames` turns them into the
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
from granwave.core.law import library
from granwave.core.streaming import Block, Frame, Listed

FloatArray = NDArray[np.float64]

# what a merged row holds: the IDs (patom1 patom2) and p2..p4 of pair gran/ep's single()
SPOOL_COLUMNS = ("id1", "id2", "alpha_max", "force", "dissipated")
# a spooled row: the two IDs and pair gran/ep's single() values (alpha, alpha_max, force,
# dissipated, alpha_r: the dump's c_pid[1..2] and c_contact[1..5]); a record's header row is
# step, time, rows, then HEADER_MARK (where a pair has alpha_max, never negative)
SPOOL_WIDTH = 7
HEADER_MARK = -1.0
# the columns of a spooled row that SPOOL_COLUMNS keeps
_KEPT = np.array([0, 1, 3, 4, 5])
# the significant digits of the inputs' dump_modify contacts format float %.12g, and of the
# ITEM: TIME line of a dump (written with 16)
DUMP_DIGITS = 12
TIME_DIGITS = 16
SUFFIX = ".samples"
# values per block of forces SampleFrames builds at once (8 bytes each)
BLOCK_VALUES = 2_000_000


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


def _records(path: Path) -> tuple[FloatArray, NDArray[np.int64], FloatArray,
                                  NDArray[np.int64], NDArray[np.int64]]:
    """The rows of one spool file, and of each record its step, time, the row after its
    header and its rows."""
    data = np.fromfile(path, dtype=np.float64)
    if data.size % SPOOL_WIDTH:
        raise ValueError(f"{path}: truncated record ({data.size} values, not a multiple of "
                         f"{SPOOL_WIDTH})")
    data = data.reshape(-1, SPOOL_WIDTH)
    # the header rows carry HEADER_MARK where a pair has alpha_max; they must chain up
    heads = np.flatnonzero(data[:, 3] == HEADER_MARK)
    rows = data[heads, 2].astype(np.int64)
    ends = heads + 1 + rows
    if data.shape[0] and (not heads.size or heads[0] != 0 or ends[-1] != data.shape[0]
                          or not np.array_equal(heads[1:], ends[:-1])):
        at = 0                          # name the first record that does not
        for head, end in zip(heads.tolist(), ends.tolist(), strict=True):
            if head != at or end > data.shape[0]:
                break
            at = end
        raise ValueError(f"{path}: the record at row {at} is truncated or damaged")
    return data, data[heads, 0].astype(np.int64), data[heads, 1], heads + 1, rows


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
    blocks, steps, times, firsts, sizes, ranks = [], [], [], [], [], []
    base = 0
    for rank, path in enumerate(paths):
        data, step, time, first, size = _records(path)
        once = np.unique(step, return_index=True)[1]      # each step's first record
        blocks.append(data)
        steps.append(step[once])
        times.append(time[once])
        firsts.append(first[once] + base)
        sizes.append(size[once])
        ranks.append(np.full(once.size, rank))
        base += data.shape[0]
    flat = np.concatenate(blocks) if len(blocks) > 1 else blocks[0]
    step, rank = np.concatenate(steps), np.concatenate(ranks)
    order = np.lexsort((rank, step))                      # by step, then by rank
    step, first, size = step[order], np.concatenate(firsts)[order], np.concatenate(sizes)[order]
    unique, group = np.unique(step, return_index=True)
    start = np.zeros(unique.size + 1, dtype=np.int64)
    if unique.size:
        start[1:] = np.cumsum(np.add.reduceat(size, group))
    # the rows of every kept record, in snapshot order, gathered at once
    where = np.repeat(first - (np.cumsum(size) - size), size) + np.arange(
        int(size.sum()), dtype=np.int64)
    rows = flat[where[:, None], _KEPT[None, :]]
    return Samples(unique, np.concatenate(times)[order][group], start, rows)


def round_like_dump(x: FloatArray, digits: int = DUMP_DIGITS) -> FloatArray:
    """``float(f"{v:.{digits}g}")`` of every element: what a value is once written by a LAMMPS
    dump with ``format float %.<digits>g`` and read back.

    The nearest ``digits``-digit decimal m * 10**-p is found from the double a * 10**p and
    turned into the nearest double by one correctly rounded division or product of exact
    doubles (in C, ``gw_round_like_dump`` of the granwave law library); the few elements where
    that cannot be sure (a decimal near a tie, a power of ten beyond 1e22, subnormal values)
    are formatted by printf and parsed by strtod, as the dump and its reader do.
    """
    if not 1 <= digits <= 15:
        raise ValueError(f"round_like_dump: digits must be in [1, 15], got {digits}")
    v = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty_like(v)
    library().gw_round_like_dump(v.ctypes.data, out.ctypes.data, v.size, digits)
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
        self.read = round_like_dump if round_values else _exact
        # every frame's forces are read; the other values only where an analysis keeps them
        self.force = self.read(rows[:, SPOOL_COLUMNS.index("force")])
        self.values = {name: rows[:, SPOOL_COLUMNS.index(name)]
                       for name in ("alpha_max", "dissipated")}
        self.times = (samples.steps * dt if dt is not None else
                      np.array([float(f"{t:.{TIME_DIGITS}g}") for t in samples.times.tolist()]))
        self.start = samples.start
        self.n = len(index)
        self._kept: list[Block] | None = None
        self._held = rows.size + self.force.size + self.col.size

    def __call__(self) -> Iterator[Frame]:
        listed = self.listed()
        for block in self.blocks():
            for frame in block.frames():
                a, b = int(self.start[frame.index]), int(self.start[frame.index + 1])
                col = self.col[a:b]
                keep = col >= 0
                values = {}
                for name in ("dissipated", "alpha_max"):
                    values[name] = np.full(self.n, np.nan)
                    values[name][col[keep]] = listed.read(listed.values[name][a:b][keep])
                yield Frame(frame.index, frame.time, frame.force, **values)

    def listed(self) -> Listed:
        """The listed rows of every frame, at once (for the analyses that read more than the
        forces, :attr:`granwave.core.streaming.FrameAnalysis.needs`)."""
        return Listed(self.times, self.start, self.col, self.values, self.read)

    def blocks(self) -> Iterator[Block]:
        """The frames' forces a block at a time (the analyses take them so, :class:`Block`).

        The blocks of the first pass are kept for the others when they fit in one block or
        take no more memory than the samples already do (their rows, forces and columns).
        """
        if self._kept is not None:
            yield from self._kept
            return
        size = self.times.size * self.n
        keep = size <= max(BLOCK_VALUES, self._held)
        kept = []
        for block in self._build():
            if keep:
                kept.append(block)
            yield block
        if keep:
            self._kept = kept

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
            # column-major: the analyses reduce over the frames (axis 0), contact by contact
            force = np.zeros((j1 - j0, n), order="F")
            force[frame[keep], self.col[a:b][keep]] = self.force[a:b][keep]
            yield Block(j0, self.times[j0:j1], force)


def _exact(x: FloatArray) -> FloatArray:
    """Values as LAMMPS computed them (SampleFrames without the dump's rounding)."""
    return np.asarray(x, dtype=np.float64)


def spool_sizes(work: Path) -> dict[str, int]:
    """Sizes of the spools in ``work`` (for messages and tests)."""
    return {p.name: os.path.getsize(p) for p in work.glob(f"contacts.r*{SUFFIX}")}
