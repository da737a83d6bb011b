"""Chains and packings that end at a wall (issue 13, item 4 and 7): ``-var wall`` of
``inputs/chain.in`` and ``inputs/packing.in``, ``--wall`` of ``granwave chain|packing``.

What is checked against what:
- momentum: the pulse's impulse (fix halfsine applies it exactly) minus the wall's impulse equals
  the beads' momentum at the end, to 1e-6 (the wall's impulse is accumulated with the
  trapezoidal rule velocity Verlet's kicks use, so only round-off separates them);
- energy: kinetic + pair + dissipated + the wall's stored and dissipated energy - work closes,
  to 1e-6 for Hertz and 1e-5 for pag at 5 ns (the issue's bounds);
- outputs: wall.csv's samples are those of the per-contact samples, the summary's peak is their
  largest, its impulse the thermo's, and the trapezoidal integral of the samples agrees with it
  to the sampling error;
- a wall that is never reached carries no force, and the run without a wall is unchanged.
"""

from __future__ import annotations

import csv
import json
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.chain import ChainScene, run_scene
from granwave.core.logs import parse_thermo
from granwave.core.material import MATERIALS
from granwave.core.wall import check_wall, parse_wall
from granwave.packing import PackingScene, run_packing
from tests.conftest import BIN, INPUTS

STEEL = MATERIALS["chrome_steel_52100"]
# the impulse of the default pulse (the paper's 20 kN, 10 us), 2 P T / pi (N s)
PULSE_IMPULSE = ChainScene().total_impulse


def momentum(lmp: Any, axis: int) -> float:
    """Total momentum of the atoms along ``axis`` (0: x, 1: y) of an in-process LAMMPS."""
    n = lmp.extract_global("nlocal")
    v = np.array(lmp.numpy.extract_atom("v")[:n, axis], copy=True)
    m = np.array(lmp.numpy.extract_atom("rmass")[:n], copy=True)
    return float(np.sum(m * v))


def run_input(lammps_factory: Callable[..., Any], name: str, **variables: Any) -> Any:
    """Run an installed input to its end in-process; the LAMMPS instance."""
    lmp = lammps_factory(**variables)
    lmp.file(str(INPUTS / name))
    return lmp


@pytest.mark.parametrize("model, closure", [("hertz", 1e-6), ("pag", 1e-5)])
def test_chain_wall_momentum_and_energy(lammps_factory: Callable[..., Any], tmp_path: Path,
                                        model: str, closure: float) -> None:
    """A 10-bead chain hit by the paper's pulse against a rigid wall, 150 us: the wave reaches
    the wall (which then carries a force) and the beads' final momentum is the pulse's impulse
    less the wall's."""
    lmp = run_input(lammps_factory, "chain.in", N=10, model=model, t_end=150e-6, wall="rigid",
                    thermo_every=100, out=tmp_path)
    impulse_wall = lmp.extract_fix("wall", 0, 1, 1)
    assert impulse_wall > 0.1 * PULSE_IMPULSE          # the wall was reached and pushed
    p = momentum(lmp, 0)
    # relative to the pulse's impulse: round-off of ~3e4 steps of velocity Verlet
    assert p == pytest.approx(PULSE_IMPULSE - impulse_wall, rel=1e-6, abs=1e-6 * PULSE_IMPULSE)
    balance = lmp.extract_variable("balance")
    work = lmp.extract_variable("work")
    assert abs(balance) < closure * work
    if model == "hertz":
        assert lmp.extract_fix("wall", 0, 1, 2) == 0.0     # Hertz dissipates nothing


