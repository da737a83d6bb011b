"""Packings: the ternary collision (exact), the files a run writes, bad input, MPI = serial."""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granwave.core.dumps import read_atoms
from granwave.core.law import ContactLaw
from granwave.packing import PackingScene, run_packing

BIN = Path(sys.executable).parent


def final_atoms(out: Path) -> dict[int, np.ndarray]:
    """id -> (x, y, vx, vy) at the last per-atom snapshot of a run."""
    *_, last = read_atoms(out / "lammps" / "atoms.dump")
    ids = last.column("id").astype(int)
    cols = np.column_stack([last.column(c) for c in ("x", "y", "vx", "vy")])
    return dict(zip(ids, cols, strict=True))


def ternary(tmp_path: Path, model: str, v0: float, t_end: float) -> tuple[PackingScene, Path]:
    """Two touching beads (one row of two) hit by a striker on the line between them."""
    scene = PackingScene(lattice="hex", across=2, rows=1, load="striker", v=v0, model=model,
                         t_end=t_end, sample_every=200, atoms_every=round(t_end / 5e-9),
                         thermo_every=2000)
    run_packing(scene, tmp_path)
    return scene, tmp_path


def test_ternary_collision_elastic(tmp_path: Path) -> None:
    """Hertz, small strain: the striker rebounds at -v0/5 and each target leaves at
    2 sqrt(3)/5 v0 along its contact line (+-30 degrees from the striker's path)."""
    v0 = 0.1
    scene, out = ternary(tmp_path, "hertz", v0, 300e-6)
    atoms = final_atoms(out)
    striker = atoms[3]
    # the collision is over: the three beads are apart (overlaps are ~2e-4 d at most here,
    # the small strain of the exact result: overlap/d <= 1e-3)
    contacts = list(csv.DictReader(open(out / "contacts.csv")))
    alpha = max(float(c["alpha_max"]) for c in contacts)
    assert alpha / (2 * scene.radius) < 1e-3
    # 0.5 %: the exact outcome assumes point contacts at fixed angles; with overlaps of 2e-4 d
    # the contact lines turn by ~1e-4 rad during the collision, far below that
    assert striker[2] == pytest.approx(0.0, abs=1e-9 * v0)
    assert striker[3] == pytest.approx(-v0 / 5, rel=5e-3)
    speed = 2 * math.sqrt(3) / 5 * v0
    for bead, side in ((1, -1), (2, 1)):
        vx, vy = atoms[bead][2:]
        assert math.hypot(vx, vy) == pytest.approx(speed, rel=5e-3)
        assert math.degrees(math.atan2(side * vx, vy)) == pytest.approx(30.0, abs=0.15)
    # momentum along y is conserved exactly by the pair forces; energy by the elastic law
    summary = json.loads((out / "summary.json").read_text())
    assert summary["energy_closure"] < 1e-6
    assert summary["dissipated"] == 0.0


def test_ternary_collision_plastic(tmp_path: Path) -> None:
    """pag: the kinetic energy the collision takes is the two contacts' dissipation."""
    v0 = 2.0
    scene, out = ternary(tmp_path, "pag", v0, 150e-6)
    summary = json.loads((out / "summary.json").read_text())
    contacts = {(int(c["id1"]), int(c["id2"])): c
                for c in csv.DictReader(open(out / "contacts.csv"))}
    striker_contacts = [c for pair, c in contacts.items() if 3 in pair]
    assert len(striker_contacts) == 2
    law = ContactLaw("pag", E=scene.material.E, nu=scene.material.nu,
                     sigma_y=scene.material.sigma_y)
    rstar = scene.radius / 2
    for c in striker_contacts:      # they yielded, symmetrically
        assert float(c["alpha_max"]) > 10 * law.alpha_y(rstar)
    a, b = (float(c["alpha_max"]) for c in striker_contacts)
    assert a == pytest.approx(b, rel=1e-9)
    per_contact = sum(float(c["dissipated"]) for c in contacts.values())
    lost = summary["work"] - summary["kinetic"]     # the striker's energy less what is left
    assert summary["potential"] < 1e-9 * summary["work"]        # all apart again
    # the dissipation in the dump equals the thermo sum; both equal the energy lost, to the
    # run's energy closure (O(dt^2), 1e-6 here)
    assert per_contact == pytest.approx(summary["dissipated"], rel=1e-9)
    assert lost == pytest.approx(per_contact, rel=1e-5)
    assert 0.05 < per_contact / summary["work"] < 0.95


