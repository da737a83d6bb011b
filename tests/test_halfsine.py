"""fix halfsine: the pulse and the work it does, against a free bead's closed form."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import run_lmp

MASS_DENSITY = 8500.0
RADIUS = 4.7625e-3
MASS = 4.0 / 3.0 * math.pi * RADIUS**3 * MASS_DENSITY
P, T, DT = 20e3, 10e-6, 5e-9


def free_bead(extra: str = "", steps: int = 3000) -> str:
    """One bead alone, pushed along x by fix halfsine."""
    return (
        "units si\natom_style sphere\nnewton off\nboundary f f f\n"
        "region box block -1 1 -1 1 -1 1\ncreate_box 1 box\ncreate_atoms 1 single 0 0 0\n"
        f"set type 1 diameter {2 * RADIUS}\nset type 1 density {MASS_DENSITY}\n"
        "pair_style gran/ep\npair_coeff 1 1 hertz 115e9 0.3\n"
        f"fix move all nve\nfix pulse all halfsine {P} {T} {extra}\ntimestep {DT}\n"
        "compute ke all ke\nvariable vx equal vx[1]\n"
        f"run {steps}\n"
    )


def test_work_on_a_free_bead(lammps_factory: Callable[..., Any]) -> None:
    """v(T) = 2PT/(pi m), so W = KE = 2 P^2 T^2 / (pi^2 m) once the pulse is over."""
    lmp = lammps_factory()
    lmp.commands_string("atom_modify map array\n" + free_bead())
    work = lmp.extract_fix("pulse", 0, 0)
    ke = lmp.extract_compute("ke", 0, 0)
    exact = 2 * P**2 * T**2 / (math.pi**2 * MASS)
    # the step means of the pulse deliver its impulse exactly, so v(T) is exact to rounding;
    # the trapezoidal work is exact to O((dt/T)^2) = 2.5e-7 and equals the kinetic energy
    assert lmp.extract_variable("vx") == pytest.approx(2 * P * T / (math.pi * MASS), rel=1e-12)
    assert ke == pytest.approx(exact, rel=1e-12)
    assert work == pytest.approx(ke, rel=1e-6)


def test_direction_keyword(lammps_factory: Callable[..., Any]) -> None:
    lmp = lammps_factory()
    lmp.commands_string("atom_modify map array\n" + free_bead("dir y")
                        + "variable vy equal vy[1]\n")
    assert lmp.extract_variable("vx") == 0.0
    assert lmp.extract_variable("vy") == pytest.approx(2 * P * T / (math.pi * MASS), rel=1e-6)


def test_work_survives_restart(tmp_path: Path, lammps_factory: Callable[..., Any]) -> None:
    """Half the pulse, write_restart, read it back: the work goes on where it was."""
    restart = tmp_path / "half.restart"
    first = lammps_factory()
    first.commands_string(free_bead(steps=1000) + f"write_restart {restart}\n")
    half = first.extract_fix("pulse", 0, 0)
    second = lammps_factory()
    second.commands_string(
        f"newton off\nread_restart {restart}\nfix move all nve\n"
        f"fix pulse all halfsine {P} {T}\ntimestep {DT}\nrun 0\n"
    )
    assert second.extract_fix("pulse", 0, 0) == half
    second.command("run 2000")
    whole = lammps_factory()
    whole.commands_string(free_bead(steps=3000))
    # the continued run repeats the uninterrupted one up to rounding: LAMMPS re-expresses the
    # time t = atime + (step - atimestep) dt at each run boundary, which can move t by an ulp,
    # and the step means of the pulse carry that into the last digits (measured 5e-16)
    assert second.extract_fix("pulse", 0, 0) == pytest.approx(whole.extract_fix("pulse", 0, 0),
                                                              rel=1e-13)


def test_work_summed_over_ranks(tmp_path: Path) -> None:
    """Under mpiexec -n 2 the work is the same whichever rank owns the bead."""
    script = tmp_path / "pulse.in"
    script.write_text("processors * 1 1\n" + free_bead().replace(
        "create_atoms 1 single 0 0 0", "create_atoms 1 single 0.5 0 0")
        + 'print "work $(f_pulse:%.15g)"\n')
    serial = run_lmp(script, cwd=tmp_path)
    parallel = run_lmp(script, nprocs=2, cwd=tmp_path)
    assert serial.returncode == 0 and parallel.returncode == 0, parallel.stdout[-1500:]
    pick = [line for line in serial.stdout.splitlines() if line.startswith("work ")]
    pick2 = [line for line in parallel.stdout.splitlines() if line.startswith("work ")]
    assert pick and pick == pick2


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ("20e3", "expects: ID group halfsine P T"),
        ("20e3 0", "duration T must be > 0, got 0"),
        ("20e3 -1e-6", "duration T must be > 0"),
        ("nan 1e-6", "Expected floating point parameter instead of 'nan'"),
        ("20e3 1e-5 dir w", "dir must be x, y or z, got w"),
        ("20e3 1e-5 along x", "Unknown fix halfsine keyword along"),
    ],
)
def test_bad_arguments(lammps_factory: Callable[..., Any], args: str, message: str) -> None:
    lmp = lammps_factory()
    lmp.commands_string(free_bead(steps=0).split("fix pulse")[0])
    with pytest.raises(Exception, match=message):
        lmp.command(f"fix pulse all halfsine {args}")


def test_short_pulse_impulse_is_exact(lammps_factory: Callable[..., Any]) -> None:
    """Even a pulse of 2.5 steps gives the free bead exactly the impulse 2PT/pi."""
    lmp = lammps_factory()
    lmp.commands_string("atom_modify map array\n" + free_bead(steps=10).replace(
        f"timestep {DT}", f"timestep {T / 2.5}"))
    assert lmp.extract_variable("vx") == pytest.approx(2 * P * T / (math.pi * MASS), rel=1e-12)


def test_short_pulse_warns(tmp_path: Path) -> None:
    """A pulse of fewer than 20 steps gets one warning (its shape is coarse; its impulse exact)."""
    script = tmp_path / "short.in"
    script.write_text(free_bead(steps=10).replace(f"timestep {DT}", f"timestep {T / 10}"))
    proc = run_lmp(script, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-1500:]
    warnings = [line for line in proc.stdout.splitlines() if "WARNING: Fix halfsine" in line]
    assert len(warnings) == 1
    assert "lasts 10 time steps" in warnings[0] and "applied exactly" in warnings[0]
    ok = tmp_path / "ok.in"
    ok.write_text(free_bead(steps=10))
    assert "WARNING: Fix halfsine" not in run_lmp(ok, cwd=tmp_path).stdout
