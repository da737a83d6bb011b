"""Disordered packings (issue 8): prepared inside LAMMPS from a seed, stored, and hit.

One small packing (96 grains, polydispersity 0.2, free sides; a periodic one where the sides
matter) is prepared once per module; the impact runs hit its middle row-0 bead with the
paper's pulse (20 kN, 10 us: contacts near the load yield) or a striker at 1 m/s, for 30 us.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.core.logs import parse_thermo
from granwave.core.material import reduced
from granwave.core.plugin import input_path
from granwave.core.runtime import new_lammps, run_input
from granwave.packing import PackingScene, run_packing
from granwave.packing.analysis import contact_map
from granwave.packing.prepare import prepare
from granwave.packing.random_packing import REST
from granwave.packing.stored import contact_overlaps, read_packing
from tests.chain_helpers import read_contacts

BIN = Path(sys.executable).parent
SCENE = PackingScene(lattice="random", across=8, rows=12, polydispersity=0.2, seed=5,
                     load="bead", t_end=30e-6, sample_every=200)

# The prepared packing: its largest overlap is below REST alpha_y of the smallest pair (the
# input's own stop condition, checked again here on the stored file), far below yield
# (alpha/alpha_y(R*) < 1 is what "no contact above yield" means).
# Left alone for 100 us (20000 steps, no load, no damping, open boundaries), it can gain at
# most the elastic energy it stores (energy is conserved by elastic contacts, and nothing
# yields below alpha_y); measured: 5e-16 J per grain (stored: 7e-16 J), against 2e-3 J for a
# 1 m/s striker.
KE_PER_GRAIN_BOUND = 1e-14   # J: 20x what was measured, 11 orders below a striker's energy


def _contacts_csv(path: Path) -> dict[tuple[int, int], float]:
    with open(path) as fh:
        return {(int(r["id1"]), int(r["id2"])): float(r["alpha_max"]) for r in csv.DictReader(fh)}


@pytest.fixture(scope="module")
def first(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The scene run from its seed: prepared, then hit."""
    out = tmp_path_factory.mktemp("random-first")
    run_packing(SCENE, out)
    return out


