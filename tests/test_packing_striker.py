"""Strikers of their own radius and material for packings (issue 13, item 3):
``granwave packing --load striker --striker-radius M --striker-material NAME``, against the
Hertz closed forms of a striker on one bead and on a symmetric pair, conservation and LAMMPS'
own final state."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.cli import main
from granwave.core.material import material, reduced
from granwave.packing import PackingScene, run_packing
from tests.conftest import INPUTS, no_mixing_warning, run_lmp

STEEL = "chrome_steel_52100"
BRASS = material("brass")
R = 4.7625e-3
V = 0.1


def striker_run(out: Path, **fields: Any) -> dict[str, Any]:
    """A packing hit by a Hertz chrome-steel striker at V (run_packing: the figures of
    granwave packing need more beads); its summary.json."""
    scene = PackingScene(model="hertz", load="striker", v=V, striker_material=material(STEEL),
                         t_end=150e-6, sample_every=10, **fields)
    with no_mixing_warning():
        run_packing(scene, out)
    return json.loads((out / "summary.json").read_text())


def final_state(lammps_factory: Callable[..., Any], scene: PackingScene,
                out: Path) -> dict[str, np.ndarray]:
    """The same scene run again in-process: id, rmass, vx and vy of every atom at the end."""
    out.mkdir()
    lmp = lammps_factory(**scene.variables(str(out)))
    lmp.file(str(INPUTS / "packing.in"))
    ids = lmp.numpy.extract_atom("id").astype(int)
    order = np.argsort(ids)
    v = lmp.numpy.extract_atom("v")
    return {"id": ids[order], "m": np.array(lmp.numpy.extract_atom("rmass"))[order],
            "vx": np.array(v[:, 0])[order], "vy": np.array(v[:, 1])[order]}


def estar_steel_brass() -> float:
    """E* of chrome steel on brass (gran/ep's mixing: 1/E* = sum (1 - nu^2) / E)."""
    s = material(STEEL)
    return 1.0 / ((1 - BRASS.nu**2) / BRASS.E + (1 - s.nu**2) / s.E)


def alpha_max(out: Path, striker: int) -> list[float]:
    """contacts.csv's largest overlaps of the striker's contacts."""
    rows = list(csv.DictReader(open(out / "contacts.csv")))
    return [float(c["alpha_max"]) for c in rows if striker in (int(c["id1"]), int(c["id2"]))]


@pytest.mark.parametrize("radius", [3e-3, 8e-3])
def test_striker_on_one_bead(tmp_path: Path, lammps_factory: Callable[..., Any],
                             radius: float) -> None:
    """A steel striker head-on on one brass bead (square lattice, 1 x 1): the isolated
    two-sphere Hertz collision. The largest overlap is (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
    with m*, R* of the pair and E* mixed from both materials; the striker leaves at
    (m_s - m) / (m_s + m) v; the 8 mm striker's centre lies below the lattice's box (which
    the input extends for it).

    The overlap is sampled every 10 steps (50 ns) of a ~40-60 us contact: the sampled peak
    lies below the true one by up to (pi 25 ns / t_c)^2 / 2 ~ 2e-6; Verlet's error is
    ~(dt/t_c)^2 ~ 1e-8: 1e-5 leaves room for both (measured -5.9e-7, -4.1e-7). The rebound:
    an elastic exchange that Verlet integrates to ~(dt/t_c)^2, tolerance 1e-8 of v (measured
    8.6e-11, 3.4e-12)."""
    out = tmp_path / "run"
    summary = striker_run(out, lattice="square", across=1, rows=1, striker_radius=radius)
    steel = material(STEEL)
    ms, m = float(steel.bead_mass(radius)), float(BRASS.bead_mass(R))
    mstar, rstar = float(reduced(ms, m)), float(reduced(radius, R))
    closed = (15 * mstar * V**2 / (16 * estar_steel_brass() * math.sqrt(rstar))) ** 0.4
    (peak,) = alpha_max(out, 2)
    assert peak == pytest.approx(closed, rel=1e-5)
    rebound = summary["striker_rebound_velocity_m_s"]
    assert rebound == pytest.approx((ms - m) / (ms + m) * V, abs=1e-8 * V)
    state = final_state(lammps_factory, PackingScene.from_dict(summary["scene"]),
                        tmp_path / "again")
    assert list(state["id"]) == [1, 2]
    assert state["m"][1] == pytest.approx(ms, rel=1e-14)
    assert rebound == state["vy"][1]


@pytest.fixture(scope="module")
def steel_on_pair(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Path]:
    """A 3 mm steel striker at V on a hexagonal row of two brass beads, 150 us."""
    out = tmp_path_factory.mktemp("pair")
    summary = striker_run(out, lattice="hex", across=2, rows=1, striker_radius=3e-3)
    return summary, out


def test_striker_on_a_pair(steel_on_pair: tuple[dict[str, Any], Path],
                           lammps_factory: Callable[..., Any], tmp_path: Path) -> None:
    """The striker meets both beads at theta = asin(R / (R + R_s)) from its path; with the
    angles fixed, each contact is a 1-D Hertz collision of approach speed v cos(theta) and
    effective mass 1 / (2 cos^2(theta) / m_s + 1 / m), the striker leaving at
    v (m_s - 2 m cos^2) / (m_s + 2 m cos^2). The contact lines turn by (bead travel) / (R +
    R_s), ~3e-5 rad up to the peak overlap (0.25 um of 7.8 mm) and ~6e-5 rad over the
    contact, which the closed forms neglect; cos(theta) moves by tan(theta) times that: 1e-4
    (overlap; measured -8.4e-6) and 2e-4 of v (rebound; measured 3.8e-5). Momentum along y
    (LAMMPS' final state) is the striker's initial one to 1e-9 (pair forces cancel to
    round-off), along x zero; the energy closes to 1e-5 of the
    striker's initial kinetic energy; summary.json's rebound velocity is LAMMPS' final vy of
    the striker (the same input run again repeats the same arithmetic; %.17g round-trips)."""
    summary, out = steel_on_pair
    steel = material(STEEL)
    rs = 3e-3
    ms, m = float(steel.bead_mass(rs)), float(BRASS.bead_mass(R))
    cos = math.sqrt(1 - (R / (R + rs)) ** 2)
    meff = 1 / (2 * cos**2 / ms + 1 / m)
    closed = (15 * meff * (V * cos) ** 2
              / (16 * estar_steel_brass() * math.sqrt(float(reduced(rs, R))))) ** 0.4
    peaks = alpha_max(out, 3)
    assert len(peaks) == 2
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-9)        # mirror-symmetric
    assert peaks[0] == pytest.approx(closed, rel=1e-4)
    rebound = summary["striker_rebound_velocity_m_s"]
    assert rebound < 0
    assert rebound == pytest.approx(V * (ms - 2 * m * cos**2) / (ms + 2 * m * cos**2),
                                    abs=2e-4 * V)
    assert summary["work"] == pytest.approx(0.5 * ms * V**2, rel=1e-9)   # thermo's 10 digits
    assert summary["energy_closure"] <= 1e-5
    scene = PackingScene.from_dict(summary["scene"])
    assert scene.striker_material == steel and scene.striker_radius == rs
    state = final_state(lammps_factory, scene, tmp_path / "again")
    assert list(state["id"]) == [1, 2, 3]
    assert rebound == state["vy"][2]
    py = float(np.sum(state["m"] * state["vy"]))
    assert py == pytest.approx(ms * V, rel=1e-9)
    assert abs(float(np.sum(state["m"] * state["vx"]))) <= 1e-9 * ms * V


