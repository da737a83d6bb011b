"""pair_style gran/ep loading_work gauss|trapezoid: how a contact record adds the work of a
loading step above yield (docs/pair_gran_ep.md).

gauss (the default) integrates the loading curve; trapezoid adds (F_old + F_new)/2 d(alpha_max),
the rule velocity Verlet's own work on the beads follows. The forces do not depend on the
record's work slot, so both rules give bitwise the same motion: only the dissipation (and with
it the energy balance) differs, by the trapezoid's O(dt^2) quadrature error.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.core.runtime import new_lammps
from tests.chain_helpers import (
    Chain,
    chain_dynamics,
    chain_state,
    contacts_from_computes,
    read_restart_commands,
)
from tests.conftest import INPUTS, run_lmp, thermo_table

Factory = Callable[..., Any]


def chain_run(tmp_path: Path, loading_work: str) -> dict[str, np.ndarray]:
    """inputs/chain.in, the paper's 100-bead pag chain under the 20 kN pulse at dt 5 ns."""
    proc = run_lmp(INPUTS / "chain.in", {
        "out": tmp_path, "N": 100, "P": 20e3, "T": 10e-6, "dt": 5e-9, "t_end": 150e-6,
        "thermo_every": 500, "loading_work": loading_work,
    }, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    return {k: np.array(v) for k, v in thermo_table(proc.stdout).items()}


def test_trapezoid_closes_the_chain_balance(tmp_path: Path) -> None:
    """With trapezoid, kinetic + pe + dissipated - work closes >= 10x better than with gauss,
    and the dissipation differs from gauss's by < 1e-4 relative."""
    gauss = chain_run(tmp_path, "gauss")
    trapezoid = chain_run(tmp_path, "trapezoid")
    # the rule is bookkeeping only: the motion is the same, bit for bit
    np.testing.assert_array_equal(gauss["c_ke"], trapezoid["c_ke"])
    np.testing.assert_array_equal(gauss["PotEng"], trapezoid["PotEng"])
    work = gauss["v_work"][1:]
    closure = {name: float(np.max(np.abs(run["v_balance"][1:]) / work))
               for name, run in (("gauss", gauss), ("trapezoid", trapezoid))}
    # measured 1.54e-6 (gauss: the closed-form integral is exact, Verlet's work is not) and
    # 3.1e-8 (trapezoid: Verlet's kinetic energy change over a step is the trapezoid of the
    # force over the step, up to a term that telescopes), a factor 49
    assert closure["trapezoid"] < closure["gauss"] / 10, closure
    d_gauss, d_trap = gauss["v_dissipated"][-1], trapezoid["v_dissipated"][-1]
    assert d_gauss > 0.5 * work[-1]
    # the trapezoid's error over a loading step is -h^3 F''/12 with h = d(alpha_max), summed
    # over a contact's ~1e3 loading steps: O((h / alpha_max)^2); measured -1.7e-6. 1e-4 leaves
    # a factor 60 and still refuses a first-order rule (a rectangle: ~h / alpha_max ~ 1e-3)
    assert abs(d_trap - d_gauss) / d_gauss < 1e-4
    assert d_trap != d_gauss


def two_bead(factory: Factory, **variables: Any) -> tuple[float, float]:
    """inputs/two_bead.in in-process: (dissipated energy, restitution) at full precision."""
    lmp = factory(thermo_every=10**7, **variables)
    lmp.file(str(INPUTS / "two_bead.in"))
    return float(lmp.extract_variable("dissipated")), float(lmp.extract_variable("restitution"))


@pytest.mark.parametrize("wall", ["none", "rigid"])
def test_trapezoid_converges_to_gauss_at_second_order(lammps_factory: Factory,
                                                     wall: str) -> None:
    """Two beads (or a bead on fix wall/gran_ep, which takes the pair's rule) at 5 m/s:
    D_trapezoid - D_gauss falls 4x as dt halves."""
    differences = []
    for dt in (4e-9, 2e-9, 1e-9):
        d_gauss, e_gauss = two_bead(lammps_factory, model="pag", v=5.0, dt=dt, wall=wall)
        d_trap, e_trap = two_bead(lammps_factory, model="pag", v=5.0, dt=dt, wall=wall,
                                  loading_work="trapezoid")
        assert e_trap == e_gauss    # the same motion
        differences.append((d_trap - d_gauss) / d_gauss)
    # measured 2.8e-8, 7.0e-9, 1.7e-9 (either scene): the trapezoid overestimates the work
    # of a concave loading curve
    assert all(d > 0.0 for d in differences)
    assert differences[0] < 1e-7
    # measured ratios 3.993-4.000: a smooth second-order error; the loading steps' lengths
    # are not exactly halved at the turning point, hence the 5 % margin
    for coarse, fine in zip(differences, differences[1:], strict=False):
        assert coarse / fine == pytest.approx(4.0, rel=0.05)


def inprocess(script: str) -> dict[str, Any]:
    """Run ``script`` in a fresh LAMMPS: atoms by ID (x, v), contacts, c_pair[1]."""
    lmp = new_lammps(["-log", "none", "-screen", "none", "-nocite"])
    try:
        lmp.commands_string(script)
        ids = np.array(lmp.numpy.extract_atom("id"), copy=True)
        order = np.argsort(ids)
        x = np.array(lmp.numpy.extract_atom("x"), copy=True)[order]
        v = np.array(lmp.numpy.extract_atom("v"), copy=True)[order]
        contacts = contacts_from_computes(lmp)
        dissipated = float(lmp.extract_variable("dissipated"))
    finally:
        lmp.close()
    return {"x": x, "v": v, "contacts": contacts, "dissipated": dissipated}


def assert_bitwise(a: dict[str, Any], b: dict[str, Any]) -> None:
    np.testing.assert_array_equal(a["x"], b["x"])
    np.testing.assert_array_equal(a["v"], b["v"])
    assert sorted(a["contacts"]) == sorted(b["contacts"])
    for key, values in a["contacts"].items():
        np.testing.assert_array_equal(values, b["contacts"][key])
    assert a["dissipated"] == b["dissipated"]


STEPS = 20000    # 100 us: the striker's contact yields and the wave yields contacts down the chain


@pytest.mark.parametrize(("model", "options"), [
    ("pag", "loading_work gauss"),
    # Thornton's plastic line is linear, Hertz has no record: trapezoid is their integral
    ("thornton", "loading_work trapezoid"),
    ("hertz", "loading_work trapezoid"),
])
def test_rules_that_change_nothing(tmp_path: Path, model: str, options: str) -> None:
    """gauss is the default, bit for bit (against no keyword); trapezoid changes nothing but
    PAG's work."""
    def run(opts: str) -> dict[str, Any]:
        chain = Chain(model=model, options=opts)
        return inprocess(chain_state(chain) + chain_dynamics(chain, tmp_path, "x", 0, 10**7)
                         + f"run {STEPS}\n")

    reference, other = run(""), run(options)
    if model != "hertz":
        assert reference["dissipated"] > 0.0
    assert_bitwise(reference, other)
    if model == "pag":
        # control: the comparison sees the rule
        assert run("loading_work trapezoid")["dissipated"] != reference["dissipated"]


HALF = 10000    # the restart at 50 us, mid-wave: contacts go on yielding afterwards


def restart_runs(tmp_path: Path) -> tuple[Chain, Path, dict[str, Any]]:
    """A trapezoid chain straight for 2 HALF steps; the same for HALF steps, written."""
    chain = Chain(options="loading_work trapezoid")
    straight = inprocess(chain_state(chain) + chain_dynamics(chain, tmp_path, "A", 0, 10**7)
                         + f"run {2 * HALF}\n")
    restart = tmp_path / "half.restart"
    first = inprocess(chain_state(chain) + chain_dynamics(chain, tmp_path, "B", 0, 10**7)
                      + f"run {HALF}\nwrite_restart {restart}\n")
    # the second half still loads contacts, so a rule lost at the restart would show
    assert straight["dissipated"] > first["dissipated"] * (1 + 1e-3)
    return chain, restart, straight


def test_restart_keeps_the_rule(tmp_path: Path) -> None:
    """read_restart brings loading_work trapezoid back: the run continues bit for bit."""
    chain, restart, straight = restart_runs(tmp_path)
    resumed = inprocess(read_restart_commands(restart)
                        + chain_dynamics(chain, tmp_path, "C", 0, 10**7) + f"run {HALF}\n")
    assert_bitwise(straight, resumed)
    # control: gauss from the restart on (the pair style given anew, the records read back)
    gauss = inprocess(read_restart_commands(restart) + chain.pair_commands().replace(
        "loading_work trapezoid", "") + chain_dynamics(chain, tmp_path, "D", 0, 10**7)
        + f"run {HALF}\n")
    assert gauss["dissipated"] != resumed["dissipated"]


@pytest.mark.mpi
def test_restart_read_on_two_ranks_keeps_the_rule(tmp_path: Path) -> None:
    """The serial restart read by 2 ranks: both use trapezoid (read_restart_settings
    broadcasts it), the dissipation is the serial run's."""
    chain, restart, straight = restart_runs(tmp_path)
    script = tmp_path / "two_ranks.in"
    script.write_text(read_restart_commands(restart)
                      + chain_dynamics(chain, tmp_path, "M", 0, 10**7) + f"run {HALF}\n"
                      + 'print "granwave dissipated $(v_dissipated:%.17g)"\n')
    proc = run_lmp(script, nprocs=2, cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "2 by 1 by 1 MPI processor grid" in proc.stdout
    match = re.search(r"granwave dissipated (\S+)", proc.stdout)
    assert match, proc.stdout[-2000:]
    # a sum over two ranks' atoms in another order: a few ulps (1e-12 leaves 1e4 of margin);
    # a rank on gauss would be ~1e-6 off (test_trapezoid_closes_the_chain_balance)
    assert float(match.group(1)) == pytest.approx(straight["dissipated"], rel=1e-12)


@pytest.mark.parametrize("value", ["simpson", "Gauss", "1"])
def test_bad_value_is_refused(lammps_factory: Factory, value: str) -> None:
    """An unknown rule stops at pair_style, naming it and the choices."""
    lmp = lammps_factory()
    lmp.commands_string("units si\natom_style sphere\nregion box block 0 1 0 1 0 1\n"
                        "create_box 1 box\n")
    with pytest.raises(Exception, match=rf"loading_work must be gauss or trapezoid, "
                                        rf"got {value}"):
        lmp.command(f"pair_style gran/ep loading_work {value}")


def test_input_refuses_a_bad_rule(tmp_path: Path) -> None:
    """-var loading_work reaches pair_style in inputs/chain.in (and its message)."""
    proc = run_lmp(INPUTS / "chain.in", {"out": tmp_path, "N": 4, "t_end": 1e-8,
                                         "loading_work": "midpoint"}, cwd=tmp_path)
    assert proc.returncode != 0
    assert "loading_work must be gauss or trapezoid, got midpoint" in proc.stdout + proc.stderr
