"""Restarts, ``run 0`` and neighbor-list rebuilds must not disturb the contact history.

The chain (tests/chain_helpers.py: the commands of inputs/chain.in for 16 beads, with a light
bead 1 striking the chain at 10 m/s instead of the force pulse: the striker's contact yields and
separates within 30 us while the wave goes on yielding contacts, some of which lose their force)
is run three ways:

A. ``STEPS`` steps straight;
B. half of them, ``write_restart``, then a fresh LAMMPS that reads the restart, defines again
   what a restart file does not hold (newton, neighbor settings, time step, fixes, computes,
   thermo, dumps) and runs the second half.

Positions and velocities are stored in the restart file as binary doubles, and so is every
contact record of fix GRAN_EP_HISTORY, so B repeats A's floating-point operations: the force
on a bead is the sum of two contact forces (commutative, hence exact in any order), and the
force-free setup step after ``read_restart`` evaluates the same records as A's step did. The
runs are in fact bitwise identical; the tolerance ``TIGHT`` below only allows a last-bit
difference in a global sum (thermo reductions and the dissipation summed over contact records
visit atoms in another order after a restart, re-sort or on another number of ranks: a few
ulps, ~1e-16 relative), with a wide margin under what a lost or altered record would give
(even a 1e-6 change of sigma_y at the restart is seen, see the control test below).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.core.runtime import new_lammps
from tests.chain_helpers import (
    ATOM_COLUMNS,
    CONTACT_COLUMNS,
    Chain,
    ContactRows,
    FloatArray,
    chain_dynamics,
    chain_state,
    contact_difference,
    contacts_from_computes,
    read_atoms,
    read_contacts,
    read_restart_commands,
    relative_difference,
    yielded_then_separated,
)
from tests.conftest import run_lmp, thermo_table

# A global sum in another order differs in its last bits (~1e-16 relative); 1e-12 leaves four
# orders of magnitude for that and is still far below any physical change (see module doc).
TIGHT = 1e-12

EVERY = 3000  # steps between dumps and thermo lines (15 us)


@dataclass(frozen=True)
class Case:
    chain: Chain
    half: int  # steps before the restart; the whole run is twice that
    force_free: bool  # some contact is unloaded below its residual overlap then (checked)


CASES = {
    # main case: at 165 us the striker's contact (1, 2) has yielded and separated, the wave
    # is still yielding contacts, and the far end (15, 16) separates before 330 us
    "pag-printed": Case(Chain(), 33000, True),
    # settings stored in the restart (pag_form, max_contacts, thornton_pressure) must come back
    "pag-continuous": Case(Chain(pag_form="continuous", options="max_contacts 4"), 33000, True),
    "thornton-sigma_y": Case(
        Chain(model="thornton", options="thornton_pressure sigma_y"), 33000, False
    ),
}


@dataclass
class Run:
    contacts: dict[int, ContactRows]
    atoms: dict[int, FloatArray]
    thermo: dict[str, list[float]]


def run_inprocess(script: str, log: Path) -> None:
    """Run a script in a fresh in-process LAMMPS that logs to ``log``."""
    lmp = new_lammps(["-log", str(log), "-screen", "none", "-nocite"])
    try:
        lmp.commands_string(script)
    finally:
        lmp.close()


def collect(out: Path, tag: str, log_text: str) -> Run:
    return Run(
        read_contacts(out / f"contacts_{tag}.dump"),
        read_atoms(out / f"atoms_{tag}.dump"),
        thermo_table(log_text),
    )


def assert_same_run(reference: Run, other: Run, steps: list[int], label: str) -> None:
    """``other`` matches ``reference`` at every step listed, to ``TIGHT``."""
    for step in steps:
        for col, name in enumerate(CONTACT_COLUMNS):
            diff = contact_difference(reference.contacts[step], other.contacts[step], col)
            assert diff <= TIGHT, f"{label}: {name} differs by {diff:.3g} at step {step}"
        ref_atoms, got_atoms = reference.atoms[step], other.atoms[step]
        np.testing.assert_array_equal(ref_atoms[:, 0], got_atoms[:, 0])
        for col, column in enumerate(ATOM_COLUMNS, start=1):
            diff = relative_difference(ref_atoms[:, col], got_atoms[:, col])
            assert diff <= TIGHT, f"{label}: {column} differs by {diff:.3g} at step {step}"
    ref_steps = reference.thermo["Step"]
    for k, thermo_step in enumerate(other.thermo["Step"]):
        j = ref_steps.index(thermo_step)
        for name in ("c_ke", "PotEng", "v_dissipated"):
            a, b = reference.thermo[name][j], other.thermo[name][k]
            assert math.isclose(a, b, rel_tol=TIGHT, abs_tol=0.0), (
                f"{label}: {name} {b!r} != {a!r} at step {thermo_step:.0f}"
            )


def make_runs(name: str, out: Path) -> dict[str, Any]:
    """Run A (straight) and B (half, restart, half) of one case in ``out``."""
    case = CASES[name]
    chain, half = case.chain, case.half
    restart = out / "half.restart"
    run_inprocess(
        chain_state(chain) + chain_dynamics(chain, out, "A", EVERY, EVERY) + f"run {2 * half}\n",
        out / "A.log",
    )
    run_inprocess(
        chain_state(chain)
        + chain_dynamics(chain, out, "B1", EVERY, EVERY)
        + f"run {half}\nwrite_restart {restart}\n",
        out / "B1.log",
    )
    run_inprocess(
        read_restart_commands(restart)
        + chain_dynamics(chain, out, "B2", EVERY, EVERY)
        + f"run {half}\n",
        out / "B2.log",
    )
    return {
        "name": name,
        "case": case,
        "out": out,
        "restart": restart,
        "A": collect(out, "A", (out / "A.log").read_text()),
        "B2": collect(out, "B2", (out / "B2.log").read_text()),
    }


@pytest.fixture(scope="module")
def run_cache(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str], dict[str, Any]]:
    """Runs of each case, made once per module."""
    cache: dict[str, dict[str, Any]] = {}

    def get(name: str) -> dict[str, Any]:
        if name not in cache:
            cache[name] = make_runs(name, tmp_path_factory.mktemp(f"restart-{name}"))
        return cache[name]

    return get


@pytest.fixture(scope="module", params=list(CASES))
def restarted(request: Any, run_cache: Callable[[str], dict[str, Any]]) -> dict[str, Any]:
    """Runs A and B of every case."""
    return run_cache(request.param)


@pytest.fixture(scope="module")
def main_case(run_cache: Callable[[str], dict[str, Any]]) -> dict[str, Any]:
    """Runs A and B of the main case (the other tests need only this one)."""
    return run_cache("pag-printed")


def test_restart_state_is_mid_wave(restarted: dict[str, Any]) -> None:
    """The restart happens after contacts yielded and some separated (or lost their force), and
    contacts go on yielding afterwards; otherwise the comparison would prove little."""
    case: Case = restarted["case"]
    a: Run = restarted["A"]
    at_half = a.contacts[case.half]
    assert sum(1 for v in at_half.values() if v[4] > 0.0) >= 3, "too few yielded contacts"
    assert yielded_then_separated(a.contacts, case.half), "no yielded contact separated"
    if case.force_free:
        # unloaded below the residual overlap: still touching, but no force
        assert any(v[2] == 0.0 and v[4] > 0.0 for v in at_half.values()), "no force-free contact"
    half_row = a.thermo["Step"].index(case.half)
    assert a.thermo["v_dissipated"][half_row] > 0.0
    # the second half still dissipates energy, so history keeps changing after the restart
    assert a.thermo["v_dissipated"][-1] > a.thermo["v_dissipated"][half_row] * (1 + 1e-6)


def test_restart_continues_exactly(restarted: dict[str, Any]) -> None:
    case: Case = restarted["case"]
    a: Run = restarted["A"]
    b: Run = restarted["B2"]
    steps = sorted(b.contacts)
    assert steps[0] == case.half and steps[-1] == 2 * case.half
    assert b.thermo["Step"][0] == case.half and b.thermo["Step"][-1] == 2 * case.half
    assert_same_run(a, b, steps, f"restart {restarted['name']}")


@pytest.mark.mpi
def test_restart_read_on_two_ranks(main_case: dict[str, Any]) -> None:
    """The serially written restart read by ``mpiexec -n 2`` continues as the serial run."""
    case: Case = main_case["case"]
    out: Path = main_case["out"]
    chain = case.chain
    script = out / "read_two_ranks.in"
    script.write_text(
        read_restart_commands(main_case["restart"])
        + chain_dynamics(chain, out, "MPI", EVERY, EVERY)
        + f"run {case.half}\n"
    )
    proc = run_lmp(script, nprocs=2, cwd=out, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "2 by 1 by 1 MPI processor grid" in proc.stdout
    mpi = collect(out, "MPI", proc.stdout)
    assert_same_run(main_case["A"], mpi, sorted(mpi.contacts), "2-rank restart")


@pytest.mark.mpi
def test_restart_written_on_two_ranks(main_case: dict[str, Any], tmp_path: Path) -> None:
    """The first half on 2 ranks, written there, read and finished serially: records of atoms
    owned by either rank come back."""
    case: Case = main_case["case"]
    chain = case.chain
    restart = tmp_path / "two_ranks.restart"
    script = tmp_path / "first_half.in"
    script.write_text(
        chain_state(chain)
        + chain_dynamics(chain, tmp_path, "W", EVERY, EVERY)
        + f"run {case.half}\nwrite_restart {restart}\n"
    )
    proc = run_lmp(script, nprocs=2, cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "2 by 1 by 1 MPI processor grid" in proc.stdout
    run_inprocess(
        read_restart_commands(restart)
        + chain_dynamics(chain, tmp_path, "S", EVERY, EVERY)
        + f"run {case.half}\n",
        tmp_path / "S.log",
    )
    serial = collect(tmp_path, "S", (tmp_path / "S.log").read_text())
    assert_same_run(main_case["A"], serial, sorted(serial.contacts), "restart from 2 ranks")


def test_restart_comparison_detects_a_small_change(
    main_case: dict[str, Any], tmp_path: Path
) -> None:
    """Control: the comparison is able to fail. A restart written after sigma_y was changed by
    1e-6 (relative) continues differently, far beyond ``TIGHT``, since the contacts that load
    further in the second half follow a slightly different law."""
    case: Case = main_case["case"]
    chain = case.chain
    changed = tmp_path / "changed.restart"
    soft = replace(chain, sigma_y=chain.sigma_y * (1.0 + 1e-6))
    run_inprocess(
        chain_state(chain)
        + chain_dynamics(chain, tmp_path, "D1", EVERY, EVERY)
        + f"run {case.half}\n"
        + soft.pair_commands()
        + f"write_restart {changed}\n",
        tmp_path / "D1.log",
    )
    run_inprocess(
        read_restart_commands(changed)
        + chain_dynamics(chain, tmp_path, "D2", EVERY, EVERY)
        + f"run {case.half}\n",
        tmp_path / "D2.log",
    )
    d = collect(tmp_path, "D2", (tmp_path / "D2.log").read_text())
    final = 2 * case.half
    diff = contact_difference(main_case["A"].contacts[final], d.contacts[final], 1)
    assert diff > 1e3 * TIGHT, f"a 1e-6 change of sigma_y moved alpha_max by only {diff:.3g}"


def test_run_zero_keeps_history(
    main_case: dict[str, Any], lammps_factory: Callable[..., Any], tmp_path: Path
) -> None:
    """``run 0`` mid-wave changes neither alpha_max nor the dissipated energy, and the run
    continued after two ``run 0`` ends where the uninterrupted run A ends."""
    case: Case = main_case["case"]
    chain = case.chain
    lmp = lammps_factory()
    lmp.commands_string(
        chain_state(chain) + chain_dynamics(chain, tmp_path, "Z", 0, EVERY) + f"run {case.half}\n"
    )
    before = contacts_from_computes(lmp)
    dissipated_before = lmp.extract_variable("dissipated")
    assert dissipated_before > 0.0
    lmp.command("run 0")
    lmp.command("run 0")
    after = contacts_from_computes(lmp)
    dissipated_after = lmp.extract_variable("dissipated")
    assert set(before) == set(after)
    for key in before:
        # the same records evaluated at the same positions: bitwise the same
        np.testing.assert_array_equal(before[key], after[key], err_msg=f"contact {key}")
    assert math.isclose(dissipated_before, dissipated_after, rel_tol=TIGHT, abs_tol=0.0)

    lmp.command(f"run {case.half}")
    final = contacts_from_computes(lmp)
    reference: Run = main_case["A"]
    for col, name in enumerate(CONTACT_COLUMNS):
        diff = contact_difference(reference.contacts[2 * case.half], final, col)
        assert diff <= TIGHT, f"after run 0: {name} differs by {diff:.3g}"
    assert math.isclose(
        lmp.extract_variable("dissipated"),
        reference.thermo["v_dissipated"][-1],
        rel_tol=TIGHT,
        abs_tol=0.0,
    )
    x = np.array(lmp.numpy.extract_atom("x")[: chain.n], copy=True)
    ids = np.array(lmp.numpy.extract_atom("id")[: chain.n], copy=True)
    x_ref = reference.atoms[2 * case.half]
    order = np.argsort(ids)
    np.testing.assert_array_equal(ids[order], x_ref[:, 0])
    assert relative_difference(x[order, 0], x_ref[:, 1]) <= TIGHT


def test_neighbor_check_no_matches_check_yes(main_case: dict[str, Any], tmp_path: Path) -> None:
    """Rebuilding the neighbor list every step (check no) gives run A's result: rebuilds may
    reorder pairs, which must not touch the history or the forces."""
    case: Case = main_case["case"]
    chain = case.chain
    run_inprocess(
        chain_state(chain)
        + chain_dynamics(chain, tmp_path, "N", EVERY, EVERY, check="no")
        + f"run {2 * case.half}\n",
        tmp_path / "N.log",
    )
    log = (tmp_path / "N.log").read_text()
    a: Run = main_case["A"]
    n = collect(tmp_path, "N", log)
    # the setting did take effect: A rebuilt a few times, N at every step
    builds = [int(line.split()[-1]) for line in log.splitlines() if "Neighbor list builds" in line]
    assert builds == [2 * case.half]
    assert_same_run(a, n, sorted(n.contacts), "check no")


def collision_restart(path: Path, max_contacts: int, beads: int) -> None:
    """Bead 1 (and bead 3, if ``beads`` is 3) in mid-collision with bead 2, yielded, written
    with ``max_contacts``."""
    d = 2.0 * Chain().radius
    centres = [-d, 0.0, d][:beads]
    run_inprocess(
        "units si\natom_style sphere\natom_modify map array\nnewton off\nboundary f f f\n"
        "region box block -0.05 0.05 -0.05 0.05 -0.05 0.05\ncreate_box 1 box\n"
        + "".join(f"create_atoms 1 single {x} 0 0\n" for x in centres)
        + f"set type 1 diameter {d}\nset type 1 density 8500\n"
        "velocity all set 0 0 0 units box\nset atom 1 vx 1.0\n"
        + ("set atom 3 vx -1.0\n" if beads == 3 else "")
        + f"pair_style gran/ep max_contacts {max_contacts}\n"
        f"pair_coeff 1 1 pag {Chain().e_mod} {Chain().nu} {Chain().sigma_y}\n"
        "compute pair all pair gran/ep\nthermo_style custom step pe c_pair[1]\n"
        "fix 1 all nve\ntimestep 1e-9\nrun 10000\n"
        f"write_restart {path}\n",
        path.with_suffix(".log"),
    )
    assert thermo_table(path.with_suffix(".log").read_text())["c_pair[1]"][-1] > 0.0


def test_restart_keeps_max_contacts(lammps_factory: Callable[..., Any], tmp_path: Path) -> None:
    """``max_contacts 1`` comes back from the restart: a third bead hitting bead 2 (which holds
    its record of the collision with bead 1) overflows it; with 2 it does not."""
    restart = tmp_path / "collision.restart"
    d = 2.0 * Chain().radius
    # create_atoms is refused until a run has consumed the restart's per-atom data
    third = (
        "fix 1 all nve\ntimestep 1e-9\nrun 0\n"
        f"create_atoms 1 single {d} 0 0\nset atom 3 diameter {d}\nset atom 3 density 8500\n"
        "set atom 3 vx -1.0\nrun 10000\n"
    )
    collision_restart(restart, 1, beads=2)
    lmp = lammps_factory()
    with pytest.raises(Exception, match=r"atom 2 would remember more than 1 contacts"):
        lmp.commands_string(read_restart_commands(restart) + third)

    collision_restart(restart, 2, beads=2)
    lmp = lammps_factory()
    lmp.commands_string(read_restart_commands(restart) + third)


def test_restart_refuses_a_smaller_max_contacts(
    lammps_factory: Callable[..., Any], tmp_path: Path
) -> None:
    """Asking for fewer slots than an atom's records in the restart file is an error naming
    the atom, not a silent loss of history."""
    restart = tmp_path / "collision.restart"
    collision_restart(restart, 2, beads=3)
    lmp = lammps_factory()
    with pytest.raises(
        Exception, match=r"restart file holds 2 contacts for atom 2 but max_contacts is 1"
    ):
        lmp.commands_string(
            read_restart_commands(restart)
            + "pair_style gran/ep max_contacts 1\nfix 1 all nve\nrun 0\n"
        )


def test_restart_does_not_restore_newton(
    lammps_factory: Callable[..., Any], tmp_path: Path
) -> None:
    """A restart file does not set ``newton``: without ``newton off`` before ``read_restart``
    LAMMPS keeps its default (on), which the pair style refuses with a clear error."""
    restart = tmp_path / "collision.restart"
    collision_restart(restart, 2, beads=2)
    lmp = lammps_factory()
    with pytest.raises(Exception, match=r"Pair gran/ep requires newton pair off"):
        lmp.commands_string(f"read_restart {restart}\nfix 1 all nve\nrun 0\n")