def test_default_striker_unchanged(tmp_path: Path) -> None:
    """A striker given the beads' radius and material explicitly (packing.in's Rs, rho_s...
    path, the rule's general striker share) runs exactly the default striker: the same step
    for --target-error and the same files byte for byte. (The default itself writes what main
    wrote before these options, cmp'd when they were added.) A default scene stores and passes
    no striker field."""
    common = {"lattice": "hex", "across": 4, "rows": 3, "load": "striker", "v": 1.0,
              "t_end": 20e-6, "target_error": 1e-3}
    default = PackingScene(**common)
    explicit = PackingScene(**common, striker_radius=R, striker_material=BRASS)
    assert explicit.dt == default.dt
    assert explicit.load_share() == default.load_share()
    assert not {"striker_radius", "striker_material"} & set(default.to_dict())
    assert not {"Rs", "rho_s", "E_s"} & set(default.variables("out"))
    for scene, name in ((default, "default"), (explicit, "explicit")):
        run_packing(scene, tmp_path / name, dump=True)
    for f in ("packing.data", "atoms.csv", "contacts.csv", "lammps/contacts.dump",
              "lammps/load0.dump"):
        assert (tmp_path / "default" / f).read_bytes() == (tmp_path / "explicit" / f).read_bytes()
    a, b = (json.loads((tmp_path / n / "summary.json").read_text())
            for n in ("default", "explicit"))
    for s in (a, b):
        del s["wall_time"], s["scene"]
    assert a == b


