"""Strikers for chains (issue 13, item 3): ``granwave chain --load striker`` and
``inputs/chain.in -var load striker``, against the two-sphere Hertz closed forms, conservation
and LAMMPS' own final state."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.chain.scene import ChainScene
from granwave.cli import main
from granwave.core.dumps import read_local
from granwave.core.law import effective_modulus
from granwave.core.material import material, reduced
from tests.conftest import BRASS, INPUTS, no_mixing_warning, run_lmp

STEEL = "chrome_steel_52100"
# an isolated two-sphere collision: every neighbour gap 1e-3 diameters (9.5 um), more than the
# ~3 um bead 1 moves during the ~60 us contact at 0.1 m/s, so bead 1 has left the striker
# before it reaches bead 2 (which the tests check stays at rest)
GAP_REL = 1e-3
V = 0.1


def chain_lmp(factory: Callable[..., Any], **variables: Any) -> Any:
    """``inputs/chain.in`` (a Hertz chain of brass beads hit by a striker) run in-process."""
    settings = {"model": "hertz", "load": "striker", "v": V, "thermo_every": 1000,
                **variables}
    lmp = factory(**settings)
    lmp.file(str(INPUTS / "chain.in"))
    return lmp


def velocities(lmp: Any) -> dict[int, float]:
    """vx of every atom, by atom ID."""
    ids = lmp.numpy.extract_atom("id")
    vx = lmp.numpy.extract_atom("v")[:, 0]
    return {int(i): float(v) for i, v in zip(ids, vx, strict=True)}


def masses(lmp: Any) -> dict[int, float]:
    ids = lmp.numpy.extract_atom("id")
    rmass = lmp.numpy.extract_atom("rmass")
    return {int(i): float(m) for i, m in zip(ids, rmass, strict=True)}


def test_equal_spheres_exchange_velocities(lammps_factory: Callable[..., Any]) -> None:
    """A striker of the beads' radius and material stops; bead 1 leaves at v.

    Hertz is elastic and the two masses equal, so the exchange is exact; velocity Verlet
    integrates the ~60 us contact at dt = 5 ns, with a relative error ~ (dt/t_c)^2 ~ 1e-8 (the
    tolerance; measured 2.4e-11 of v for both)."""
    lmp = chain_lmp(lammps_factory, N=2, gap_rel=GAP_REL, t_end=200e-6)
    v = velocities(lmp)
    assert sorted(v) == [1, 2, 3]                   # beads 1..N, the striker N+1
    assert v[3] == pytest.approx(0.0, abs=1e-8 * V)
    assert v[1] == pytest.approx(V, rel=1e-8)
    assert v[2] == 0.0                              # bead 2 never touched: an isolated pair


@pytest.mark.parametrize(("striker", "radius"), [(None, None), (STEEL, 3e-3)])
def test_largest_overlap_hertz(lammps_factory: Callable[..., Any], tmp_path: Path,
                               striker: str | None, radius: float | None) -> None:
    """The striker-bead 1 overlap peaks at (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), with m*, R*
    of the pair and E* mixed from both materials (steel on brass: unlike types 1 2).

    Sampled every 10 steps (50 ns) of a ~60 us contact (t_c), the sampled peak can lie 25 ns
    off the true one, below it by up to (pi 25 ns / t_c)^2 / 2 ~ 9e-7 (measured -9.0e-7 and
    -5.9e-7); Verlet's error is ~(dt/t_c)^2 ~ 1e-8: 1e-5 leaves room for both."""
    beads = material("brass")
    s = beads if striker is None else material(striker)
    rs = BRASS["R"] if radius is None else radius
    extra: dict[str, Any] = {} if striker is None else {
        "Rs": rs, "rho_s": s.rho, "E_s": s.E, "nu_s": s.nu, "sigma_y_s": s.sigma_y}
    lmp = chain_lmp(lammps_factory, N=2, gap_rel=GAP_REL, t_end=200e-6, dump_every=10,
                    out=str(tmp_path), **extra)
    rm = masses(lmp)
    assert rm[3] == pytest.approx(4 / 3 * math.pi * rs**3 * s.rho, rel=1e-14)
    lmp.close()
    peak = 0.0
    for snap in read_local(tmp_path / "contacts.dump"):
        if snap.data.size:
            ids = np.sort(snap.data[:, 1:3], axis=1)
            rows = (ids[:, 0] == 1) & (ids[:, 1] == 3)
            assert not np.any((ids[:, 0] == 1) & (ids[:, 1] == 2) & (snap.data[:, 5] != 0))
            if rows.any():
                peak = max(peak, float(snap.data[rows, 3].max()))
    estar = (effective_modulus(beads.E, beads.nu) if striker is None else
             1.0 / ((1 - beads.nu**2) / beads.E + (1 - s.nu**2) / s.E))
    rstar = float(reduced(BRASS["R"], rs))
    mstar = float(reduced(beads.bead_mass(BRASS["R"]), s.bead_mass(rs)))
    closed = (15 * mstar * V**2 / (16 * estar * math.sqrt(rstar))) ** 0.4
    assert peak == pytest.approx(closed, rel=1e-5)


