"""The pag chain of inputs/chain.in on 2 MPI ranks gives the serial result.

Contact history lives on both atoms of a contact; when the two atoms are owned by different
ranks each rank updates its own copy from the same ghost positions, so nothing but the order
of global sums may differ from a serial run.

The chain has 10 beads so that the wave crosses the boundary between the ranks (``processors
* 1 1``: beads 1-5 on rank 0, 6-10 on rank 1) within 60 us; with 60 beads, as in the paper,
everything of interest would stay on rank 0 in that time.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.chain_helpers import (
    ATOM_COLUMNS,
    CONTACT_COLUMNS,
    Chain,
    ContactRows,
    FloatArray,
    box_x,
    chain_dynamics,
    chain_state,
    contact_difference,
    read_atoms,
    read_contacts,
    relative_difference,
)
from tests.conftest import INPUTS, run_lmp, thermo_table

pytestmark = pytest.mark.mpi

N = 10
T_END = 60e-6  # 12000 steps of 5 ns
DUMP_EVERY = 2000  # 6 dumps after step 0, during and after the pulse
THERMO_EVERY = 1000

# dump local writes %.12g: a printed value is within 5e-12 (relative) of the double, so 1e-10
# allows for rounding on both sides and nothing else; a rank working from a stale or missing
# contact record would be off by far more (a loading contact's alpha_max grows by ~1e-3 of
# itself per 5 ns step: 0 to 3e-4 m in ~2000 steps at bead 1)
DUMP_RTOL = 1e-10
# chain.in prints thermo with %.10g: two runs equal up to the last bits of a global sum can
# still print 1 apart in the 10th significant digit, which is up to 1e-9 relative
THERMO_RTOL = 1e-9


@dataclass
class ChainRun:
    stdout: str
    contacts: dict[int, ContactRows]
    atoms: dict[int, FloatArray]  # rows: id x vx fx
    box: dict[int, tuple[float, float]]  # x bounds


def run_chain(out: Path, nprocs: int) -> ChainRun:
    out.mkdir()
    variables = {
        "N": N,
        "t_end": T_END,
        "dump_every": DUMP_EVERY,
        "atoms_every": DUMP_EVERY,
        "thermo_every": THERMO_EVERY,
        "out": out,
    }
    proc = run_lmp(INPUTS / "chain.in", variables, nprocs=nprocs, cwd=out, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "nan" not in proc.stdout.lower()
    return ChainRun(
        proc.stdout,
        read_contacts(out / "contacts.dump"),
        read_atoms(out / "atoms.dump"),
        box_x(out / "atoms.dump"),
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, ChainRun]:
    base = tmp_path_factory.mktemp("mpi-chain")
    return {"serial": run_chain(base / "serial", 1), "mpi": run_chain(base / "mpi", 2)}


def test_two_ranks_are_used(runs: dict[str, ChainRun]) -> None:
    assert "1 by 1 by 1 MPI processor grid" in runs["serial"].stdout
    assert "2 by 1 by 1 MPI processor grid" in runs["mpi"].stdout


def test_wave_crosses_ranks(runs: dict[str, ChainRun]) -> None:
    """The comparison covers yielded and force-free contacts, and yielded contacts whose atoms
    are owned by different ranks (the 2 x 1 x 1 grid cuts the box in the middle of x)."""
    run = runs["mpi"]
    last = max(run.contacts)
    yielded = [k for k, v in run.contacts[last].items() if v[4] > 0.0]
    assert len(yielded) >= 4, yielded
    assert any(run.contacts[last][k][2] == 0.0 for k in yielded), "no force-free contact"
    lo, hi = run.box[last]
    cut = 0.5 * (lo + hi)
    x = {int(row[0]): row[1] for row in run.atoms[last]}
    crossing = [(a, b) for a, b in yielded if (x[a] - cut) * (x[b] - cut) < 0.0]
    assert crossing, f"no yielded contact across the rank boundary at x = {cut}"


def test_contacts_match_serial(runs: dict[str, ChainRun]) -> None:
    """alpha_max (p2) and the force (p3) of every contact at every dump, matched by atom IDs."""
    serial, mpi = runs["serial"].contacts, runs["mpi"].contacts
    assert sorted(serial) == sorted(mpi)
    assert len(serial) == 1 + round(T_END / 5e-9) // DUMP_EVERY
    for step in serial:
        assert set(serial[step]) == set(mpi[step]), f"different contacts at step {step}"
        for key, s in serial[step].items():
            m = mpi[step][key]
            for col, name in ((1, "alpha_max"), (2, "force")):
                assert math.isclose(s[col], m[col], rel_tol=DUMP_RTOL, abs_tol=0.0), (
                    f"{name} of contact {key} at step {step}: serial {s[col]!r}, 2 ranks {m[col]!r}"
                )


def test_atoms_match_serial(runs: dict[str, ChainRun]) -> None:
    """Positions, velocities and forces (dump custom, %.12g) of every bead at every dump."""
    serial, mpi = runs["serial"].atoms, runs["mpi"].atoms
    assert sorted(serial) == sorted(mpi)
    for step in serial:
        assert (serial[step][:, 0] == mpi[step][:, 0]).all()
        for col, name in ((1, "x"), (2, "vx"), (3, "fx")):
            for atom, s, m in zip(
                serial[step][:, 0], serial[step][:, col], mpi[step][:, col], strict=True
            ):
                assert math.isclose(s, m, rel_tol=DUMP_RTOL, abs_tol=0.0), (
                    f"{name} of atom {atom:.0f} at step {step}: serial {s!r}, 2 ranks {m!r}"
                )


def test_thermo_matches_serial(runs: dict[str, ChainRun]) -> None:
    serial, mpi = thermo_table(runs["serial"].stdout), thermo_table(runs["mpi"].stdout)
    assert serial["Step"] == mpi["Step"]
    assert serial["Step"][-1] == round(T_END / 5e-9)
    assert serial["v_dissipated"][-1] > 0.0
    for name in ("c_ke", "PotEng", "v_dissipated"):
        for step, s, m in zip(serial["Step"], serial[name], mpi[name], strict=True):
            assert math.isclose(s, m, rel_tol=THERMO_RTOL, abs_tol=0.0), (
                f"{name} at step {step:.0f}: serial {s!r}, 2 ranks {m!r}"
            )


# the drifting chain below is dumped with 17 digits; serial and 2-rank runs differ at most in
# the last bits of global sums (thermo), ~1e-16 relative, so 1e-12 is a tight bound with room
TIGHT = 1e-12
DRIFT_EVERY = 3000
DRIFT_STEPS = 66000


@pytest.fixture(scope="module")
def drifting(tmp_path_factory: pytest.TempPathFactory) -> dict[int, Path]:
    """The striker chain of tests/chain_helpers.py moving as a whole at 30 m/s through a fixed
    box whose middle (the rank boundary) lies 0.6 bead spacings ahead of bead 9: bead 9 moves
    to rank 1, taking its yielded contact records along, while the wave passes it."""
    chain = Chain(drift=30.0, x_box=(-0.5, 17.7))
    dirs: dict[int, Path] = {}
    for nprocs in (1, 2):
        out = tmp_path_factory.mktemp(f"drift-{nprocs}")
        script = out / "drift.in"
        script.write_text(
            chain_state(chain)
            + chain_dynamics(chain, out, "D", DRIFT_EVERY, DRIFT_EVERY)
            + "compute        owner all property/atom proc\n"
            + f"dump           owner all custom {DRIFT_EVERY} {out}/owner.dump id c_owner\n"
            + "dump_modify    owner sort id\n"
            + f"run            {DRIFT_STEPS}\n"
        )
        proc = run_lmp(script, nprocs=nprocs, cwd=out, timeout=120)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        (out / "screen.txt").write_text(proc.stdout)
        dirs[nprocs] = out
    return dirs


def test_records_migrate_with_their_atom(drifting: dict[int, Path]) -> None:
    """An atom with yielded contacts changes rank mid-wave, and the run still matches the
    serial one in every contact value, position, velocity and the dissipated energy."""
    owner = read_atoms(drifting[2] / "owner.dump")
    contacts = {n: read_contacts(d / "contacts_D.dump") for n, d in drifting.items()}
    steps = sorted(owner)
    movers = []
    for before, after in zip(steps, steps[1:], strict=False):
        moved = owner[before][:, 1] != owner[after][:, 1]
        for atom in owner[before][moved, 0].astype(int):
            yielded = [k for k, v in contacts[2][before].items() if atom in k and v[4] > 0.0]
            if yielded:
                movers.append((atom, before, yielded))
    assert movers, "no atom with yielded contacts changed rank"

    atoms = {n: read_atoms(d / "atoms_D.dump") for n, d in drifting.items()}
    assert sorted(contacts[1]) == sorted(contacts[2]) == list(range(0, DRIFT_STEPS + 1, 3000))
    for step in contacts[1]:
        for col, name in enumerate(CONTACT_COLUMNS):
            diff = contact_difference(contacts[1][step], contacts[2][step], col)
            assert diff <= TIGHT, f"{name} differs by {diff:.3g} at step {step}"
        for col, name in enumerate(ATOM_COLUMNS, start=1):
            diff = relative_difference(atoms[1][step][:, col], atoms[2][step][:, col])
            assert diff <= TIGHT, f"{name} differs by {diff:.3g} at step {step}"
    thermo = {n: thermo_table((d / "screen.txt").read_text()) for n, d in drifting.items()}
    assert thermo[1]["Step"] == thermo[2]["Step"]
    for s, m in zip(thermo[1]["v_dissipated"], thermo[2]["v_dissipated"], strict=True):
        assert math.isclose(s, m, rel_tol=TIGHT, abs_tol=0.0)
    assert thermo[1]["v_dissipated"][-1] > 0.0


def test_overlap_error_on_rank_one(tmp_path: Path) -> None:
    """Beads placed inside each other on rank 1 stop a 2-rank run with the error naming them,
    instead of hanging or dying silently. Found in setup, the error is collective (error->all
    printed by rank 0): an error->one from rank 1 followed by MPI_Abort lost its message in
    about one run in ten."""
    d = 2.0 * Chain().radius
    script = tmp_path / "overlap.in"
    script.write_text(
        "units si\natom_style sphere\natom_modify map array\nnewton off\nboundary f f f\n"
        "processors 2 1 1\nregion box block -0.05 0.05 -0.05 0.05 -0.05 0.05\n"
        "create_box 1 box\n"
        "create_atoms 1 single -0.03 0 0 units box\n"  # rank 0 owns this bead only
        "create_atoms 1 single 0.02 0 0 units box\n"
        f"create_atoms 1 single {0.02 + d - 0.15 * d / 4} 0 0 units box\n"  # alpha = 0.15 R*
        f"set type 1 diameter {d}\nset type 1 density 8500\n"
        "pair_style gran/ep warn_overlap 0.05 max_overlap 0.1\n"
        f"pair_coeff 1 1 pag {Chain().e_mod} {Chain().nu} {Chain().sigma_y}\n"
        "run 0\n"
    )
    proc = run_lmp(script, nprocs=2, cwd=tmp_path, timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert re.search(
        r"ERROR: Pair gran/ep: overlap alpha/R\* = 0\.15 between atoms (2 and 3|3 and 2) "
        r"exceeds max_overlap 0\.1",
        out,
    ), out[-2000:]
