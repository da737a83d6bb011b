"""Time steps too long for the contact stiffness: one warning, then an error at the Verlet
stability limit, never silent garbage (docs/pair_gran_ep.md, "Time step")."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import BRASS, INPUTS, run_lmp

WARNING = "WARNING: Pair gran/ep: the contact between atoms"


def warnings_of(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith(WARNING)]


@pytest.mark.parametrize("model", ["hertz", "pag"])
def test_stiff_contact_warns_once(tmp_path: Path, model: str) -> None:
    """A 20 m/s Hertz impact with a 4 us step (omega dt ~ 0.7): one warning, a finite result."""
    proc = run_lmp(INPUTS / "two_bead.in", {"model": model, "v": 20.0, "dt": 4e-6,
                                            "t_end": 100e-6}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-1500:]
    found = warnings_of(proc.stdout)
    assert len(found) == 1
    omega_dt = float(re.search(r"omega dt = (\S+) at", found[0]).group(1))  # type: ignore[union-attr]
    assert 0.3 < omega_dt < 2.0
    assert "nan" not in proc.stdout.lower()


def test_resolved_contact_is_silent(tmp_path: Path) -> None:
    """The same impact with a 0.1 us step (omega dt ~ 0.02) gives no warning."""
    proc = run_lmp(INPUTS / "two_bead.in", {"model": "hertz", "v": 20.0, "dt": 1e-7,
                                            "t_end": 40e-6}, cwd=tmp_path)
    assert proc.returncode == 0
    assert warnings_of(proc.stdout) == []


def test_unstable_step_is_an_error(lammps_factory: Callable[..., Any]) -> None:
    """Beads pressed together (alpha/R* = 0.01) and a 0.1 ms step: omega dt ~ 40, an error
    that names the atoms and the largest step that would resolve the contact."""
    d = 2 * BRASS["R"]
    lmp = lammps_factory()
    lmp.commands_string(
        "units si\natom_style sphere\nnewton off\nboundary f f f\n"
        "region box block -0.1 0.1 -0.1 0.1 -0.1 0.1\ncreate_box 1 box\n"
        f"create_atoms 1 single 0 0 0\ncreate_atoms 1 single {d - 0.01 * BRASS['R'] / 2} 0 0\n"
        f"set type 1 diameter {d}\nset type 1 density {BRASS['rho']}\n"
        f"pair_style gran/ep\npair_coeff 1 1 hertz {BRASS['E']} {BRASS['nu']}\n"
        "fix move all nve\ntimestep 1e-4\n"
    )
    with pytest.raises(Exception, match=r"atoms (1 and 2|2 and 1) oscillates with omega dt = "
                                         r"\S+ > 2 at time step 0\.0001: velocity Verlet is "
                                         r"unstable; use a time step below"):
        lmp.command("run 10")