def test_run_writes_the_files(tmp_path: Path) -> None:
    """DIR holds packing.data, atoms.csv, contacts.csv and summary.json with their columns."""
    scene = PackingScene(lattice="square", across=5, rows=6, load="bead", t_end=30e-6)
    result = run_packing(scene, tmp_path)
    assert result is not None
    for name in ("packing.data", "atoms.csv", "contacts.csv", "summary.json"):
        assert (tmp_path / name).is_file(), name
    atoms = list(csv.DictReader(open(tmp_path / "atoms.csv")))
    assert list(atoms[0]) == ["id", "x", "y", "z", "radius"] and len(atoms) == 30
    assert {float(a["z"]) for a in atoms} == {0.0}
    contacts = list(csv.DictReader(open(tmp_path / "contacts.csv")))
    assert list(contacts[0])[:5] == ["id1", "id2", "alpha_max", "peak_force", "dissipated"]
    assert all(float(c["peak_force"]) > 0 for c in contacts)
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("grains", "contacts", "dt", "work", "kinetic", "dissipated", "energy_closure",
                "wall_time", "versions"):
        assert key in summary, key
    assert summary["grains"] == 30 and summary["contacts"] == len(contacts)
    # a 5 x 6 square lattice has 5 * 5 + 4 * 6 = 49 neighbour pairs; the wave met some
    assert 0 < summary["contacts"] <= 49
    assert summary["energy_closure"] < 1e-5
    # the loaded bead is row 0's middle one, x = 2 d: the contacts next to it carried most
    top = max(contacts, key=lambda c: float(c["peak_force"]))
    ids = {int(a["id"]): (float(a["x"]), float(a["y"])) for a in atoms}
    loaded = [i for i, (x, y) in ids.items() if abs(x - 4 * scene.radius) < 1e-6 and y < 1e-6]
    assert loaded and int(loaded[0]) in (int(top["id1"]), int(top["id2"]))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"across": 0}, "across must be an integer >= 1, got 0"),
        ({"rows": 2.5}, "rows must be an integer >= 1, got 2.5"),
        ({"lattice": "triangle"}, "unknown lattice 'triangle'"),
        ({"periodic_across": True, "across": 2}, "a periodic row needs across >= 3 beads"),
        ({"lattice": "random", "polydispersity": 1.0}, r"polydispersity must be in \[0, 1\)"),
        ({"polydispersity": 0.1}, "polydispersity 0.1 needs lattice 'random'"),
        ({"packing": "/nonexistent/packing.data"}, "no packing file"),
        ({"load": "striker"}, "a striker needs a speed v > 0"),
        ({"load": "striker", "v": 1.0, "P": 1e3}, "a striker load takes v, not P"),
        ({"load": "bead", "v": 1.0}, "a bead load takes P and T, not v"),
        ({"load": "row", "direction": 45.0}, r"a row load pushes along \+y"),
        ({"P": -1.0}, "pulse amplitude P must be > 0"),
        ({"dt": 1e-9, "target_error": 1e-3}, "contradictory time step"),
        ({"load": "striker", "v": 1e4, "target_error": 1e-3}, "beyond the law's range"),
        ({"sample_every": 0}, "sample_every must be an integer >= 1"),
        ({"model": "hooke"}, "unknown model 'hooke'"),
    ],
)
def test_bad_scenes(changes: dict, message: str) -> None:
    """Each bad value is refused by name before any LAMMPS work."""
    with pytest.raises(ValueError, match=message):
        PackingScene(**changes)


def test_foreign_packing_file(tmp_path: Path) -> None:
    bad = tmp_path / "notes.txt"
    bad.write_text("not a data file\n")
    with pytest.raises(ValueError, match="is not a LAMMPS data file"):
        PackingScene(packing=str(bad))


def granwave(*args: str, nprocs: int = 1) -> subprocess.CompletedProcess[str]:
    cmd = [str(BIN / "granwave"), *args]
    if nprocs > 1:
        cmd = [shutil.which("mpiexec", path=str(BIN)) or "mpiexec", "-n", str(nprocs), *cmd]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)


def serial_and_two_ranks(args: list[str], tmp_path: Path) -> None:
    """``granwave *args`` serial into tmp_path/serial and on 2 MPI ranks into tmp_path/two,
    both succeeding."""
    serial = granwave(*args, "--out", str(tmp_path / "serial"))
    assert serial.returncode == 0, serial.stderr
    two = granwave(*args, "--out", str(tmp_path / "two"), nprocs=2)
    assert two.returncode == 0, two.stderr