def test_cli_striker(tmp_path: Path) -> None:
    """granwave packing --striker-radius --striker-material: the scene summary.json stores
    holds them, and its rebound velocity is the thermo's last v_vstriker."""
    out = tmp_path / "out"
    with pytest.warns(Warning, match="mixes different materials"):
        status = main(["packing", "--lattice", "hex", "--across", "5", "--rows", "3",
                       "--load", "striker", "--v", "1", "--striker-radius", "3e-3",
                       "--striker-material", STEEL, "--t-end", "20e-6", "--out", str(out)])
    assert status == 0
    summary = json.loads((out / "summary.json").read_text())
    scene = PackingScene.from_dict(summary["scene"])
    assert scene.striker_radius == 3e-3 and scene.striker_material == material(STEEL)
    log = (out / "lammps" / "log.lammps").read_text().splitlines()
    head = next(k for k, line in enumerate(log) if line.split()[:1] == ["Step"]
                and "v_vstriker" in line)
    column = log[head].split().index("v_vstriker")
    last = [line.split() for line in log[head + 1:] if line.split()[:1] != ["Loop"]]
    last = [w for w in last if w and w[0].isdigit()][-1]
    assert summary["striker_rebound_velocity_m_s"] == float(last[column])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--load", "striker", "--v", "1", "--striker-material", "unobtainium"],
         "unknown material 'unobtainium': expected one of brass"),
        (["--load", "striker", "--v", "1", "--striker-radius", "-0.001"],
         "expected a finite number > 0, got -0.001"),
        (["--load", "striker", "--v", "1", "--striker-radius", "0"],
         "expected a finite number > 0, got 0"),
        (["--load", "bead", "--striker-radius", "0.003"],
         "--striker-radius given with --load bead"),
        (["--load", "row", "--striker-material", STEEL],
         "--striker-material given with --load row"),
        (["--load", "striker", "--striker-radius", "0.003"], "a striker needs a speed v > 0"),
        (["--load", "striker", "--v", "1", "--periodic-across", "--striker-radius", "0.02"],
         "striker_radius 0.02 m reaches across the periodic packing"),
    ],
)
def test_bad_striker_input(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                           args: list[str], message: str) -> None:
    """Refused by name, with exit status 2, before any work (no output directory)."""
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["packing", "--lattice", "hex", "--across", "5", "--rows", "3", "--t-end", "1e-5",
              "--out", str(out), *args])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"load": "striker", "v": 1.0, "striker_radius": -1e-3}, "striker_radius must be > 0"),
        ({"load": "striker", "v": 1.0, "striker_material": "steel"},
         "striker_material must be a Material"),
        ({"load": "bead", "striker_radius": 1e-3}, "a bead load takes no striker"),
    ],
)
def test_bad_striker_scene(changes: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PackingScene(lattice="hex", across=3, rows=3, **changes)


def test_lmp_refuses_bad_striker_radius(tmp_path: Path) -> None:
    """``lmp -in inputs/packing.in -var load striker -var Rs -1`` stops before building."""
    proc = run_lmp(INPUTS / "packing.in", {"load": "striker", "Rs": -1e-3}, cwd=tmp_path)
    assert proc.returncode != 0
    assert "load striker needs its radius Rs > 0 (m), got Rs = -0.001" in proc.stdout


def test_rule_takes_the_striker() -> None:
    """--target-error's rule: row 0 is the striker against the bead it hits; its energy share
    carries the striker's mass (a denser striker of the beads' radius, head-on: m*/m*_rule)."""
    steel = material(STEEL)
    scene = PackingScene(lattice="hex", across=3, rows=3, load="striker", v=1.0,
                         striker_radius=3e-3, striker_material=steel, target_error=1e-3)
    assert tuple(scene.impact_load().pairs[0]) == (3e-3, R)
    dense = PackingScene(lattice="square", across=1, rows=2, load="striker", v=1.0,
                         striker_material=dataclasses.replace(steel, rho=2 * BRASS.rho))
    # reduced masses in units of m: actual 2/3, the rule's (the beads' density) 1/2
    assert dense.load_share() == pytest.approx((2 / 3) / (1 / 2), rel=1e-12)


@pytest.mark.parametrize("striker", [[], ["--striker-radius", "3e-3",
                                            "--striker-material", STEEL]])
def test_striker_packing_killed_and_resumed(tmp_path: Path, striker: list[str]) -> None:
    """A striker at 1 m/s on a 9 x 9 pag hex packing (the default one, and a 3 mm steel one:
    its own atom type, mixed contacts), killed after a checkpoint and resumed: the
    uninterrupted run's summary (the rebound velocity included) and contacts.csv, atoms.csv
    and packing.data byte for byte."""
    from tests.test_resume import check_resumed  # noqa: PLC0415

    args = ["packing", "--lattice", "hex", "--across", "9", "--rows", "9", "--load", "striker",
            "--v", "1", *striker, "--t-end", "100e-6"]
    plain, killed = check_resumed(args, tmp_path, "10e-6")
    assert "striker_rebound_velocity_m_s" in json.loads((plain / "summary.json").read_text())
    for name in ("contacts.csv", "atoms.csv", "packing.data"):
        assert (killed / name).read_bytes() == (plain / name).read_bytes()


def test_stored_packing_of_two_types(tmp_path: Path) -> None:
    """The packing.data of an unlike striker's run declares the striker's type too (2); read
    back with the same 8 mm steel striker, that striker is type 3 (data_types + 1) with its own
    coefficients, and the run repeats the lattice run: the striker starts within ~1e-12 m of
    where packing.in's lattice formula put it (stored.striker_y, another rounding), so the
    rebound velocity and every contact's alpha_max agree to 1e-6 (measured 5e-8, 2e-10)."""
    fields = {"lattice": "hex", "across": 4, "rows": 3, "striker_radius": 8e-3}
    first = striker_run(tmp_path / "lattice", **fields)
    data = tmp_path / "lattice" / "packing.data"
    assert "2 atom types" in data.read_text()
    again = striker_run(tmp_path / "data", packing=str(data), striker_radius=8e-3)
    scene = PackingScene.from_dict(again["scene"])
    assert scene.variables("x")["data_types"] == "2"
    log = (tmp_path / "data" / "lammps" / "log.lammps").read_text()
    assert "\npair_coeff 3 3 hertz " in log and "\ncreate_atoms   3 single" in log
    assert again["striker_rebound_velocity_m_s"] == pytest.approx(
        first["striker_rebound_velocity_m_s"], rel=1e-6)
    a, b = (sorted((int(c["id1"]), int(c["id2"]), float(c["alpha_max"]))
                   for c in csv.DictReader(open(tmp_path / d / "contacts.csv")))
            for d in ("lattice", "data"))
    assert [x[:2] for x in a] == [x[:2] for x in b]
    for x, y in zip(a, b, strict=True):
        assert y[2] == pytest.approx(x[2], rel=1e-6)
