"""Beads of more than one kind (issue 13, item 2): chains from a beads file, packings with a
materials file, their atom types in LAMMPS, conservation, the time-step rule's pairs and the
refusal of bad files."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.chain.data import write_chain_data
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.chain.tables import chain_atoms
from granwave.cli import main
from granwave.core.beads import Bead, read_beads
from granwave.core.law import effective_modulus
from granwave.core.material import material, reduced
from granwave.core.timestep import contact_time, expected_peak_force
from granwave.packing import PackingScene
from granwave.packing.materials import write_materials
from tests.conftest import INPUTS

STEEL = material("chrome_steel_52100")
BRASS = material("brass")
ALU = material("aluminium_6061_t6")
BIN = Path(sys.executable).parent


def dimer(n: int = 20) -> tuple[Bead, ...]:
    """A steel-brass dimer chain: steel beads of 4.7625 mm at odd positions, brass of 3 mm."""
    return tuple(Bead(4.7625e-3, STEEL) if i % 2 == 0 else Bead(3e-3, BRASS) for i in range(n))


def by_id(lmp: Any, name: str) -> np.ndarray:
    """A per-atom property of every atom, ordered by atom ID."""
    ids = lmp.numpy.extract_atom("id")
    values = np.array(lmp.numpy.extract_atom(name))
    return values[np.argsort(ids)]


def test_dimer_hertz_chain_conserves_momentum_and_energy(
        lammps_factory: Callable[..., Any], tmp_path: Path) -> None:
    """A steel striker on a steel-brass dimer Hertz chain, run by ``lmp -in inputs/chain.in
    -var profile data -var beads FILE`` from the data file granwave writes.

    No external force acts, and every pair force is applied to both atoms with opposite signs,
    so the momentum changes only by round-off: ~1e-16 per atom and step, ~1e-13 over these
    20000 steps of 21 atoms in a random walk (tolerance 1e-11 of the striker's). Hertz is
    elastic: the balance is Verlet's energy error, ~(dt/t_c)^2 ~ 1e-8 at 5 ns for these ~30 us
    contacts (tolerance the issue's 1e-6). The atom types and masses LAMMPS uses are the
    file's: one type per material (steel 1, brass 2; the striker is steel), masses
    4/3 pi r^3 rho to a few ulps (1e-14)."""
    scene = ChainScene(beads=dimer(), model="hertz", load="striker", v=0.5, t_end=100e-6,
                       sample_every=0, thermo_every=1000)
    write_chain_data(scene, tmp_path / "chain.data")
    lmp = lammps_factory(**scene.variables(str(tmp_path)))
    lmp.file(str(INPUTS / "chain.in"))
    types, rmass, vx = by_id(lmp, "type"), by_id(lmp, "rmass"), by_id(lmp, "v")[:, 0]
    assert types.tolist() == [1, 2] * 10 + [1]
    r = np.array([b.radius for b in scene.beads] + [scene.striker_r])
    mats = [b.material for b in scene.beads] + [STEEL]
    expected = np.array([m.bead_mass(ri) for m, ri in zip(mats, r, strict=True)])
    np.testing.assert_allclose(rmass, expected, rtol=1e-14)
    p0 = float(STEEL.bead_mass(scene.striker_r)) * 0.5
    assert abs(float(np.sum(rmass * vx)) - p0) <= 1e-11 * p0
    assert np.count_nonzero(vx[:20]) > 2           # the wave went beyond bead 1
    work = lmp.extract_variable("work")
    assert abs(lmp.extract_variable("balance")) <= 1e-6 * work
    # before the run, LAMMPS' centres are atoms.csv's (chain_atoms): chain.in adds the gap to
    # the file's touching beads, (id - 1) gap, where atoms.csv sums it: a few ulps (1e-15 m)
    start = lammps_factory(**{**scene.variables(str(tmp_path)), "run": "no"})
    start.file(str(INPUTS / "chain.in"))
    np.testing.assert_allclose(by_id(start, "x")[:, 0], chain_atoms(scene)["x"], rtol=0,
                               atol=1e-15)


def test_mixed_pag_chain_closes_its_energy(tmp_path: Path) -> None:
    """A pag chain of three materials and radii of 3-5 mm hit by a 5 kN, 10 us pulse closes its
    energy balance to the issue's 1e-5 of the work at 5 ns (pag contacts dissipate; the
    balance is Verlet's error, measured ~1e-7), and its per-contact results cover every
    contact."""
    rng = np.random.default_rng(3)
    kinds = (STEEL, BRASS, ALU)
    beads = tuple(Bead(float(rng.uniform(3e-3, 5e-3)), kinds[int(rng.integers(3))])
                  for _ in range(30))
    scene = ChainScene(beads=beads, P=5e3, t_end=60e-6, sample_every=20, thermo_every=600)
    result = run_scene(scene, tmp_path)
    assert result.energy_closure() <= 1e-5
    assert result.peak_forces()[0] > 1e3
    assert ChainScene.from_dict(scene.to_dict()) == scene


def test_packing_with_a_materials_file(lammps_factory: Callable[..., Any],
                                       tmp_path: Path) -> None:
    """A hex pag packing with steel and aluminium beads among brass ones, through
    ``granwave packing --materials``: the energy closes to the issue's 1e-5 of the work
    (measured ~1e-6), and the types and masses LAMMPS gives the atoms are the file's (type 1
    brass, 2 steel, 3 aluminium, in the file's order; masses to a few ulps, 1e-14)."""
    csv = tmp_path / "materials.csv"
    steel, alu = [5, 12, 23, 24], [20, 30]
    csv.write_text("id,material\n" + "".join(f"{i},chrome_steel_52100\n" for i in steel)
                   + "".join(f"{i},aluminium_6061_t6\n" for i in alu))
    out = tmp_path / "p"
    code = main(["packing", "--lattice", "hex", "--across", "7", "--rows", "7", "--load",
                 "bead", "--t-end", "20e-6", "--materials", str(csv), "--out", str(out)])
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["energy_closure"] <= 1e-5
    assert (out / "lammps" / "materials.in").is_file()
    # the same scene set up again by packing.in (run no): what LAMMPS holds
    scene = PackingScene(lattice="hex", across=7, rows=7, load="bead", t_end=20e-6,
                         materials=tuple([(i, STEEL) for i in steel] + [(i, ALU) for i in alu]))
    work = tmp_path / "again"
    work.mkdir()
    write_materials(scene, work / "materials.in")
    lmp = lammps_factory(**{**scene.variables(str(work)), "run": "no"})
    lmp.file(str(INPUTS / "packing.in"))
    types, rmass, radius = by_id(lmp, "type"), by_id(lmp, "rmass"), by_id(lmp, "radius")
    want = np.ones(scene.grains, dtype=int)
    want[np.array(steel) - 1], want[np.array(alu) - 1] = 2, 3
    assert types.tolist() == want.tolist()
    rho = np.array([{1: BRASS.rho, 2: STEEL.rho, 3: ALU.rho}[int(t)] for t in types])
    np.testing.assert_allclose(rmass, 4.0 / 3.0 * math.pi * radius**3 * rho, rtol=1e-14)


@pytest.mark.mpi
def test_packing_materials_on_two_ranks_equal_serial(tmp_path: Path) -> None:
    """``mpiexec -n 2 granwave packing --materials``: the include file (written on rank 0, read
    by LAMMPS' rank 0 and broadcast) types the same beads, so contacts.csv equals serial's
    byte for byte (measured so; the per-contact sums need not reorder with these few
    contacts)."""
    csv = tmp_path / "materials.csv"
    csv.write_text("id,material\n5,chrome_steel_52100\n12,chrome_steel_52100\n"
                   "20,aluminium_6061_t6\n")
    args = ["packing", "--lattice", "hex", "--across", "7", "--rows", "7", "--load", "bead",
            "--t-end", "20e-6", "--materials", str(csv)]
    assert main([*args, "--out", str(tmp_path / "serial")]) == 0
    mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
    proc = subprocess.run([mpiexec, "-n", "2", str(BIN / "granwave"), *args, "--out",
                           str(tmp_path / "mpi")], capture_output=True, text=True, timeout=300,
                          env={**os.environ, "TQDM_DISABLE": "1"}, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads((tmp_path / "mpi" / "summary.json").read_text())["ranks"] == 2
    assert ((tmp_path / "mpi" / "contacts.csv").read_bytes()
            == (tmp_path / "serial" / "contacts.csv").read_bytes())


def _hertz_tc(estar: float, rstar: float, mstar: float, force: float) -> float:
    """Hertz contact time scale sqrt(2 m* / k) at ``force``, k = dF/dalpha = 2 E* sqrt(R*
    alpha), alpha = (3 F / (4 E* sqrt(R*)))^(2/3): closed form, independent of the rule."""
    alpha = (3.0 * force / (4.0 * estar * math.sqrt(rstar))) ** (2.0 / 3.0)
    return math.sqrt(2.0 * mstar / (2.0 * estar * math.sqrt(rstar * alpha)))


def test_time_step_rule_takes_the_striker_pair_as_it_is() -> None:
    """The rule's striker row is the striker's material against bead 1's: its expected force is
    the Hertz collision's, F = 4/3 E* sqrt(R*) alpha^(3/2) with alpha =
    (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), m* of a steel striker and a brass bead and E* mixed
    (to 1e-9: brentq's tolerance is 1e-14 of the overlap). On the old rule the striker was a
    brass bead of its radius: 188.0 N, not 202.0 N)."""
    scene = ChainScene(n_beads=10, model="hertz", load="striker", v=1.0,
                       striker_material=STEEL, t_end=50e-6)
    load = scene.impact_load()
    r = scene.radius
    estar = effective_modulus(STEEL.E, STEEL.nu, BRASS.E, BRASS.nu)
    mstar = float(reduced(STEEL.bead_mass(r), BRASS.bead_mass(r)))
    rstar = r / 2.0
    alpha = (15.0 * mstar / (16.0 * estar * math.sqrt(rstar))) ** 0.4
    force = 4.0 / 3.0 * estar * math.sqrt(rstar) * alpha**1.5
    assert expected_peak_force(load) == pytest.approx(force, rel=1e-9)


def test_time_step_rule_takes_the_stiffest_pair_of_a_mixed_chain() -> None:
    """A brass chain with a steel intruder (bead 4): the contact time of the rule is that of
    the stiffest pair, steel-brass (E* mixed, m* of both), at the expected force of contact 1
    (equal radii: the same force everywhere), not the brass pairs' (closed-form Hertz; 2e-6:
    the rule's one-sided difference of the slope, step 1e-6 of the overlap)."""
    beads = tuple(Bead(4.7625e-3, STEEL if i == 3 else BRASS) for i in range(10))
    load = ChainScene(beads=beads, model="hertz", P=2e3, t_end=50e-6).impact_load()
    f1 = expected_peak_force(load)
    r = 4.7625e-3
    brass = _hertz_tc(BRASS.estar, r / 2.0, float(BRASS.bead_mass(r)) / 2.0, f1)
    mixed = _hertz_tc(effective_modulus(STEEL.E, STEEL.nu, BRASS.E, BRASS.nu), r / 2.0,
                      float(reduced(STEEL.bead_mass(r), BRASS.bead_mass(r))), f1)
    assert mixed < brass
    assert contact_time(load) == pytest.approx(mixed, rel=2e-6)


@pytest.mark.parametrize(("text", "message"), [
    ("radius,material\n4e-3,brass\n4e-3,unobtainium\n",
     "line 3: unknown material 'unobtainium': expected one of brass, chrome_steel_52100"),
    ("radius\n4e-3\n4e-3\n", "misses column(s) E,nu,sigma_y,density"),
    ("material\nbrass\nbrass\n", "has no column 'radius'"),
    ("radius,E,nu,sigma_y,density\n4e-3,1e11,0.3,5e8,8000\n4e-3,1e11,0.3,5e8,lots\n",
     "line 3, column density: expected a number, got 'lots'"),
    ("radius,material\nfour,brass\n4e-3,brass\n",
     "line 2, column radius: expected a number, got 'four'"),
    ("radius,material\n-4e-3,brass\n4e-3,brass\n", "a radius must be > 0 (m), got '-4e-3'"),
    ("radius,material\n", "no rows after the header"),
    ("radius,E,nu,sigma_y,density\n4e-3,1e11,0.5,5e8,8000\n4e-3,1e11,0.3,5e8,8000\n",
     "line 2: Poisson's ratio nu must be in (-1, 0.5), got 0.5"),
    ("radius,material,E\n4e-3,brass,1e11\n", "both material and E"),
])
def test_bad_beads_file_is_refused_before_any_work(
        text: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Every bad beads file is refused by ``granwave chain`` (status 2) with the file, the line
    and the value named, before LAMMPS starts (no output directory)."""
    path = tmp_path / "beads.csv"
    path.write_text(text)
    with pytest.raises(SystemExit) as exc:
        main(["chain", "--beads-file", str(path), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match="beads.csv"):
        read_beads(path)


@pytest.mark.parametrize("flag", [("--beads", "20"), ("--radius", "3e-3"),
                                  ("--material", "brass"), ("--nu", "0.3")])
def test_beads_file_replaces_the_uniform_options(
        flag: tuple[str, str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--beads-file with --beads (or --radius, --material, one property) is refused by name,
    even when the value given is the default."""
    path = tmp_path / "beads.csv"
    path.write_text("radius,material\n4e-3,brass\n4e-3,brass\n")
    with pytest.raises(SystemExit) as exc:
        main(["chain", "--beads-file", str(path), *flag, "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert f"--beads-file {path} given with {flag[0]}" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("text", "message"), [
    ("id,material\n5,brass\n47,chrome_steel_52100\n0,brass\n",
     "line 4, column id: an atom ID is an integer >= 1, got '0'"),
    ("id,material\n5,brass\n47,chrome_steel_52100\n60,brass\n",
     "names atom ID(s) 47, 60 outside the packing: its beads are 1..46"),
    ("id,material\n5,brass\n5,chrome_steel_52100\n", "line 3: atom ID 5 is given twice"),
    ("id,material\n5,steel\n", "unknown material 'steel': expected one of brass,"),
])
def test_bad_materials_file_is_refused_before_any_work(
        text: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A materials file naming IDs outside the 46 beads of a free 7 x 7 hex packing, an ID
    twice or an unknown material is refused by ``granwave packing`` before any work."""
    path = tmp_path / "materials.csv"
    path.write_text(text)
    with pytest.raises(SystemExit) as exc:
        main(["packing", "--lattice", "hex", "--across", "7", "--rows", "7", "--load", "bead",
              "--t-end", "1e-6", "--materials", str(path), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_scene_refuses_beads_with_contradicting_fields() -> None:
    """ChainScene(beads=...) takes n_beads, radius and material from the beads; another value
    given is a contradiction, and so is a profile."""
    with pytest.raises(ValueError, match="n_beads = 7 contradicts beads"):
        ChainScene(beads=dimer(), n_beads=7)
    with pytest.raises(ValueError, match="takes no profile"):
        ChainScene(beads=dimer(), profile="tapered")
    with pytest.raises(ValueError, match="bead 2: radius must be > 0"):
        ChainScene(beads=(Bead(1e-3, BRASS), Bead(0.0, BRASS)))
    scene = ChainScene(beads=dimer(4))
    assert (scene.n_beads, scene.radius, scene.material) == (4, 4.7625e-3, STEEL)
    assert scene.atom_types() == [STEEL, BRASS]