@pytest.fixture(scope="module")
def steel_on_brass(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Path]:
    """``granwave chain``: a 3 mm steel striker at 1 m/s on 8 Hertz brass beads, 60 us."""
    out = tmp_path_factory.mktemp("striker")
    with no_mixing_warning():
        status = main(["chain", "--model", "hertz", "--beads", "8", "--load", "striker",
                       "--v", "1", "--striker-material", STEEL, "--striker-radius", "3e-3",
                       "--t-end", "60e-6", "--sample-every", "20", "--out", str(out)])
    assert status == 0
    return json.loads((out / "summary.json").read_text()), out


def test_steel_striker_summary(steel_on_brass: tuple[dict[str, Any], Path],
                               lammps_factory: Callable[..., Any]) -> None:
    """A light steel striker bounces back: summary.json's striker_rebound_velocity_m_s is
    negative and is LAMMPS' final vx of atom N+1 (the same input and variables run again
    repeat the same arithmetic; %.17g round-trips a double); momentum is the striker's
    initial one to 1e-9 (velocity Verlet conserves it to round-off); the energy closes to
    1e-5 of the striker's initial kinetic energy at 5 ns."""
    summary, out = steel_on_brass
    scene = ChainScene.from_dict(summary["scene"])
    assert scene.striker and scene.striker_material == material(STEEL)
    assert summary["energy_closure_error_over_work"] <= 1e-5
    steel = material(STEEL)
    ke0 = 0.5 * float(steel.bead_mass(3e-3)) * 1.0**2
    assert summary["work_J"] == pytest.approx(ke0, rel=1e-9)    # thermo's 10 digits
    lmp = lammps_factory(**scene.variables(str(out)))
    lmp.file(str(INPUTS / "chain.in"))
    v, m = velocities(lmp), masses(lmp)
    n = scene.n_beads
    rebound = summary["striker_rebound_velocity_m_s"]
    assert rebound < 0
    assert rebound == v[n + 1]
    momentum = sum(m[i] * v[i] for i in v)
    assert momentum == pytest.approx(m[n + 1] * 1.0, rel=1e-9)
    atoms = (out / "atoms.csv").read_text().splitlines()
    assert atoms[-1].startswith(f"{n + 1},") and atoms[-1].endswith(",0.003")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--load", "striker"], "--load striker needs --v"),
        (["--load", "striker", "--v", "0"], "expected a finite number > 0, got 0"),
        (["--load", "striker", "--v", "-1"], "expected a finite number > 0, got -1"),
        (["--load", "striker", "--v", "1", "--striker-material", "unobtainium"],
         "unknown material 'unobtainium': expected one of brass"),
        (["--load", "striker", "--v", "1", "--striker-radius", "-0.001"],
         "expected a finite number > 0, got -0.001"),
        (["--load", "striker", "--v", "1", "--P", "5e3"], "--P given with --load striker"),
        (["--v", "1"], "--v given with --load pulse"),
    ],
)
def test_bad_striker_input(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                           args: list[str], message: str) -> None:
    """Refused by name, with exit status 2, before any work (no output directory)."""
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["chain", "--beads", "4", "--out", str(out), *args])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"load": "hammer"}, "unknown load 'hammer'"),
        ({"load": "striker"}, "a striker needs a speed v > 0"),
        ({"load": "striker", "v": 0.0}, "a striker needs a speed v > 0"),
        ({"load": "striker", "v": 1.0, "striker_radius": -1e-3}, "striker_radius must be > 0"),
        ({"v": 1.0}, "a pulse load takes no striker, got v = 1.0"),
    ],
)
def test_bad_striker_scene(changes: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ChainScene(n_beads=4, **changes)


def test_lmp_refuses_striker_without_speed(tmp_path: Path) -> None:
    """``lmp -in inputs/chain.in -var load striker`` without v stops before building."""
    proc = run_lmp(INPUTS / "chain.in", {"load": "striker", "N": 4}, cwd=tmp_path)
    assert proc.returncode != 0
    assert "load striker needs its speed v > 0 (m/s), got v = 0" in proc.stdout


def test_striker_scene_round_trip_and_target_error() -> None:
    """A striker scene's plain data round-trips; a pulse scene's holds no striker field (as
    before strikers); --target-error takes the rule's striker form."""
    scene = ChainScene(n_beads=10, model="hertz", load="striker", v=1.0,
                       striker_material=material(STEEL), striker_radius=3e-3,
                       target_error=1e-3)
    assert scene.P is None
    assert ChainScene.from_dict(scene.to_dict()) == scene
    load = scene.impact_load()
    assert load.speed == 1.0 and tuple(load.pairs[0]) == (3e-3, scene.radius)
    assert not {"load", "v", "striker_radius", "striker_material"} & set(ChainScene().to_dict())


def test_striker_chain_killed_and_resumed(tmp_path: Path) -> None:
    """A steel striker on a 30-bead pag chain (1 ms), killed after a checkpoint and resumed:
    the summary (the rebound velocity with it) and the tables are those of an uninterrupted
    run (the restart file holds the striker, atom N+1 of type 2, and its pair coefficients)."""
    from tests.test_resume import check_resumed  # noqa: PLC0415

    args = ["chain", "--beads", "30", "--t-end", "1e-3", "--load", "striker", "--v", "2",
            "--striker-material", STEEL, "--striker-radius", "3e-3"]
    plain, killed = check_resumed(args, tmp_path, "50e-6")
    for name in ("contacts.csv", "atoms.csv"):
        assert (killed / name).read_bytes() == (plain / name).read_bytes(), name
    assert "striker_rebound_velocity_m_s" in json.loads((killed / "summary.json").read_text())
