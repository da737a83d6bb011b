"""Per-contact analysis of force histories, one frame at a time.

The pattern is MDAnalysis' ``AnalysisBase``: an analysis allocates its state in ``_prepare``,
updates it in ``_single_frame`` and finishes in ``_conclude``, leaving what it found in
``results``. Each analysis here keeps a few numbers per contact, so the memory of analysing a
run is set by the number of contacts, not by contacts x samples; a force history is never held
whole (except the bounded window :class:`Window` keeps for figures).

A frame (:class:`Frame`) is one sample of every contact of a :class:`~granwave.core.contacts.
ContactIndex`: the force (zero for contacts not touching), the dissipated energy and whether
the contact was listed. Frames come from a dump (:func:`granwave.core.dumps.contact_frames`) or
from a force matrix (:func:`frames_from_history`); the results are the same.

:func:`analyse_contacts` runs the standard analyses in three passes over the frames (peaks;
arrivals, leading pulses and the peaks of the run cut at ``settle_at``; the arrivals of the cut
run) and returns :class:`~granwave.core.contacts.ContactResults`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from granwave.core.contacts import ContactResults, reached

FloatArray = NDArray[np.float64]

# thresholds of the leading pulse (fractions of a force), see LeadingPulse
LEAD_MIN_FRACTION = 0.02
LEAD_GAP = 0.05
LEAD_TOL = 0.01


@dataclass(frozen=True)
class Frame:
    """One sample of every contact.

    Attributes
    ----------
    index : int
        Position of the frame in its sequence, from 0.
    time : float
        Its time (s).
    force : ndarray
        Normal force of each contact (N); 0 where the contact was not listed.
    dissipated : ndarray
        Energy dissipated in each contact (J); NaN where it was not listed.
    alpha_max : ndarray, optional
        Largest overlap of each contact so far as the pair style reports it (m; for a contact
        that never yielded, its current overlap); NaN where not listed. None when unknown.
    """

    index: int
    time: float
    force: FloatArray
    dissipated: FloatArray
    alpha_max: FloatArray | None = None


@dataclass(frozen=True)
class Block:
    """Consecutive frames' forces at once (rows are frames, as :class:`Frame`'s force arrays
    stacked): ``first`` is the index of the first, ``times`` their times. The other per-contact
    values come from the same source as :class:`Listed` rows."""

    first: int
    times: FloatArray
    force: FloatArray

    def frames(self) -> Iterator[Frame]:
        """The block's frames one by one (without dissipation: NaN, and no alpha_max)."""
        missing = np.full(self.force.shape[1:], np.nan)
        for j in range(self.times.size):
            yield Frame(self.first + j, float(self.times[j]), self.force[j], missing)

    def cut(self, start: int, stop: int | None = None) -> Block:
        """Frames ``start:stop`` of the block."""
        part = slice(start, stop)
        return Block(self.first + start, self.times[part], self.force[part])


@dataclass(frozen=True)
class Listed:
    """The rows a source of blocks listed, in frame order: row ``r`` is contact ``col[r]``
    (-1: a pair outside the index) in the frame whose rows are ``start[j]:start[j + 1]``.

    ``values`` holds each row's ``alpha_max`` and ``dissipated`` as the source has them;
    ``read`` turns values into what a frame would carry (the dump's rounding, done only on the
    values an analysis keeps: a non-decreasing map, so the largest of the values read is the
    value read of the largest).
    """

    times: FloatArray
    start: NDArray[np.int64]
    col: NDArray[np.int64]
    values: Mapping[str, FloatArray]
    read: Callable[[FloatArray], FloatArray]

    def upto(self, until: float) -> int:
        """The number of rows of the frames whose time is at most ``until``."""
        return int(self.start[int(np.searchsorted(self.times, until, side="right"))])


def _upto(block: Block, until: float) -> Block:
    """The frames of ``block`` whose time is at most ``until`` (times only grow)."""
    keep = int(np.searchsorted(block.times, until, side="right"))
    return block if keep == block.times.size else block.cut(0, keep)


