"""The log reader's loop times and timer breakdowns, on synthetic LAMMPS output."""

from __future__ import annotations

import math

import pytest

from granwave.core.logs import loop_time, run_timings

# two runs as LAMMPS prints them: the first with "post no" (loop line only), the second with
# the CPU use line and the timing breakdown; thermo lines in between must not confuse the reader
LOG = """\
run 100 start 0 stop 300 pre yes post no
   Step          Time           c_ke
         0   0                0
       100   5e-07            0.25
Loop time of 0.125 on 1 procs for 100 steps with 20 atoms

run 200 start 0 stop 300 pre no post yes
   Step          Time           c_ke
       100   5e-07            0.25
       300   1.5e-06          0.5
Loop time of 0.375 on 2 procs for 200 steps with 20 atoms

97.5% CPU use with 2 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.1        | 0.15       | 0.2        |   1.0 | 40.00
Neigh   | 0          | 0          | 0          |   0.0 |  0.00
Comm    | 0.01       | 0.02       | 0.03       |   2.0 |  5.33
Output  | 0.001      | 0.001      | 0.001      |   0.0 |  0.27
Modify  | 0.1        | 0.125      | 0.15       |   1.0 | 33.33
Other   |            | 0.079      |            |       | 21.07

Nlocal:             10 ave          10 max          10 min
Total wall time: 0:00:01
"""


def test_run_timings_reads_every_run() -> None:
    """Each run gives its loop time, ranks, steps, atoms; only the second has a table."""
    first, second = run_timings(LOG)
    assert (first.seconds, first.procs, first.steps, first.atoms) == (0.125, 1, 100, 20)
    assert math.isnan(first.cpu_use) and first.sections == {}
    assert (second.seconds, second.procs, second.steps) == (0.375, 2, 200)
    assert second.cpu_use == 97.5
    assert second.sections["Pair"] == (0.15, 40.0)
    assert second.sections["Other"] == (0.079, 21.07)     # min, max, %varavg left empty
    assert set(second.sections) == {"Pair", "Neigh", "Comm", "Output", "Modify", "Other"}


def test_loop_time_sum_and_last() -> None:
    """"sum" adds the chunks of a run, "last" is the last run's own loop time."""
    # 0.125 + 0.375 are exact in binary, so the sum is exact
    assert loop_time(LOG) == 0.5
    assert loop_time(LOG, "last") == 0.375


def test_loop_time_errors() -> None:
    """No loop line, or an unknown choice, is an error rather than a zero."""
    with pytest.raises(ValueError, match="no 'Loop time of'"):
        loop_time("Step Time\n0 0\n")
    with pytest.raises(ValueError, match="which"):
        loop_time(LOG, "first")
    assert run_timings("") == []
