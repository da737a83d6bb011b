"""The streaming per-contact analysis against whole-history computations of the same things.

The dense functions below are the definitions the analysis had when it held every force
history as a samples x contacts matrix (numpy over whole columns); the streaming analyses must
give the same numbers, bit for bit, frame by frame, on histories made to hit every branch
(plateaus at the peak, a peak on the first or the last sample, contacts never reached,
trailing waves that merge or overtake), and on a real LAMMPS dump.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granwave.chain import ChainScene, run_scene
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames, contact_values, read_local
from granwave.core.streaming import (
    Frame,
    LeadingPulse,
    Peaks,
    Window,
    analyse_contacts,
    frames_from_history,
)


def dense_refined(f: np.ndarray) -> np.ndarray:
    j = np.argmax(f, axis=0)
    cols = np.arange(f.shape[1])
    peak = f[j, cols].copy()
    inner = (j > 0) & (j < f.shape[0] - 1)
    jm, jp = np.where(inner, j - 1, j), np.where(inner, j + 1, j)
    fm, f0, fp = f[jm, cols], peak, f[jp, cols]
    curv = fm - 2.0 * f0 + fp
    ok = inner & (curv < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = 0.5 * (fm - fp) / curv
        top = f0 - 0.25 * (fm - fp) * delta
    peak[ok] = top[ok]
    return peak


def dense_arrival(t: np.ndarray, f: np.ndarray, fraction: float) -> np.ndarray:
    peak = f.max(axis=0)
    reached = peak > 1e-6 * peak.max()
    out = np.full(f.shape[1], np.nan)
    for k in np.nonzero(reached)[0]:
        level = fraction * peak[k]
        j = int(np.nonzero(f[:, k] >= level)[0][0])
        if j == 0:
            out[k] = t[0]
            continue
        f0, f1 = f[j - 1, k], f[j, k]
        out[k] = t[j - 1] + (level - f0) / (f1 - f0) * (t[j] - t[j - 1])
    return out


def dense_leading(f: np.ndarray, min_fraction: float = 0.02, gap: float = 0.05,
                  tol: float = 0.01) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = f.shape[1]
    first, separated, overtaken = np.full(n, np.nan), np.zeros(n, bool), np.zeros(n, bool)
    for k in range(n):
        h = f[:, k]
        top = h.max()
        if not top > 0:
            continue
        j = int(np.nonzero(h >= min_fraction * top)[0][0])
        while j + 1 < h.size and h[j + 1] >= h[j]:
            j += 1
        i = j
        while i + 1 < h.size and h[i + 1] <= h[i]:
            i += 1
        lo, hi = max(j - 1, 0), min(j + 2, h.size)
        first[k] = dense_refined(h[lo:hi, None])[0]
        separated[k] = h[i] <= gap * h[j]
        overtaken[k] = top > (1.0 + tol) * h[j]
    return first, separated, overtaken


def histories(seed: int = 7, samples: int = 400, contacts: int = 300) -> tuple[np.ndarray, ...]:
    """Force histories of every shape the analysis distinguishes."""
    rng = np.random.default_rng(seed)
    t = np.arange(samples) * 1e-7
    f = np.zeros((samples, contacts))
    for k in range(contacts):
        kind = k % 6
        start = rng.integers(0, samples)
        width = rng.integers(2, 60)
        s = (np.arange(samples) - start) / width
        pulse = np.where((s >= 0) & (s <= 1), np.sin(np.pi * np.clip(s, 0, 1)), 0.0)
        amp = rng.uniform(1.0, 1e4)
        if kind == 1:                                  # a trailing wave, merging or not
            s2 = (np.arange(samples) - start - rng.uniform(0.5, 2.0) * width) / width
            pulse = pulse + rng.uniform(0.3, 1.8) * np.where(
                (s2 >= 0) & (s2 <= 1), np.sin(np.pi * np.clip(s2, 0, 1)), 0.0)
        if kind == 2:                                  # a plateau at the peak
            pulse = np.minimum(pulse, 0.8)
        if kind == 3:                                  # quantised: ties everywhere
            pulse = np.round(pulse * 5) / 5
        f[:, k] = amp * pulse
        if kind == 4:                                  # rounding-level forces only
            f[:, k] = 1e-15 * pulse
    f[:, 0] = np.linspace(5.0, 0.0, samples)           # peak on the first sample
    f[:, 1] = np.linspace(0.0, 5.0, samples)           # peak on the last sample
    f[:, 2] = 0.0                                      # never touched
    dissipated = rng.uniform(0.0, 1.0, contacts)
    return t, f, dissipated


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_streaming_equals_whole_histories(seed: int) -> None:
    """Peaks, arrivals, leading pulses and the cut run, bit for bit as the dense definitions."""
    t, f, dis = histories(seed)
    pairs = ContactIndex.chain(f.shape[1] + 1).pairs
    got = analyse_contacts(lambda: frames_from_history(t, f, dis), pairs, fraction=0.01,
                           settle_at=0.75, window_contacts=17)
    c = got.contacts
    assert np.array_equal(c.peak, f.max(axis=0))
    assert np.array_equal(c.peak_refined, dense_refined(f))
    assert np.array_equal(c.arrival, dense_arrival(t, f, 0.01), equal_nan=True)
    first, separated, overtaken = dense_leading(f)
    assert np.array_equal(c.first_peak, first, equal_nan=True)
    assert np.array_equal(c.separated, separated)
    assert np.array_equal(c.overtaken, overtaken)
    assert np.array_equal(c.dissipated, dis)
    rows = t <= 0.75 * t[-1]
    assert c.settle_time == t[rows][-1]
    assert np.array_equal(c.settle_peak_refined, dense_refined(f[rows]))
    assert np.array_equal(c.settle_arrival, dense_arrival(t[rows], f[rows], 0.01),
                          equal_nan=True)
    assert np.array_equal(got.times, t)
    assert np.array_equal(got.window, f[:, :17])
    # every branch was met: separated, merged, overtaken pulses and unreached contacts
    assert c.separated.any() and (~c.separated & np.isfinite(c.first_peak)).any()
    assert c.overtaken.any() and np.isnan(c.arrival).any()


def test_leading_pulse_thresholds_change_the_answer() -> None:
    """Other thresholds give the dense definition's other answers (they are not ignored)."""
    t, f, _ = histories(4)
    top = f.max(axis=0)
    got = LeadingPulse(top, min_fraction=0.3, gap=0.2, tol=0.1).run(frames_from_history(t, f))
    first, separated, overtaken = dense_leading(f, 0.3, 0.2, 0.1)
    assert np.array_equal(got["first_peak"], first, equal_nan=True)
    assert np.array_equal(got["separated"], separated)
    assert np.array_equal(got["overtaken"], overtaken)
    default = LeadingPulse(top).run(frames_from_history(t, f))
    assert not np.array_equal(default["separated"], got["separated"])


