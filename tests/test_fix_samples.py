"""fix samples/gran_ep: the per-contact spool the granwave inputs write instead of a text dump.

That its rows equal the dump's (compute property/local + pair/local, ``cutoff radius``) bit for
bit, in chains, packings and on two ranks, is tests/test_samples.py. Here: the record layout
against closed forms on three beads, when records are written, and bad input.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.core.law import effective_modulus
from granwave.core.samples import read_samples, spool_path
from tests.conftest import BRASS
from tests.test_errors import beads

Factory = Callable[..., Any]

E, NU, R = BRASS["E"], BRASS["nu"], BRASS["R"]
# beads 1-2 overlap by ALPHA (well below yield: Hertz), beads 2-3 are GAP apart
ALPHA = 1e-7
GAP = 1e-6


def three_beads(lmp: Any) -> None:
    """Three brass beads on x: 1 and 2 overlapping by ALPHA, 3 apart from 2 by GAP."""
    x2 = 2 * R - ALPHA
    lmp.commands_string(beads([0.0, x2, x2 + 2 * R + GAP])
                        + "timestep 1e-12\nfix move all nve\n")


def test_record_holds_the_touching_pairs_with_their_hertz_force(lammps_factory: Factory,
                                                              tmp_path: Path) -> None:
    """One record per multiple of N (the run's first step too); only the touching pair is a
    row, and its force is Hertz's closed form."""
    lmp = lammps_factory()
    three_beads(lmp)
    lmp.command(f"fix s all samples/gran_ep 5 {tmp_path}/contacts.r%.samples")
    lmp.command("run 10")
    lmp.command("unfix s")        # closes the spool
    samples = read_samples(tmp_path)
    assert samples.steps.tolist() == [0, 5, 10]
    # dt = 1e-12 s: the beads move by ~1e-18 m in 10 steps, so the overlap is ALPHA to 1e-9
    rows = samples.rows[samples.start[0]:samples.start[1]]
    assert rows.shape == (1, 5)
    assert sorted(rows[0, :2].tolist()) == [1.0, 2.0]
    rstar = R / 2
    hertz = 4.0 / 3.0 * effective_modulus(E, NU) * np.sqrt(rstar) * ALPHA**1.5
    # alpha_max of an elastic contact is its overlap; float rounding of x2 = 2R - ALPHA
    # (about 1e-18 m of 1e-2 m) limits the overlap to ~1e-10 relative, the force to 1.5x that
    assert rows[0, 2] == pytest.approx(ALPHA, rel=1e-9)
    assert rows[0, 3] == pytest.approx(hertz, rel=1e-9)
    assert rows[0, 4] == 0.0      # nothing dissipated below yield
    assert samples.times.tolist() == [0.0, 5e-12, 10e-12]


def test_append_keeps_earlier_records(lammps_factory: Factory, tmp_path: Path) -> None:
    """``append yes`` (a resumed run, from step 5) adds to the spool; without it the spool
    starts anew. A step written twice (the resumed run samples its first step) is read once."""
    path = spool_path(tmp_path, 0)
    record = 8 * 7 * 2                   # a header row and one pair (7 doubles each)
    for first, append, expected, records in ((0, "no", [0, 5], 2), (5, "yes", [0, 5, 10], 4),
                                             (0, "no", [0, 5], 2)):
        lmp = lammps_factory()
        three_beads(lmp)
        lmp.command(f"reset_timestep {first}")
        lmp.command(f"fix s all samples/gran_ep 5 {path} append {append}")
        lmp.command("run 5")
        lmp.close()
        assert path.stat().st_size == records * record
        assert read_samples(tmp_path).steps.tolist() == expected


def test_cut_spool_is_an_error(lammps_factory: Factory, tmp_path: Path) -> None:
    """A spool cut inside a record (a run killed mid-write, not resumed) is refused by name,
    not read as a short sample."""
    lmp = lammps_factory()
    three_beads(lmp)
    path = spool_path(tmp_path, 0)
    lmp.command(f"fix s all samples/gran_ep 5 {path}")
    lmp.command("run 10")
    lmp.close()
    whole = path.read_bytes()
    path.write_bytes(whole[:-8])
    with pytest.raises(ValueError, match="truncated record"):
        read_samples(tmp_path)
    path.write_bytes(whole[:-8 * 7])        # the last record's pair row gone
    with pytest.raises(ValueError, match="the record at row 4 is truncated or damaged"):
        read_samples(tmp_path)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ("0 out.samples", "N \\(steps between samples\\) must be > 0, got 0"),
        ("-5 out.samples", "N \\(steps between samples\\) must be > 0, got -5"),
        ("5", "expects: ID group samples/gran_ep N FILE \\[append yes\\|no\\], got 1 values"),
        ("5 out.samples every 2", "Unknown fix samples/gran_ep keyword every: expected append"),
        ("5 /nonexistent/dir/out.samples", "cannot open /nonexistent/dir/out.samples"),
    ],
)
def test_bad_fix_is_refused_by_name(lammps_factory: Factory, tmp_path: Path, args: str,
                                    message: str) -> None:
    """Each bad argument stops at the fix command, with the value named."""
    lmp = lammps_factory()
    three_beads(lmp)
    lmp.command(f"shell cd {tmp_path}")
    with pytest.raises(Exception, match=message):
        lmp.command(f"fix s all samples/gran_ep {args}")


def test_other_pair_style_is_refused_at_run(lammps_factory: Factory, tmp_path: Path) -> None:
    """The values are gran/ep's single(): another pair style stops the run before its start."""
    lmp = lammps_factory()
    three_beads(lmp)
    lmp.commands_list(["pair_style zero 0.01", "pair_coeff * *",
                       f"fix s all samples/gran_ep 5 {tmp_path}/s.samples"])
    with pytest.raises(Exception, match="requires pair_style gran/ep, got pair style zero"):
        lmp.command("run 1")