class FrameAnalysis:
    """Base of the analyses: ``run(frames)`` calls ``_prepare``, ``_single_frame`` per frame
    and ``_conclude``, and returns ``self.results`` (a dict).

    A source of frames that has a ``blocks()`` method (:class:`granwave.core.samples.
    SampleFrames`) is taken a :class:`Block` of forces at a time: ``_block`` then updates the
    state with all its frames at once, with the same operations on the same values as
    ``_single_frame`` frame by frame (the results are equal bit for bit); by default it does
    call ``_single_frame`` per frame. The source's other values come as its ``listed()`` rows
    (:class:`Listed`), which an analysis that reads them (:attr:`needs` names them) takes at
    once in ``_listed`` instead of the blocks.
    """

    needs: frozenset[str] = frozenset()

    def __init__(self, n_contacts: int) -> None:
        if n_contacts < 0:
            raise ValueError(f"n_contacts must be >= 0, got {n_contacts}")
        self.n = n_contacts
        self.results: dict[str, object] = {}

    def run(self, frames: Iterable[Frame]) -> dict[str, object]:
        """Analyse ``frames`` in order and return the results."""
        self._prepare()
        blocks = getattr(frames, "blocks", None)
        if blocks is not None and self.needs:
            self._listed(frames.listed())  # type: ignore[attr-defined]
        elif blocks is not None:
            for block in blocks():
                if block.force.shape[1:] != (self.n,):
                    raise ValueError(f"frames from {block.first} have {block.force.shape[1:]} "
                                     f"forces, expected ({self.n},)")
                if block.times.size:
                    self._block(block)
        else:
            for frame in frames:
                if frame.force.shape != (self.n,):
                    raise ValueError(f"frame {frame.index} has {frame.force.shape} forces, "
                                     f"expected ({self.n},)")
                self._single_frame(frame)
        self._conclude()
        return self.results

    def _listed(self, listed: Listed) -> None:
        """Update the state with a source's listed rows (an analysis with :attr:`needs`)."""
        raise NotImplementedError(f"{type(self).__name__} reads {sorted(self.needs)}, which "
                                  "blocks of frames do not carry, and has no _listed")

    def _block(self, block: Block) -> None:
        """Update the state with the frames of ``block`` (by default one at a time)."""
        for frame in block.frames():
            self._single_frame(frame)

    def _prepare(self) -> None:
        """Allocate the state (before the first frame)."""

    def _single_frame(self, frame: Frame) -> None:
        """Update the state with one frame."""
        raise NotImplementedError

    def _conclude(self) -> None:
        """Turn the state into ``results`` (after the last frame)."""