def test_chain_wall_cli_outputs(tmp_path: Path) -> None:
    """``granwave chain --wall stainless_316`` with a steel striker: wall.csv, the summary's wall
    entries and its energy closure."""
    out = tmp_path / "run"
    proc = subprocess.run(
        [str(BIN / "granwave"), "chain", "--beads", "8", "--t-end", "400e-6", "--load",
         "striker", "--v", "2", "--striker-material", "chrome_steel_52100", "--wall",
         "stainless_316", "--sample-every", "10", "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    with (out / "wall.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time_s", "force_N"]
    t, f = np.array(rows[1:], dtype=float).T
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scene"]["wall"] == {"E": 193e9, "nu": 0.28, "sigma_y": 240e6, "rho": 8000.0}
    assert summary["wall_peak_force_N"] == f.max() > 0
    # the samples' trapezoidal integral against the step-by-step impulse: 10 steps a sample
    # resolve the ~10 us wall contact (400 samples) to about 1e-4
    assert np.trapezoid(f, t) == pytest.approx(summary["wall_impulse_Ns"], rel=1e-3)
    assert summary["wall_dissipated_J"] >= 0.0
    # pag at 5 ns with striker and wall: the bound
    assert summary["energy_closure_error_over_work"] < 1e-5
    thermo = parse_thermo((out / "lammps" / "log.lammps").read_text(), last_only=False)
    assert summary["wall_impulse_Ns"] == thermo["f_wall[2]"][-1]
    assert "wall.csv" in proc.stdout


def test_chain_wall_not_reached_and_no_wall(tmp_path: Path) -> None:
    """A wall the wave does not reach by t_end carries no force and leaves the beads' results
    those of the same chain without a wall, bit for bit."""
    base = ChainScene(n_beads=30, t_end=40e-6, sample_every=50)
    free = run_scene(base, tmp_path / "free")
    walled = run_scene(base.with_(wall="rigid"), tmp_path / "wall")
    assert walled.wall is not None and free.wall is None
    assert np.all(walled.wall.force == 0.0) and walled.wall.impulse == 0.0
    assert np.array_equal(walled.peak_forces(), free.peak_forces())
    assert np.array_equal(walled.contacts.dissipated, free.contacts.dissipated)
    assert len(walled.wall.times) == len(walled.times)
    assert np.array_equal(walled.wall.times, walled.times)


def test_packing_wall_momentum_energy_and_files(tmp_path: Path) -> None:
    """A 5 x 6 hexagonal pag packing hit on one bead against a rigid top wall: the beads'
    momentum along y is the pulse's impulse less the wall's, the energy closes and the files
    are written."""
    scene = PackingScene(lattice="hex", across=5, rows=6, t_end=120e-6, sample_every=20,
                         wall="rigid")
    result = run_packing(scene, tmp_path)
    assert result is not None and result.wall is not None
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["wall_impulse_Ns"] > 0.05 * PULSE_IMPULSE
    assert summary["energy_closure"] < 1e-5
    assert (tmp_path / "wall.csv").read_text().startswith("time_s,force_N\n")
    assert summary["wall_peak_force_N"] == float(result.wall.force.max())


def test_packing_wall_momentum(lammps_factory: Callable[..., Any], tmp_path: Path) -> None:
    """packing.in with -var wall rigid: along y, the pulse's impulse less the wall's is the
    beads' momentum (to round-off, as for the chain)."""
    lmp = run_input(lammps_factory, "packing.in", nx=5, ny=6, t_end=120e-6, wall="rigid",
                    out=tmp_path)
    impulse_wall = lmp.extract_fix("wall", 0, 1, 1)
    assert impulse_wall > 0.05 * PULSE_IMPULSE
    p = momentum(lmp, 1)
    assert p == pytest.approx(PULSE_IMPULSE - impulse_wall, rel=1e-6, abs=1e-6 * PULSE_IMPULSE)
    assert abs(momentum(lmp, 0)) < 1e-9 * PULSE_IMPULSE     # the load is along y only


@pytest.mark.parametrize("name, expected", [("none", None), ("rigid", "rigid"),
                                            ("brass", MATERIALS["brass"])])
def test_parse_wall(name: str, expected: Any) -> None:
    assert parse_wall(name) == expected


def test_bad_walls(tmp_path: Path) -> None:
    """An unknown wall is refused by name (with the allowed ones), in Python, on the command
    line and by the input."""
    with pytest.raises(ValueError, match="unknown wall 'glass': expected none, rigid or a "
                                         "material .*brass"):
        parse_wall("glass")
    with pytest.raises(ValueError, match="wall must be None, 'rigid' or a Material, got 3"):
        check_wall(3)                                   # type: ignore[arg-type]
    with pytest.raises(ValueError, match="wall must be"):
        ChainScene(wall="soft")
    proc = subprocess.run([str(BIN / "granwave"), "chain", "--wall", "glass", "--out",
                           str(tmp_path)], capture_output=True, text=True, timeout=60,
                          check=False)
    assert proc.returncode == 2 and "unknown wall 'glass'" in proc.stderr
    lmp = subprocess.run([str(BIN / "lmp"), "-in", str(INPUTS / "chain.in"), "-var", "wall",
                          "soft", "-var", "run", "no", "-log", "none"], capture_output=True,
                         text=True, timeout=60, check=False, cwd=tmp_path)
    assert "wall must be none, rigid or material, got soft" in lmp.stdout


def wall_samples(directory: Path) -> np.ndarray:
    """The (time, force) rows of a run's wall.csv."""
    return np.loadtxt(directory / "wall.csv", delimiter=",", skiprows=1, ndmin=2)


def test_chain_wall_killed_mid_contact_and_resumed(tmp_path: Path) -> None:
    """A 10-bead pag chain against a rigid wall, killed after its first checkpoint (200 us),
    which falls while bead 10 presses the yielded wall contact (121-292 us on this chain), and
    resumed: summary.json (with the wall's impulse and dissipation) and wall.csv are those of
    the uninterrupted run exactly (the restart file holds the wall's contact record and its
    accumulators)."""
    from tests.test_resume import MANIFEST, check_resumed  # noqa: PLC0415

    args = ["chain", "--beads", "10", "--t-end", "1e-3", "--wall", "rigid"]
    plain, killed = check_resumed(args, tmp_path, "200e-6")
    manifest = json.loads((killed / MANIFEST).read_text())
    assert "finished" in manifest
    samples = wall_samples(plain)
    summary = json.loads((plain / "summary.json").read_text())
    assert summary["wall_dissipated_J"] > 0                 # the wall contact yielded
    # the first checkpoint's time lies inside the wall contact of the uninterrupted run
    touching = samples[samples[:, 1] > 0, 0]
    assert touching[0] < 200e-6 < touching[-1]
    assert (killed / "wall.csv").read_bytes() == (plain / "wall.csv").read_bytes()


@pytest.mark.mpi
def test_packing_wall_two_ranks_equal_serial(tmp_path: Path) -> None:
    """mpiexec -n 2 granwave packing --wall rigid: the wall's samples, impulse and dissipation
    (its contacts yield) equal the serial run's to 1e-10."""
    from tests.test_packing import serial_and_two_ranks  # noqa: PLC0415

    args = ["packing", "--lattice", "hex", "--across", "5", "--rows", "6", "--load", "bead",
            "--t-end", "150e-6", "--wall", "rigid"]
    serial_and_two_ranks(args, tmp_path)
    one, both = (json.loads((tmp_path / n / "summary.json").read_text()) for n in ("serial",
                                                                                  "two"))
    assert both["ranks"] == 2 and one["wall_dissipated_J"] > 0
    # the same arithmetic on either decomposition but for the order of force sums
    for key in ("wall_peak_force_N", "wall_impulse_Ns", "wall_dissipated_J"):
        assert both[key] == pytest.approx(one[key], rel=1e-10), key
    a, b = wall_samples(tmp_path / "serial"), wall_samples(tmp_path / "two")
    assert np.array_equal(a[:, 0], b[:, 0])
    assert np.allclose(b[:, 1], a[:, 1], rtol=1e-10, atol=1e-10 * a[:, 1].max())