def test_same_seed_same_packing(tmp_path: Path, first: Path) -> None:
    """The same seed prepares the same data file, bit for bit (positions and radii written
    with 17 digits by write_data); another seed another packing."""
    again = prepare(SCENE, tmp_path / "again.data")
    assert again is not None
    a, b = read_packing(first / "lammps" / "prepared.data"), read_packing(again.path)
    for name in ("ids", "x", "y", "z", "radius"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (first / "lammps" / "prepared.data").read_bytes() == again.path.read_bytes()
    other = read_packing(prepare(SCENE.with_(seed=6), tmp_path / "other.data").path)  # type: ignore[union-attr]
    assert other.grains == a.grains
    assert not np.array_equal(np.sort(other.radius), np.sort(a.radius))
    assert not np.array_equal(np.sort(other.x), np.sort(a.x))


def test_packing_is_disordered_and_polydisperse(first: Path) -> None:
    """Radii fill R (1 +- 0.2) (96 draws: the extremes lie within 0.05 R of the bounds with
    probability 1 - 2 (0.875)^96 > 0.9999), and the beads touch: every bead not a rattler
    lies within 1e-4 R of a neighbour."""
    p = read_packing(first / "packing.data")
    r = SCENE.radius
    assert p.grains == SCENE.across * SCENE.rows
    assert p.radius.min() >= 0.8 * r and p.radius.max() <= 1.2 * r
    assert p.radius.min() < 0.85 * r and p.radius.max() > 1.15 * r
    near, _ = contact_overlaps(p.x, p.y, p.radius + 0.5e-4 * r, None)
    assert np.unique(near).size >= 0.85 * p.grains   # at most 15 % rattlers
    assert near.shape[0] >= 1.3 * p.grains          # a network, not pairs (z >= 2.6)


def test_prepared_packing_below_yield(first: Path) -> None:
    """No contact of the stored packing above yield; every overlap below REST alpha_y of the
    smallest pair, the preparation's stop condition."""
    p = read_packing(first / "packing.data")
    law = SCENE.material.law("pag")
    pairs, alpha = contact_overlaps(p.x, p.y, p.radius, None)
    rstar = reduced(p.radius[pairs[:, 0]], p.radius[pairs[:, 1]])
    ratio = alpha / np.array([law.alpha_y(float(s)) for s in rstar])
    assert ratio.size > 0
    assert ratio.max() < REST


def test_prepared_packing_at_rest(first: Path, tmp_path: Path) -> None:
    """The stored packing left alone with open boundaries for 100 us: no contact yields, and
    the kinetic energy it picks up stays within its stored elastic energy and below
    KE_PER_GRAIN_BOUND per grain."""
    scene = SCENE.with_(packing=str(first / "packing.data"), t_end=100e-6)
    variables = {**scene.variables(str(tmp_path)), "load": "none", "dump_every": "0"}
    run_input(input_path("packing.in"), variables, scene.steps, tmp_path / "log.lammps")
    thermo = parse_thermo((tmp_path / "log.lammps").read_text())
    ke, pe = np.asarray(thermo["c_ke"]), np.asarray(thermo["PotEng"])
    assert thermo["Step"][-1] == scene.steps
    assert max(thermo["v_dissipated"]) == 0.0
    # energy conservation of the elastic contacts: ke + pe constant to the integrator's error
    assert ke.max() <= pe[0] * (1.0 + 1e-3) + 1e-30
    assert ke.max() / scene.grains < KE_PER_GRAIN_BOUND
    print(f"stored elastic energy {pe[0] / scene.grains:.3g} J per grain; largest kinetic "
          f"energy in 100 us {ke.max() / scene.grains:.3g} J per grain")


def write_spheres(path: Path, ids: np.ndarray, x: np.ndarray, y: np.ndarray,
                  radius: np.ndarray, box: tuple[float, float, float, float]) -> None:
    """A LAMMPS data file of spheres (atom style sphere, one type, density REST's)."""
    rows = "".join(f"{int(i)} 1 {2 * float(r)!r} 8500 {float(xi)!r} {float(yi)!r} 0\n"
                   for i, xi, yi, r in zip(ids, x, y, radius, strict=True))
    path.write_text(f"spheres\n\n{ids.size} atoms\n1 atom types\n\n{box[0]!r} {box[1]!r} xlo xhi\n"
                    f"{box[2]!r} {box[3]!r} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n{rows}")


def test_impact_is_the_bead_lammps_loaded(first: Path, tmp_path: Path) -> None:
    """The analysis measures from the bead LAMMPS loaded (recorded in summary.json): the one
    whose contacts the wave reaches first, within a radius of the first contact. The packing
    is the seed's without the two right-most beads of row 0, so that row 0's middle bead is
    not the one nearest the packing's middle, where packing.in loads."""
    stored = read_packing(first / "lammps" / "packing.data")
    row = stored.row0()
    drop = np.isin(stored.ids, stored.ids[row][np.argsort(stored.x[row])[-2:]])
    keep = ~drop
    data = tmp_path / "skewed.data"
    write_spheres(data, stored.ids[keep], stored.x[keep], stored.y[keep], stored.radius[keep],
                  stored.box)
    scene = SCENE.with_(packing=str(data), across=2, rows=int(keep.sum()) // 2)
    result = run_packing(scene, tmp_path / "out")
    assert result is not None
    recorded = json.loads((tmp_path / "out" / "summary.json").read_text())["loaded"]["ids"]
    cmap = contact_map(result)
    assert [cmap.impact.bead] == recorded
    k = int(np.nanargmin(cmap.arrival))
    assert cmap.impact.bead in (cmap.id1[k], cmap.id2[k])
    assert cmap.distance[k] <= result.atoms["radius"].max()
    # the scene tells the two rules apart: row 0's middle bead is another one
    skewed = read_packing(data)
    in_row = skewed.row0()
    xmid = 0.5 * (skewed.x[in_row].min() + skewed.x[in_row].max())
    assert skewed.ids[in_row][np.argmin(np.abs(skewed.x[in_row] - xmid))] != recorded[0]


def test_rerun_from_packing_data(first: Path, tmp_path: Path) -> None:
    """Reusing DIR/packing.data (packing=FILE) reproduces the first run: the same atoms.csv
    and contacts.csv, byte for byte."""
    run_packing(SCENE.with_(packing=str(first / "packing.data")), tmp_path)
    for name in ("atoms.csv", "contacts.csv"):
        assert (tmp_path / name).read_bytes() == (first / name).read_bytes(), name
    assert not (tmp_path / "preparation.json").exists()
    assert (first / "preparation.json").exists()
    yielded = _contacts_csv(first / "contacts.csv")
    law = SCENE.material.law("pag")
    assert max(yielded.values()) > 5 * law.alpha_y(SCENE.radius / 2)   # the pulse yields


@pytest.mark.mpi
def test_two_ranks_equal_serial(first: Path, tmp_path: Path) -> None:
    """``mpiexec -n 2 granwave packing --lattice random ...`` prepares the same packing (on
    rank 0) and gives serial alpha_max to 1e-8 (relative). contacts.csv holds repr() of the
    dumped %.12g values, so a rounding step of the 12th digit (5e-12) is all a correct run may
    differ by; a contact record lost or stale at a rank boundary would be off by > 1e-4."""
    mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
    s = SCENE
    cmd = [mpiexec, "-n", "2", str(BIN / "granwave"), "packing", "--lattice", "random",
           "--across", str(s.across), "--rows", str(s.rows), "--polydispersity",
           str(s.polydispersity), "--seed", str(s.seed), "--load", "bead", "--t-end",
           str(s.t_end), "--sample-every", str(s.sample_every), "--out", str(tmp_path)]
    env = {**os.environ, "TQDM_DISABLE": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env,
                          check=False)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    summary = (tmp_path / "summary.json").read_text()
    assert '"ranks": 2' in summary
    assert (tmp_path / "atoms.csv").read_bytes() == (first / "atoms.csv").read_bytes()
    serial, mpi = _contacts_csv(first / "contacts.csv"), _contacts_csv(tmp_path / "contacts.csv")
    assert set(serial) == set(mpi)
    worst = max(abs(mpi[k] - v) / v for k, v in serial.items())
    assert worst <= 1e-8, worst
    print(f"2 ranks: {len(serial)} contacts, largest relative alpha_max difference {worst:.3g}")


def _dynamics_tail() -> str:
    """The dynamics and output part of packing.in (fixes, computes, thermo, dumps): what a
    restart file does not hold."""
    text = Path(input_path("packing.in")).read_text()
    start = text.index("# ---- dynamics and output ----")
    return text[start:text.index('if "${run} == yes"')]


def _var_args(variables: dict[str, str]) -> list[str]:
    args = ["-screen", "none", "-nocite"]
    for k, v in variables.items():
        args += ["-var", k, v]
    return args


def test_restart_mid_wave_continues_exactly(first: Path, tmp_path: Path) -> None:
    """A striker run on the stored packing: straight (A), or half, write_restart, and a fresh
    LAMMPS that reads it (newton off again: a restart does not hold it) and re-issues what a
    restart does not hold (neighbour settings, fixes, computes, dumps: packing.in's dynamics
    part). Positions and contact records are stored as binary doubles, so B repeats A's
    arithmetic: every dumped contact value at every step after the restart is equal (1e-12
    relative leaves room only for a last-bit difference of a global sum, as in
    tests/test_restart.py)."""
    scene = SCENE.with_(packing=str(first / "packing.data"), load="striker", v=1.0, P=None,
                        T=None, t_end=40e-6)
    half = scene.steps // 2
    assert half % scene.sample_every == 0
    runs = {}
    for tag in ("A", "B1"):
        out = tmp_path / tag
        out.mkdir()
        v = {**scene.variables(str(out)), "run": "no"}
        lmp = new_lammps(["-log", str(out / "log.lammps"), *_var_args(v)])
        try:
            lmp.file(input_path("packing.in"))
            if tag == "A":
                lmp.command(f"run {scene.steps}")
            else:
                lmp.command(f"run {half}")
                lmp.command(f"write_restart {tmp_path / 'half.restart'}")
        finally:
            lmp.close()
        runs[tag] = out
    out = tmp_path / "B2"
    out.mkdir()
    v = scene.variables(str(out))
    rmax = float(v["rmax"])
    lmp = new_lammps(["-log", str(out / "log.lammps"), *_var_args(v)])
    try:
        lmp.commands_string(
            f"newton off\nread_restart {tmp_path / 'half.restart'}\n"
            f"neighbor {0.1 * rmax!r} bin\nneigh_modify every 1 delay 0 check yes\n"
            f"variable sid equal {scene.grains + 1}\n"
            "variable work equal 0.5*mass[${sid}]*${v}^2\n"
            + _dynamics_tail() + f"run {scene.steps - half}\n")
    finally:
        lmp.close()
    a = read_contacts(runs["A"] / "contacts.dump")
    b = read_contacts(out / "contacts.dump")
    assert sorted(b) == [k for k in sorted(a) if k >= half]
    at_half = a[half]
    assert sum(1 for row in at_half.values() if row[3] > 0.0) >= 2, "nothing yielded by then"
    dissipated_half = sum(row[3] for row in at_half.values())
    assert sum(row[3] for row in a[scene.steps].values()) > dissipated_half * (1 + 1e-6)
    print(f"restart at step {half}: {sum(1 for r in at_half.values() if r[3] > 0.0)} yielded "
          f"contacts, dissipation {dissipated_half:.3g} J then, "
          f"{sum(row[3] for row in a[scene.steps].values()):.3g} J at the end")
    for step in b:
        assert set(a[step]) == set(b[step]), f"contacts differ at step {step}"
        for key, row in a[step].items():
            for col in range(5):
                x, y = row[col], b[step][key][col]
                assert math.isclose(x, y, rel_tol=1e-12, abs_tol=0.0), (step, key, col, x, y)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"polydispersity": -0.1}, "polydispersity must be in"),
        ({"polydispersity": 1.0}, "polydispersity must be in"),
        ({"seed": 0}, "seed must be an integer >= 1"),
        ({"seed": 1.5}, "seed must be an integer >= 1"),
        ({"across": 1, "rows": 1}, "needs across \\* rows >= 2"),
        ({"across": 2, "periodic_across": True}, "must exceed two of the largest diameters"),
        ({"packing": "/nonexistent/packing.data"}, "no packing file"),
    ],
)
def test_bad_random_scene(changes: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SCENE.with_(**changes)


def test_foreign_packing_files(tmp_path: Path, first: Path) -> None:
    """A text file, a data file of point atoms, and a packing with another number of grains
    are refused before any LAMMPS work."""
    text = tmp_path / "notes.txt"
    text.write_text("not a data file\n")
    with pytest.raises(ValueError, match="is not a LAMMPS data file"):
        SCENE.with_(packing=str(text))
    atomic = tmp_path / "atomic.data"
    atomic.write_text("LAMMPS data\n\n1 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n"
                      "-0.5 0.5 zlo zhi\n\nAtoms # atomic\n\n1 1 0.5 0.5 0.0\n")
    with pytest.raises(ValueError, match="does not hold spheres"):
        SCENE.with_(packing=str(atomic))
    with pytest.raises(ValueError, match="holds 96 grains, but across \\* rows"):
        SCENE.with_(rows=11, packing=str(first / "packing.data"))
    with pytest.raises(ValueError, match="holds a random packing, not lattice 'hex'"):
        SCENE.with_(lattice="hex", polydispersity=0.0, packing=str(first / "packing.data"))


def test_stored_random_layout(first: Path) -> None:
    """A stored disordered packing says what it is: lattice random, ``across`` its width in
    mean diameters, ``rows`` the grains over that; one count given, the other follows. The
    time-step rule meets the smallest beads it holds even when polydispersity is not given."""
    data = str(first / "packing.data")
    stored = PackingScene(packing=data)
    assert (stored.lattice, stored.across, stored.rows) == ("random", SCENE.across, SCENE.rows)
    assert PackingScene(packing=data, rows=SCENE.across).across == SCENE.rows
    smallest = float(read_packing(data).radius.min())
    assert smallest < SCENE.radius
    assert stored.impact_load().pairs.min() == smallest
    # given, polydispersity bounds the file's radii from below: its bound is kept
    assert SCENE.with_(packing=data).impact_load().pairs.min() == pytest.approx(
        SCENE.radius * (1.0 - SCENE.polydispersity), rel=1e-15)


def test_periodic_packing_row_and_striker(tmp_path: Path) -> None:
    """Periodic across: the packing spans the box width (beads touch across the seam), and the
    row and striker loads run on it (row 0: the beads near the bottom, as packing.in selects
    them; the striker touches without overlapping)."""
    scene = SCENE.with_(periodic_across=True, load="row", t_end=10e-6, seed=11)
    result = run_packing(scene, tmp_path / "row")
    assert result is not None and result.energy_closure() < 1e-5
    p = read_packing(tmp_path / "row" / "packing.data")
    xlo, xhi = p.box[:2]
    assert xhi - xlo == pytest.approx(scene.across * 2 * scene.radius, rel=1e-12)
    pairs, _ = contact_overlaps(p.x, p.y, p.radius + 1e-9, xhi - xlo)
    plain, _ = contact_overlaps(p.x, p.y, p.radius + 1e-9, None)
    assert len(pairs) > len(plain)             # contacts across the periodic seam
    assert 3 <= p.row0().sum() <= scene.across + 2
    striker = scene.with_(packing=str(tmp_path / "row" / "packing.data"), load="striker",
                          v=1.0, P=None, T=None)
    y = float(striker.variables("x")["ystrike"])
    gaps = np.hypot(p.x - p.xload, p.y - y) - (p.radius + p.rmax)
    assert 0.0 < gaps.min() < 1e-9 * scene.radius
    result = run_packing(striker, tmp_path / "striker")
    assert result is not None and result.energy_closure() < 1e-5


def test_failed_preparation_says_why(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A stage that fails (here: two strain steps cannot jam a loose gas) raises with the
    input's message, and leaves no data file behind to be mistaken for a packing."""
    import granwave.packing.prepare as prep  # noqa: PLC0415

    monkeypatch.setattr(prep, "MAX_SQUEEZES", 2)
    with pytest.raises(RuntimeError, match="not jammed after 2 strain steps"):
        prepare(SCENE, tmp_path / "never.data")
    assert not (tmp_path / "never.data").exists()