def parabola_peak(fm: FloatArray, f0: FloatArray, fp: FloatArray, inner: NDArray[np.bool_],
                  ) -> FloatArray:
    """Maximum of the parabola through (-1, fm), (0, f0), (1, fp) where ``inner`` and concave,
    else ``f0``."""
    peak = np.array(f0, dtype=float, copy=True)
    curv = fm - 2.0 * f0 + fp
    ok = inner & (curv < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = 0.5 * (fm - fp) / curv
        top = f0 - 0.25 * (fm - fp) * delta
    peak[ok] = top[ok]
    return peak


class Peaks(FrameAnalysis):
    """Largest force of each contact (first sample of the maximum), refined by a parabola.

    Samples are taken every ``sample_every`` steps, so the sampled maximum undershoots the true
    peak by up to ~(pi dt_s / w)^2 / 2 for a pulse of width w; the parabola through the top
    sample and its two neighbours removes most of that. Where the top sample is the first or
    the last, or the three are not concave, the sampled maximum is kept.

    Results: ``peak``, ``peak_refined``, ``times`` (of every frame), ``last_time``.
    """

    def __init__(self, n_contacts: int, until: float = np.inf) -> None:
        super().__init__(n_contacts)
        self.until = until

    def _prepare(self) -> None:
        self.top = np.zeros(self.n)
        self.left = np.zeros(self.n)
        self.right = np.zeros(self.n)
        self.at = np.zeros(self.n, dtype=np.int64)
        self.pending = np.zeros(self.n, dtype=bool)
        self.prev = np.zeros(self.n)
        self.times: list[float] = []

    def _single_frame(self, frame: Frame) -> None:
        if frame.time > self.until:
            return
        f = frame.force
        if not self.times:
            self.top[:] = f
            self.left[:] = f
            self.pending[:] = True
        else:
            self.right[self.pending] = f[self.pending]
            self.pending[:] = False
            new = f > self.top
            self.top[new] = f[new]
            self.left[new] = self.prev[new]
            self.at[new] = len(self.times)
            self.pending[new] = True
        self.prev[:] = f
        self.times.append(frame.time)

    def _block(self, block: Block) -> None:
        block = _upto(block, self.until)
        f = block.force
        if not f.shape[0]:
            return
        if not self.times:             # the first frame sets the state
            self._single_frame(next(block.frames()))
            if f.shape[0] == 1:
                return
            block = block.cut(1)
            f = block.force
        m, g0 = f.shape[0], len(self.times)
        cols = np.arange(self.n)
        # the block's first maximum is the last sample of each contact that exceeds its top
        at = f.argmax(axis=0)
        top = f[at, cols]
        new = top > self.top
        old_pending = self.pending & ~new
        self.right[old_pending] = f[0, old_pending]
        self.pending[old_pending] = False
        before = np.where(at > 0, f[np.maximum(at - 1, 0), cols], self.prev)
        after = f[np.minimum(at + 1, m - 1), cols]
        self.top[new] = top[new]
        self.left[new] = before[new]
        self.at[new] = g0 + at[new]
        inside = new & (at < m - 1)
        self.right[inside] = after[inside]
        self.pending[new] = at[new] == m - 1
        self.prev[:] = f[-1]
        self.times.extend(block.times.tolist())

    def _conclude(self) -> None:
        inner = (self.at > 0) & ~self.pending
        self.results = {"peak": self.top.copy(),
                        "peak_refined": parabola_peak(self.left, self.top, self.right, inner),
                        "times": np.asarray(self.times, dtype=float),
                        "last_time": self.times[-1] if self.times else np.nan}


class Arrivals(FrameAnalysis):
    """Time each contact's force first reaches ``level`` (linear interpolation between samples).

    Contacts where ``mask`` is False, or whose level is never reached, get NaN. A level reached
    at the first frame gives that frame's time. Results: ``arrival``.
    """

    def __init__(self, level: FloatArray, mask: NDArray[np.bool_], until: float = np.inf,
                 ) -> None:
        super().__init__(level.size)
        self.level = level
        self.mask = mask
        self.until = until

    def _prepare(self) -> None:
        self.arrival = np.full(self.n, np.nan)
        self.waiting = self.mask.copy()
        self.prev = np.zeros(self.n)
        self.prev_time = np.nan
        self.first = True

    def _single_frame(self, frame: Frame) -> None:
        if frame.time > self.until:
            return
        f = frame.force
        hit = self.waiting & (f >= self.level)
        if hit.any():
            if self.first:
                self.arrival[hit] = frame.time
            else:
                f0, f1 = self.prev[hit], f[hit]
                self.arrival[hit] = self.prev_time + (self.level[hit] - f0) / (f1 - f0) * (
                    frame.time - self.prev_time)
            self.waiting[hit] = False
        self.prev[:] = f
        self.prev_time = frame.time
        self.first = False

    def _block(self, block: Block) -> None:
        block = _upto(block, self.until)
        f, t = block.force, block.times
        m = f.shape[0]
        if not m:
            return
        cols = np.arange(self.n)
        hits = self.waiting[None, :] & (f >= self.level[None, :])
        r = hits.argmax(axis=0)
        hit = hits[r, cols]
        if hit.any():
            k = np.flatnonzero(hit)
            rk = r[k]
            first = (rk == 0) & self.first
            if first.any():
                self.arrival[k[first]] = t[0]
            rest = ~first
            k, rk = k[rest], rk[rest]
            f1 = f[rk, k]
            f0 = np.where(rk > 0, f[np.maximum(rk - 1, 0), k], self.prev[k])
            t1 = t[rk]
            t0 = np.where(rk > 0, t[np.maximum(rk - 1, 0)], self.prev_time)
            self.arrival[k] = t0 + (self.level[k] - f0) / (f1 - f0) * (t1 - t0)
            self.waiting[hit] = False
        self.prev[:] = f[-1]
        self.prev_time = float(t[-1])
        self.first = False

    def _conclude(self) -> None:
        self.results = {"arrival": self.arrival}


# states of LeadingPulse
_WAIT, _CLIMB, _DESCEND, _DONE = 0, 1, 2, 3


class LeadingPulse(FrameAnalysis):
    """The leading pulse of each contact and whether later waves merge with or overtake it.

    The leading pulse is the first local maximum of the force history that exceeds
    ``min_fraction`` of the contact's largest force ``top`` (which skips the rounding-level
    forces of beads placed just touching): from the first sample above that, the force is
    followed while it does not decrease. After the peak the force is followed while it does not
    increase, to a first local minimum; if that minimum is at most ``gap`` times the leading
    peak the pulse is *separated*, otherwise a trailing wave has merged with it. A contact is
    *overtaken* when ``top`` exceeds the leading peak by more than ``tol``.

    Results: ``first_peak`` (refined as :class:`Peaks` does, NaN where ``top`` is not > 0),
    ``separated``, ``overtaken``.
    """

    def __init__(self, top: FloatArray, min_fraction: float = LEAD_MIN_FRACTION,
                 gap: float = LEAD_GAP, tol: float = LEAD_TOL) -> None:
        if not (0 < min_fraction < 1 and 0 < gap < 1 and tol >= 0):
            raise ValueError("need 0 < min_fraction < 1, 0 < gap < 1 and tol >= 0")
        super().__init__(top.size)
        self.top = top
        self.min_fraction, self.gap, self.tol = min_fraction, gap, tol

    def _prepare(self) -> None:
        n = self.n
        self.state = np.where(self.top > 0, _WAIT, _DONE)
        self.hj = np.full(n, np.nan)     # the leading peak's sample
        self.hjm = np.full(n, np.nan)    # the sample before it (NaN: none)
        self.hjp = np.full(n, np.nan)    # the sample after it (NaN: none)
        self.hi = np.full(n, np.nan)     # the lowest sample after it, so far
        self.prev = np.full(n, np.nan)

    def _single_frame(self, frame: Frame) -> None:
        f = frame.force
        s = self.state
        # still falling after the peak, or rising again (then done)
        down = s == _DESCEND
        lower = down & (f <= self.hi)
        self.hi[lower] = f[lower]
        s[down & ~lower] = _DONE
        # climbing: still not decreasing, or past the peak
        up = s == _CLIMB
        higher = up & (f >= self.hj)
        self.hjm[higher] = self.hj[higher]
        self.hj[higher] = f[higher]
        past = up & ~higher
        self.hjp[past] = f[past]
        self.hi[past] = f[past]
        s[past] = _DESCEND
        # waiting for the first sample above min_fraction of the top
        start = (s == _WAIT) & (f >= self.min_fraction * self.top)
        self.hj[start] = f[start]
        self.hjm[start] = self.prev[start]
        s[start] = _CLIMB
        self.prev[:] = f

    def _block(self, block: Block) -> None:
        f = block.force
        m = f.shape[0]
        rows = np.arange(m)[:, None]
        cols = np.arange(self.n)
        s = self.state

        def before(r: NDArray[np.int64]) -> FloatArray:
            # each contact's sample before its row r (for row 0 the one before the block)
            return np.where(r > 0, f[np.maximum(r - 1, 0), cols], self.prev)

        def against(op: np.ufunc) -> NDArray[np.bool_]:
            # op(sample, the sample before it) at every row
            out = np.empty((m, self.n), dtype=bool, order="F")
            op(f[0], self.prev, out=out[0])
            op(f[1:], f[:-1], out=out[1:])
            return out

        def first(cond: NDArray[np.bool_], after: NDArray[np.int64],
                  ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
            # each contact's first row r > after where cond holds, and whether there is one
            mask = cond & (rows > after[None, :])
            r = mask.argmax(axis=0)
            return r, mask[r, cols]

        # waiting: the first sample above min_fraction of the top starts the climb there
        wait = s == _WAIT
        start, found = first(f >= self.min_fraction * self.top, np.full(self.n, -1))
        began = wait & found
        self.hj[began] = f[start, cols][began]
        self.hjm[began] = before(start)[began]
        # climbing (from before the block, or from the start): past the peak at the first
        # sample below the one before it
        climb = (s == _CLIMB) | began
        after = np.where(began, start, -1)
        past_at, found = first(~against(np.greater_equal), after)
        past = climb & found
        still = climb & ~found
        hjm_at = np.maximum(past_at - 1, 0)
        moved = past & (past_at >= 1)
        self.hjm[moved] = before(hjm_at)[moved]
        self.hj[past] = before(past_at)[past]
        self.hjp[past] = f[past_at, cols][past]
        self.hi[past] = f[past_at, cols][past]
        self.hj[still] = f[m - 1][still]
        self.hjm[still] = before(np.full(self.n, m - 1))[still]
        # descending (from before the block, or from the peak): done at the first sample above
        # the one before it
        down = (s == _DESCEND) | past
        after = np.where(past, past_at, -1)
        done_at, found = first(~against(np.less_equal), after)
        done = down & found
        falling = down & ~found
        self.hi[done] = before(done_at)[done]
        self.hi[falling] = f[m - 1][falling]
        s[began | still] = _CLIMB
        s[falling] = _DESCEND
        s[done] = _DONE
        self.prev[:] = f[m - 1]

    def _conclude(self) -> None:
        climbing = self.state == _CLIMB
        self.hi[climbing] = self.hj[climbing]            # the run ended before the peak
        inner = np.isfinite(self.hjm) & np.isfinite(self.hjp) & (self.hjm < self.hj)
        with np.errstate(invalid="ignore"):
            first = parabola_peak(self.hjm, self.hj, self.hjp, inner)
            ok = self.top > 0
            self.results = {
                "first_peak": np.where(ok, first, np.nan),
                "separated": ok & (self.hi <= self.gap * self.hj),
                "overtaken": ok & (self.top > (1.0 + self.tol) * self.hj),
            }


class LastSeen(FrameAnalysis):
    """The last value of the dissipated energy listed for each contact (0 if never listed).

    Dissipation changes only while a contact touches, so its last listed value is final.
    Results: ``dissipated``.
    """

    needs = frozenset({"dissipated"})

    def _prepare(self) -> None:
        self.value = np.zeros(self.n)

    def _single_frame(self, frame: Frame) -> None:
        seen = np.isfinite(frame.dissipated)
        self.value[seen] = frame.dissipated[seen]

    def _listed(self, listed: Listed) -> None:
        raw = listed.values["dissipated"]
        keep = (listed.col >= 0) & np.isfinite(raw)
        last = np.full(self.n, -1, dtype=np.int64)     # each contact's last row
        np.maximum.at(last, listed.col[keep], np.flatnonzero(keep))
        ever = last >= 0
        self.value[ever] = listed.read(raw[last[ever]])

    def _conclude(self) -> None:
        self.results = {"dissipated": self.value}


class LargestOverlap(FrameAnalysis):
    """The largest ``alpha_max`` listed for each contact over the frames (0 if never listed),
    and over the frames up to time ``until``.

    A yielded contact's record only grows, so this is its final alpha_max; a contact that never
    yielded reports its current overlap, so this is its largest sampled overlap.
    Results: ``alpha_max``, ``alpha_max_until``.
    """

    needs = frozenset({"alpha_max"})

    def __init__(self, n_contacts: int, until: float = np.inf) -> None:
        super().__init__(n_contacts)
        self.until = until

    def _prepare(self) -> None:
        self.value = np.zeros(self.n)
        self.early = np.zeros(self.n)

    def _single_frame(self, frame: Frame) -> None:
        if frame.alpha_max is None:
            raise ValueError(f"frame {frame.index} carries no alpha_max")
        np.fmax(self.value, frame.alpha_max, out=self.value)
        if frame.time <= self.until:
            np.fmax(self.early, frame.alpha_max, out=self.early)

    def _listed(self, listed: Listed) -> None:
        early = slice(listed.upto(self.until))
        for state, rows in ((self.value, slice(None)), (self.early, early)):
            col, raw = listed.col[rows], listed.values["alpha_max"][rows]
            keep = col >= 0
            top = np.full(self.n, np.nan)
            np.fmax.at(top, col[keep], raw[keep])
            np.fmax(state, listed.read(top), out=state)

    def _conclude(self) -> None:
        self.results = {"alpha_max": self.value, "alpha_max_until": self.early}


class Window(FrameAnalysis):
    """The force history of the first ``contacts`` contacts, kept whole (for figures).

    Its memory is ``contacts`` x samples, bounded by the choice of ``contacts`` whatever the
    number of contacts of the run. Results: ``forces``, shape (samples, min(contacts, n)).
    """

    def __init__(self, n_contacts: int, contacts: int | None) -> None:
        super().__init__(n_contacts)
        self.width = n_contacts if contacts is None else min(int(contacts), n_contacts)

    def _prepare(self) -> None:
        self.rows: list[FloatArray] = []

    def _single_frame(self, frame: Frame) -> None:
        self.rows.append(frame.force[:self.width].copy())

    def _block(self, block: Block) -> None:
        self.rows.append(block.force[:, :self.width].copy())

    def _conclude(self) -> None:
        self.results = {"forces": (np.vstack(self.rows) if self.rows
                                   else np.zeros((0, self.width)))}


class _Together(FrameAnalysis):
    """Several analyses run in one pass over the frames (from a source of blocks, those that
    read its listed rows read them first, apart)."""

    def __init__(self, n_contacts: int, *parts: FrameAnalysis) -> None:
        super().__init__(n_contacts)
        self.parts = parts
        self.passing = parts

    def run(self, frames: Iterable[Frame]) -> dict[str, object]:
        self.passing = self.parts
        if hasattr(frames, "blocks"):
            for p in self.parts:
                if p.needs:
                    p.run(frames)
            self.passing = tuple(p for p in self.parts if not p.needs)
        return super().run(frames)

    def _prepare(self) -> None:
        for p in self.passing:
            p._prepare()

    def _single_frame(self, frame: Frame) -> None:
        for p in self.passing:
            p._single_frame(frame)

    def _block(self, block: Block) -> None:
        for p in self.passing:
            p._block(block)

    def _conclude(self) -> None:
        for p in self.passing:
            p._conclude()


def frames_from_history(times: FloatArray, forces: FloatArray,
                        dissipated: FloatArray | None = None) -> Iterator[Frame]:
    """Frames of a force matrix (samples x contacts); the dissipation, if given, in the last."""
    f = np.asarray(forces, dtype=float)
    t = np.asarray(times, dtype=float)
    if f.ndim != 2 or f.shape[0] != t.size:
        raise ValueError(f"forces must be (samples, contacts) with {t.size} samples, "
                         f"got shape {f.shape}")
    missing = np.full(f.shape[1], np.nan)
    for j in range(t.size):
        last = dissipated is not None and j == t.size - 1
        yield Frame(j, float(t[j]), f[j], np.asarray(dissipated, float) if last else missing)


@dataclass(frozen=True)
class Analysed:
    """What :func:`analyse_contacts` returns: per-contact results, sample times, the window,
    and (if asked) each contact's largest alpha_max (:class:`LargestOverlap`)."""

    contacts: ContactResults
    times: FloatArray
    window: FloatArray
    alpha_max: FloatArray | None = None


def _source(frames: Callable[[], Iterable[Frame]]) -> Iterable[Frame]:
    """A fresh pass over ``frames``: the source itself if it gives blocks, else its
    iterator."""
    return frames if hasattr(frames, "blocks") else frames()  # type: ignore[return-value]


def analyse_contacts(frames: Callable[[], Iterable[Frame]], pairs: NDArray[np.int64],
                     fraction: float = 0.01, settle_at: float = 0.75,
                     window_contacts: int | None = None, overlaps: bool = False) -> Analysed:
    """The standard per-contact analysis of a run, in three streaming passes.

    Parameters
    ----------
    frames : callable
        Returns a fresh iterator over the run's frames (it is called three times).
    pairs : array of int, shape (contacts, 2)
        Atom IDs of the frames' contacts.
    fraction : float
        Fraction of a contact's peak force that marks the arrival of the wave.
    settle_at : float
        Where to cut the run (a fraction of its last sample time) for the check that peaks
        are final (:func:`granwave.paper2013.laws.peak_settling`).
    window_contacts : int, optional
        Contacts whose whole force history is kept (the first ones; default all).
    overlaps : bool
        Also each contact's largest alpha_max, in the first pass (frames of a per-contact
        dump, which carry it).

    Returns
    -------
    Analysed
    """
    if not 0 < fraction < 1:
        raise ValueError(f"fraction must be in (0, 1), got {fraction}")
    if not 0 < settle_at < 1:
        raise ValueError(f"settle_at must be in (0, 1), got {settle_at}")
    n = int(np.asarray(pairs).shape[0])
    # pass 1: peaks, dissipation, sample times, the window
    peaks, last, window = Peaks(n), LastSeen(n), Window(n, window_contacts)
    largest = LargestOverlap(n) if overlaps else None
    _Together(n, peaks, last, window, *([largest] if largest else [])).run(_source(frames))
    if not peaks.times:
        raise ValueError("no frames to analyse")
    top = peaks.results["peak"]
    ok = reached(top)
    cut = settle_at * float(peaks.results["last_time"])
    # pass 2: arrivals, leading pulses, peaks of the cut run
    arrivals = Arrivals(fraction * top, ok)
    lead = LeadingPulse(top)
    cut_peaks = Peaks(n, until=cut)
    _Together(n, arrivals, lead, cut_peaks).run(_source(frames))
    # pass 3: arrivals in the cut run
    cut_top = cut_peaks.results["peak"]
    cut_arrivals = Arrivals(fraction * cut_top, reached(cut_top), until=cut).run(
        _source(frames))
    r = peaks.results
    contacts = ContactResults(
        pairs=np.asarray(pairs, dtype=np.int64), peak=top, peak_refined=r["peak_refined"],
        arrival=arrivals.results["arrival"], fraction=fraction,
        first_peak=lead.results["first_peak"], separated=lead.results["separated"],
        overtaken=lead.results["overtaken"], dissipated=last.results["dissipated"],
        settle_time=float(cut_peaks.results["last_time"]), settle_peak=cut_top,
        settle_peak_refined=cut_peaks.results["peak_refined"],
        settle_arrival=cut_arrivals["arrival"])
    return Analysed(contacts, r["times"], window.results["forces"],
                    None if largest is None else np.asarray(largest.results["alpha_max"]))
