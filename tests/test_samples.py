"""The per-contact samples taken in-process (granwave.core.samples) against the text dump.

The dump path is the independent calculation: LAMMPS writes ``contacts.dump`` (%.12g) in the
same run (``dump=True``), the dump reader and the streaming analysis read it as granwave did
before the samples, and every result must be equal bit for bit (the samples are rounded as the
dump rounds them). Runs: chains at a fixed and an adaptive step, a striker chain, a thornton
chain, a chain against a rigid wall, a packing; under MPI a packing on two ranks (the ranks'
spools merged).
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from granwave.chain import ChainScene, run_scene
from granwave.core import samples as samples_module
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_frames
from granwave.core.samples import (
    SampleFrames,
    Samples,
    read_samples,
    round_like_dump,
    spool_path,
)
from granwave.core.streaming import (
    Analysed,
    Frame,
    FrameAnalysis,
    LargestOverlap,
    LastSeen,
    analyse_contacts,
)
from granwave.packing import PackingScene, run_packing
from tests.conftest import BIN


def bitwise(a: object, b: object) -> bool:
    x, y = np.asarray(a), np.asarray(b)
    return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def differing(a: Analysed, b: Analysed) -> list[str]:
    """The fields of two analyses that are not equal bit for bit."""
    names = [f.name for f in dataclasses.fields(a.contacts)
             if not bitwise(getattr(a.contacts, f.name), getattr(b.contacts, f.name))]
    return names + [n for n in ("times", "window", "alpha_max")
                    if not bitwise(getattr(a, n), getattr(b, n))]


def test_round_like_dump_is_python_formatting() -> None:
    """The rounding equals float(f"{x:.12g}") bit for bit: random values over 40
    decades, both signs, and the edge cases (ties, powers of ten, 13-digit carries,
    subnormals, zeros, infinities)."""
    rng = np.random.default_rng(7)
    x = np.concatenate([
        rng.standard_normal(200_000) * 10.0 ** rng.integers(-25, 15, 200_000),
        rng.integers(0, 10**12, 10_000) / 10.0 ** rng.integers(0, 20, 10_000),
        (rng.integers(10**11, 10**12, 10_000) + 0.5) * 10.0 ** rng.integers(-20, 5, 10_000),
        [0.0, -0.0, 5e-324, 1e-310, 1e-300, 1e300, np.inf, -np.inf, 999999999999.5,
         9999999999995.0, 0.1, 1 / 3, 2.5, 1e22, 1e23, 1e-22, 1e-23],
    ])
    expected = np.array([float(f"{v:.12g}") for v in x.tolist()])
    assert bitwise(round_like_dump(x), expected)
    # the shape is kept (the samples' three value columns are rounded at once)
    assert bitwise(round_like_dump(x[:3000].reshape(1000, 3)), expected[:3000].reshape(1000, 3))
    # other digit counts, where the tie margin grows with 10**digits (15: most are formatted)
    for digits in (1, 6, 15):
        part = x[::50]
        assert bitwise(round_like_dump(part, digits),
                       np.array([float(f"{v:.{digits}g}") for v in part.tolist()])), digits
    nan = round_like_dump(np.array([np.nan]))
    assert np.isnan(nan[0])
    for digits in (0, 16):
        with pytest.raises(ValueError, match=f"digits must be in \\[1, 15\\], got {digits}"):
            round_like_dump(x, digits)


def test_listed_rows_by_hand() -> None:
    """The analyses that read the listed rows at once, on rows written by hand: two contacts
    of a 3-bead chain over three frames, contact 1 listed in frames 0 and 2, contact 0 (beads
    2-3 written the other way round) in frame 1 only, and a pair outside the chain."""
    rows = np.array([[1, 2, 5e-9, 10.0, 4e-6],       # frame 0: contact 0 (beads 1-2)
                     [3, 2, 7e-9, 20.0, 3e-6],       # frame 1: contact 1 (beads 2-3)
                     [1, 3, 9e-9, 30.0, 9e-6],       # frame 1: no contact of the chain
                     [1, 2, 4e-9, 5.0, 2e-6]])       # frame 2: contact 0 again, unloading
    samples = Samples(steps=np.array([0, 10, 20]), times=np.array([0.0, 1.0, 2.0]),
                      start=np.array([0, 1, 3, 4]), rows=rows)
    frames = SampleFrames(samples, ContactIndex.chain(3), dt=0.1)
    last = LastSeen(2).run(frames)["dissipated"]
    assert last.tolist() == [2e-6, 3e-6]             # the last listed, not the largest
    seen = LargestOverlap(2, until=1.5).run(frames)   # until: frames 0 and 1 (t 0, 1)
    assert seen["alpha_max"].tolist() == [5e-9, 7e-9]
    assert seen["alpha_max_until"].tolist() == [5e-9, 7e-9]
    early = LargestOverlap(2, until=0.5).run(frames)["alpha_max_until"]
    assert early.tolist() == [5e-9, 0.0]             # contact 1 not listed yet

    class Needy(FrameAnalysis):
        needs = frozenset({"dissipated"})

        def _single_frame(self, frame: Frame) -> None:
            pass

    # an analysis that reads more than the forces, without a _listed, is refused by name
    with pytest.raises(NotImplementedError, match=r"Needy reads \['dissipated'\], which blocks"):
        Needy(2).run(frames)


@pytest.mark.parametrize("kind", ["fixed", "adaptive", "striker", "thornton", "wall"])
def test_chain_samples_equal_the_dump(tmp_path: Path, kind: str,
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """A chain whose run also writes the dump: the analysis of its samples equals the
    analysis of its dump bit for bit, and a run without the dump writes none and gives the
    same result."""
    kw: dict = {"n_beads": 40, "t_end": 150e-6, "target_error": 1e-3, "sample_every": 5}
    if kind == "adaptive":
        kw["adaptive"] = True
    if kind == "striker":
        kw.update(load="striker", v=1.0, P=None)
    if kind == "thornton":
        kw["model"] = "thornton"
    if kind == "wall":
        kw["wall"] = "rigid"
    scene = ChainScene(**kw)
    work = tmp_path / "dumped"
    result = run_scene(scene, work, window_contacts=10, dump=True)
    index = ContactIndex.chain(scene.n_beads)           # as granwave.chain.run does
    text = analyse_contacts(lambda: contact_frames(work / "contacts.dump", index, scene.dt),
                            index.pairs, window_contacts=10, overlaps=True)
    frames = SampleFrames(read_samples(work), index, None if scene.adaptive else scene.dt)
    spooled = analyse_contacts(frames, index.pairs, window_contacts=10, overlaps=True)
    assert text.times.size > 50
    assert differing(text, spooled) == []
    # frame by frame (the alpha_max and dissipation of every frame filled, not the listed
    # rows read at once)
    one_by_one = analyse_contacts(lambda: frames(), index.pairs, window_contacts=10,
                                  overlaps=True)
    assert differing(text, one_by_one) == []
    # in blocks of 1, 2 and 7 frames: the state carried from block to block
    for frames_per_block in (1, 2, 7):
        monkeypatch.setattr(samples_module, "BLOCK_VALUES", frames_per_block * len(index))
        blocked = SampleFrames(read_samples(work), index, None if scene.adaptive else scene.dt)
        again = analyse_contacts(blocked, index.pairs, window_contacts=10, overlaps=True)
        assert differing(text, again) == [], frames_per_block
    monkeypatch.undo()
    # exact doubles differ from the dump's in the last digits: the rounding is what matters
    exact = SampleFrames(read_samples(work), index, None if scene.adaptive else scene.dt,
                         round_values=False)
    unrounded = analyse_contacts(exact, index.pairs, window_contacts=10, overlaps=True)
    assert "peak" in differing(text, unrounded)
    np.testing.assert_allclose(unrounded.contacts.peak, text.contacts.peak, rtol=1e-11)
    plain = run_scene(scene, tmp_path / "plain", window_contacts=10)
    assert not (tmp_path / "plain" / "contacts.dump").exists()
    assert spool_path(tmp_path / "plain", 0).is_file()
    assert bitwise(plain.contacts.peak, result.contacts.peak)
    assert bitwise(plain.contacts.arrival, result.contacts.arrival)
    assert bitwise(plain.forces, result.forces)


def test_packing_samples_equal_the_dump(tmp_path: Path) -> None:
    """A hexagonal packing hit on one bead: contacts found in the same order, and every
    result equal to the dump's bit for bit; contacts.csv of a run without the dump is the
    same file."""
    scene = PackingScene(lattice="hex", across=9, rows=9, load="bead", t_end=60e-6,
                         target_error=1e-3)
    out = tmp_path / "dumped"
    run_packing(scene, out, dump=True)
    work = out / "lammps"
    old = ContactIndex(grow=True)
    for _ in contact_frames(work / "contacts.dump", old, scene.dt):
        pass
    old.grow = False
    text = analyse_contacts(lambda: contact_frames(work / "contacts.dump", old, scene.dt),
                            old.pairs, window_contacts=0, overlaps=True)
    samples = read_samples(work)
    new = ContactIndex(grow=True)
    new.columns(samples.rows[:, 0], samples.rows[:, 1])
    new.grow = False
    assert bitwise(new.pairs, old.pairs)
    spooled = analyse_contacts(SampleFrames(samples, new, scene.dt), new.pairs,
                               window_contacts=0, overlaps=True)
    assert int((text.contacts.peak > 0).sum()) > 20
    assert differing(text, spooled) == []
    run_packing(scene, tmp_path / "plain")
    assert not (tmp_path / "plain" / "lammps" / "contacts.dump").exists()
    for name in ("contacts.csv", "atoms.csv"):
        assert (tmp_path / "plain" / name).read_bytes() == (out / name).read_bytes(), name


@pytest.mark.mpi
def test_packing_on_two_ranks_samples_equal_the_dump(tmp_path: Path) -> None:
    """``mpiexec -n 2 granwave packing --dump``: each rank spools its own contacts; merged,
    they give the analysis of the dump LAMMPS gathered in the same run, bit for bit."""
    mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
    out = tmp_path / "mpi"
    args = [mpiexec, "-n", "2", str(BIN / "granwave"), "packing", "--lattice", "hex",
            "--across", "12", "--rows", "12", "--load", "bead", "--t-end", "60e-6",
            "--dump", "--out", str(out)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    work = out / "lammps"
    assert spool_path(work, 0).is_file() and spool_path(work, 1).is_file()
    samples = read_samples(work)
    dt = 5e-9           # frame times from the steps: any dt, the same on both sides
    old = ContactIndex(grow=True)
    for _ in contact_frames(work / "contacts.dump", old, dt):
        pass
    old.grow = False
    text = analyse_contacts(lambda: contact_frames(work / "contacts.dump", old, dt),
                            old.pairs, window_contacts=0, overlaps=True)
    spooled = analyse_contacts(SampleFrames(samples, old, dt), old.pairs,
                               window_contacts=0, overlaps=True)
    assert int((text.contacts.peak > 0).sum()) > 20
    assert differing(text, spooled) == []