def test_frames_must_match_the_contacts() -> None:
    frames = [Frame(0, 0.0, np.zeros(3), np.zeros(3))]
    with pytest.raises(ValueError, match=r"frame 0 has \(3,\) forces, expected \(4,\)"):
        Peaks(4).run(frames)
    with pytest.raises(ValueError, match="no frames to analyse"):
        analyse_contacts(lambda: iter(()), ContactIndex.chain(4).pairs)
    with pytest.raises(ValueError, match=r"fraction must be in \(0, 1\), got 1.5"):
        analyse_contacts(lambda: iter(frames), ContactIndex.chain(4).pairs, fraction=1.5)


def test_window_is_bounded() -> None:
    """The window keeps only its contacts, however many the frames hold."""
    t, f, _ = histories(5, samples=50, contacts=1000)
    w = Window(1000, 10).run(frames_from_history(t, f))["forces"]
    assert w.shape == (50, 10) and np.array_equal(w, f[:, :10])


def test_index_grows_in_the_order_met() -> None:
    """A growing index gives new pairs new columns; either ID order finds the same column."""
    index = ContactIndex(grow=True)
    cols, rows = index.columns(np.array([5.0, 1.0, 7.0]), np.array([2.0, 3.0, 1.0]))
    assert cols.tolist() == [0, 1, 2] and rows.all()
    assert index.pairs.tolist() == [[2, 5], [1, 3], [1, 7]]
    cols, _ = index.columns(np.array([3.0, 9.0, 2.0]), np.array([1.0, 8.0, 5.0]))
    assert cols.tolist() == [1, 3, 0] and len(index) == 4
    fixed = ContactIndex.chain(4)
    cols, rows = fixed.columns(np.array([2.0, 1.0, 4.0]), np.array([3.0, 3.0, 3.0]))
    assert cols.tolist() == [1, 2] and rows.tolist() == [True, False, True]
    with pytest.raises(ValueError, match="listed twice"):
        ContactIndex(np.array([[1, 2], [2, 1]]))


def test_dump_frames_equal_the_dump(tmp_path: Path) -> None:
    """A real chain run: the streamed results equal a dense matrix read from its dump."""
    scene = ChainScene(n_beads=30, t_end=150e-6, sample_every=20, thermo_every=500)
    result = run_scene(scene, tmp_path, window_contacts=5, dump=True)
    index = ContactIndex.chain(scene.n_beads)
    steps, rows, lost = [], [], np.zeros(len(index))
    for snap in read_local(tmp_path / "contacts.dump"):
        if steps and snap.step <= steps[-1]:
            continue
        steps.append(snap.step)
        row = np.zeros(len(index))
        if snap.data.size:
            k, force = contact_values(snap, index, "force")
            row[k] = force
            k, d = contact_values(snap, index, "dissipated")
            lost[k] = d
        rows.append(row)
    f = np.array(rows)
    t = np.array(steps) * scene.dt
    assert result.forces.shape == (t.size, 5)      # only the window is kept whole
    assert np.array_equal(result.forces, f[:, :5])
    assert np.array_equal(result.peak_forces(), f.max(axis=0))
    assert np.array_equal(result.contacts.peak_refined, dense_refined(f))
    assert np.array_equal(result.arrival_times(), dense_arrival(t, f, 0.01), equal_nan=True)
    assert np.array_equal(result.dissipated, lost)
    assert result.reached().sum() > 10                # the wave crossed a good part of it
    streamed = list(contact_frames(tmp_path / "contacts.dump", index, scene.dt))
    assert [fr.index for fr in streamed] == list(range(t.size))
    # another arrival fraction needs the whole history, which this result did not keep
    with pytest.raises(ValueError, match="holds 5 of the 29 contacts"):
        result.arrival_times(0.5)
