"""The granwave inputs refuse bad settings with their reason and an error, never by ending the
process: in-process (``run_input``) the reason is raised as a RuntimeError and the Python
process goes on; from ``lmp -in`` the reason is printed and the exit status is not 0.

(Each input prints why, then stops at the unknown command ``stop_with_error``; ``quit 1``,
used before, ended the whole Python process of an in-process run without an exception.)
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from granwave.core.plugin import input_path
from granwave.core.runtime import STOP_COMMAND, run_input
from tests.conftest import run_lmp

# (input, -var settings, what the input prints), a refusal of each kind the inputs make
REFUSALS = [
    ("chain.in", {"load": "bogus"}, "granwave chain.in: load must be pulse or striker, got bogus"),
    ("chain.in", {"load": "striker", "v": "0"},
     "granwave chain.in: load striker needs its speed v > 0 (m/s), got v = 0"),
    ("chain.in", {"profile": "wavy"},
     "granwave chain.in: profile must be uniform, alternating or tapered (q != 1), got wavy"),
    ("chain.in", {"pulse": "square"}, "granwave chain.in: pulse must be halfsine or none, got "
     "square"),
    ("packing.in", {"lattice": "kagome"},
     "granwave packing.in: lattice must be hex, square or data, got kagome"),
    ("packing.in", {"nx": "0"}, "granwave packing.in: nx and ny must be >= 1, got nx = 0"),
    ("packing.in", {"load": "everything"},
     "granwave packing.in: load must be bead, row, striker or none, got everything"),
]


@pytest.mark.parametrize(("name", "settings", "said"), REFUSALS)
def test_refused_in_process(tmp_path: Path, name: str, settings: dict[str, str], said: str,
                            ) -> None:
    """The reason, raised; the process survives (this test would not report otherwise)."""
    with pytest.raises(RuntimeError, match=re.escape(said)):
        run_input(input_path(name), {**settings, "out": str(tmp_path)}, 10,
                  tmp_path / "log.lammps")


def test_other_lammps_errors_pass_unchanged(tmp_path: Path) -> None:
    """A LAMMPS error that is not an input's stop is raised as LAMMPS raised it (the pair
    style's own message)."""
    with pytest.raises(Exception, match="Unknown gran/ep model nonsense: expected pag, "
                       "thornton or hertz") as caught:
        run_input(input_path("chain.in"), {"out": str(tmp_path), "model": "nonsense"}, 10,
                  tmp_path / "log.lammps")
    assert type(caught.value) is Exception      # not turned into the RuntimeError of a stop


@pytest.mark.parametrize(("name", "settings", "said"), [REFUSALS[0], REFUSALS[4]])
def test_refused_from_lmp(tmp_path: Path, name: str, settings: dict[str, str], said: str,
                          ) -> None:
    """From ``lmp -in``: the reason on the screen, an error, a failing exit status."""
    proc = run_lmp(input_path(name), {**settings, "out": tmp_path}, cwd=tmp_path, timeout=120)
    assert proc.returncode != 0
    assert said in proc.stdout
    assert f"Unknown command: {STOP_COMMAND}" in proc.stdout + proc.stderr