def test_packing_file_describes_the_packing(tmp_path: Path) -> None:
    """``--packing FILE`` needs no --lattice, --across or --rows: the file's lattice and counts
    are taken (and the run reproduces the lattice's own, byte for byte); given, they must
    agree with the file, and a mismatch is an error that names it."""
    run = ("--load", "bead", "--t-end", "2e-6", "--sample-every", "10")
    first = granwave("packing", "--lattice", "hex", "--across", "5", "--rows", "3", *run,
                     "--out", str(tmp_path / "lattice"))
    assert first.returncode == 0, first.stderr
    data = str(tmp_path / "lattice" / "packing.data")
    again = granwave("packing", "--packing", data, *run, "--out", str(tmp_path / "file"))
    assert again.returncode == 0, again.stderr
    scene = json.loads((tmp_path / "file" / "summary.json").read_text())["scene"]
    assert (scene["lattice"], scene["across"], scene["rows"]) == ("hex", 5, 3)
    for name in ("atoms.csv", "contacts.csv"):
        assert ((tmp_path / "file" / name).read_bytes()
                == (tmp_path / "lattice" / name).read_bytes()), name
    for flags, message in ((("--rows", "4"), "holds a hex lattice of 5 beads across and 3 "
                                             "rows, not rows = 4"),
                           (("--across", "6"), "not across = 6"),
                           (("--lattice", "square"), "holds a hex packing, not lattice "
                                                     "'square'")):
        bad = granwave("packing", "--packing", data, *flags, *run, "--out", str(tmp_path / "x"))
        assert bad.returncode == 2 and message in bad.stderr, (flags, bad.stderr)
        assert "Traceback" not in bad.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(("lattice", "across", "rows", "periodic"),
                         [("hex", 4, 4, True), ("hex", 2, 2, False), ("square", 3, 4, False),
                          ("square", 1, 3, False)])
def test_stored_lattice_layout(tmp_path: Path, lattice: str, across: int, rows: int,
                               periodic: bool) -> None:
    """The lattice, beads across and rows read back from the packing.data of a lattice (free
    and periodic, one bead per row, a hex one whose odd rows have one bead fewer)."""
    scene = PackingScene(lattice=lattice, across=across, rows=rows, periodic_across=periodic,
                         load="bead", t_end=0.1e-6, sample_every=10)
    run_packing(scene, tmp_path)
    stored = PackingScene(packing=str(tmp_path / "packing.data"), periodic_across=periodic)
    assert (stored.lattice, stored.across, stored.rows) == (lattice, across, rows)
    assert stored.grains == scene.grains


def test_stored_row_fits_both_lattices(tmp_path: Path) -> None:
    """One row is a hex and a square lattice alike: either name is accepted for it, and
    without one it reads as the first, hex."""
    run_packing(PackingScene(lattice="hex", across=4, rows=1, load="bead", t_end=0.1e-6),
                tmp_path)
    data = str(tmp_path / "packing.data")
    for name in ("hex", "square"):
        held = PackingScene(lattice=name, packing=data)
        assert (held.lattice, held.across, held.rows) == (name, 4, 1)
    assert PackingScene(packing=data).lattice == "hex"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--dt", "1e-9", "--target-error", "1e-3"], "not allowed with argument"),
        (["--across", "0"], "expected an integer >= 1, got 0"),
        (["--lattice", "triangle"], "invalid choice: 'triangle'"),
        (["--load", "striker"], "a striker needs a speed v > 0"),
    ],
)
def test_cli_bad_input(tmp_path: Path, args: list[str], message: str) -> None:
    base = {"--lattice": "hex", "--across": "5", "--rows": "5", "--load": "bead",
            "--t-end": "1e-5", "--out": str(tmp_path / "out")}
    for flag, value in zip(args[::2], args[1::2], strict=True):
        base[flag] = value
    run = granwave("packing", *[x for kv in base.items() for x in kv])
    assert run.returncode == 2, run.stderr
    assert message in run.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.mpi
def test_mpi_equals_serial(tmp_path: Path) -> None:
    """mpiexec -n 2 granwave packing: one LAMMPS on two ranks, the same files as serial."""
    args = ["packing", "--lattice", "hex", "--across", "11", "--rows", "9", "--load", "bead",
            "--direction", "60", "--t-end", "40e-6"]
    serial_and_two_ranks(args, tmp_path)
    assert json.loads((tmp_path / "two" / "summary.json").read_text())["ranks"] == 2
    assert (tmp_path / "two" / "atoms.csv").read_text() == (
        tmp_path / "serial" / "atoms.csv").read_text()
    rows = {}
    for name in ("serial", "two"):
        rows[name] = {(r["id1"], r["id2"]): r
                      for r in csv.DictReader(open(tmp_path / name / "contacts.csv"))}
    assert set(rows["serial"]) == set(rows["two"])
    for key, r in rows["serial"].items():
        # the same arithmetic on either decomposition but for the order of force sums:
        # agreement to 1e-8 relative (the bound) in alpha_max and the peak force
        for col in ("alpha_max", "peak_force"):
            assert float(rows["two"][key][col]) == pytest.approx(float(r[col]), rel=1e-8)
