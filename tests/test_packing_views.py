"""Packing analysis and figures (issue 8): the contact map, front speeds, per-atom fields read
with MDAnalysis, the figures, mirror symmetry of a hexagonal lattice hit on one bead (docs/
packing.md, "Symmetry and anisotropy"), and that packing.in models only what a scene needs.

Real runs go through ``granwave.packing.run_packing``; synthetic inputs have exact answers.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from granwave.core.plugin import input_path
from granwave.core.runtime import new_lammps, run_input
from granwave.packing import PackingResult, PackingScene, run_packing
from granwave.packing.analysis import (
    Impact,
    by_direction,
    contact_map,
    energy_balance,
    front_speed,
    front_speeds,
    impact_of,
    summary,
)
from granwave.packing.atoms import AtomFields, Snapshots, evenly, open_atoms
from granwave.packing.results import Loaded

R = 4.7625e-3
D = 2 * R
# the mirror-symmetric run: free sides, odd across, the middle bead of row 0 pushed along +y
SYMMETRIC = PackingScene(lattice="hex", across=15, rows=15, load="bead", t_end=80e-6,
                         atoms_every=400, thermo_every=400)


def quiet_run(scene: PackingScene, out: Path) -> PackingResult:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # LAMMPS' comm-cutoff note at setup
        result = run_packing(scene, out)
    assert result is not None
    return result


@pytest.fixture(scope="module")
def hex_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[PackingResult, Path]:
    out = tmp_path_factory.mktemp("hex")
    return quiet_run(SYMMETRIC, out), out


@pytest.fixture(scope="module")
def tilted_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[PackingResult, Path]:
    """The same with the load tilted by 1e-5 degrees: a real (small) asymmetry."""
    out = tmp_path_factory.mktemp("tilted")
    return quiet_run(SYMMETRIC.with_(direction=90.0 - 1e-5), out), out


# ---- synthetic: exact answers ----

def test_impact_of_is_what_lammps_loaded() -> None:
    """The impact is the recorded load: the loaded bead's centre, the striker's x on row 0's
    mean y, or row 0's centre line (distance along +y only), wherever the middle of the
    packing is; a bead or striker load that LAMMPS did not record as one atom is an error."""
    ids = np.arange(1, 6)                          # 1-4: row 0; 5: a striker below, off-centre
    x, y = np.array([0, 1, 2, 3, 7.5]) * D, np.array([0, 0, 0, 0, -2 * D])

    def recorded(*flagged: int) -> Loaded:
        return Loaded.from_columns(ids, x, y, np.isin(ids, flagged), ids <= 4)

    imp = impact_of("bead", recorded(3))
    assert (imp.bead, imp.x, imp.y, imp.line) == (3, 2 * D, 0.0, False)
    hit = impact_of("striker", recorded(5))
    assert (hit.bead, hit.x, hit.y, hit.line) == (0, 7.5 * D, 0.0, False)
    line = impact_of("row", recorded(1, 2, 3, 4))
    assert line.line and line.distance_angle(np.array([0.0]), np.array([3 * D]))[0][0] == 3 * D
    with pytest.raises(ValueError, match=r"a bead load acts on one atom, but LAMMPS loaded 2"):
        impact_of("bead", recorded(2, 3))


def test_front_speed_recovers_a_line_despite_late_contacts() -> None:
    """Distances r = r0 + v t exactly, plus 20 % of contacts reached late by a trailing wave:
    the Theil-Sen fit gives v to round-off (1e-9 relative: the fit takes medians of exact
    pairwise slopes, so only float error remains)."""
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(10e-6, 100e-6, 50))
    r = 0.01 + 700.0 * t
    late = rng.choice(t.size, 10, replace=False)
    t_late = t.copy()
    t_late[late] += 40e-6
    n = t.size
    cmap_fields = dict(distance=r, arrival=t_late)
    sub = _fake_map(n, **cmap_fields)
    fit = front_speed(sub, 90.0, band=0.05)
    assert fit.speed == pytest.approx(700.0, rel=1e-9)
    assert fit.contacts == n
    # a least-squares line would be pulled well off (the check above can fail)
    assert abs(np.polyfit(t_late, r, 1)[0] / 700.0 - 1) > 0.05


def _fake_map(n: int, **values: np.ndarray):  # noqa: ANN202 (a ContactMap)
    from granwave.packing.analysis import ContactMap  # noqa: PLC0415

    zeros = np.zeros(n)
    base = {name: zeros for name in ("x", "y", "x1", "y1", "x2", "y2", "distance", "angle",
                                     "peak", "arrival", "dissipated", "alpha_max")}
    base.update(values)
    return ContactMap(id1=np.arange(n), id2=np.arange(n) + 1, reached=np.ones(n, bool),
                      impact=Impact(0.0, 0.0), diameter=D, **base)


def test_angle_bins_wrap_and_overlap() -> None:
    angle = np.array([-179.0, 179.0, 0.0, 14.0, 16.0, 90.0])
    sub = by_direction(_fake_map(6, angle=angle, distance=np.ones(6)), [180.0, 0.0], 15.0)
    assert sub[180.0].angle.tolist() == [-179.0, 179.0]
    assert sub[0.0].angle.tolist() == [0.0, 14.0]


def write_dump(path: Path, steps: list[int], x: np.ndarray, y: np.ndarray, vx: np.ndarray,
               vy: np.ndarray, r: np.ndarray, lo: float = -0.5) -> None:
    """A dump custom as packing.in writes it, with a box that does not start at zero."""
    with open(path, "w") as fh:
        for step in steps:
            fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{x.size}\n"
                     f"ITEM: BOX BOUNDS mm mm pp\n{lo} 1.0\n{lo} 1.0\n-0.01 0.01\n"
                     "ITEM: ATOMS id x y z vx vy radius\n")
            for i in range(x.size):
                values = [float(v[i]) for v in (x, y, np.zeros(x.size), vx, vy, r)]
                fh.write(f"{i + 1} " + " ".join(repr(v) for v in values) + "\n")


def test_atom_fields_read_float64_in_file_coordinates(tmp_path: Path) -> None:
    """Kinetic energy and front from a hand-written dump: exact to 1e-14 relative (repr
    writes every digit; the sum of three terms is the only rounding). MDAnalysis' own
    positions are float32 and shifted to a zero box origin; the analysis does not use them."""
    x = np.array([0.0, 0.1234567891234, 0.0])
    y = np.array([0.0, 0.0, 0.3])
    vx, vy = np.array([0.0, 2.0, 0.0]), np.array([1e-9, 0.0, -3.0])
    r = np.array([R, R, 2 * R])
    path = tmp_path / "atoms.dump"
    write_dump(path, [0, 10], x, y, vx, vy, r)
    u = open_atoms(path, 5e-9)
    fields = AtomFields(u, 8500.0, 5e-9, Impact(0.0, 0.0), threshold=1e-3,
                        directions=[0.0, 90.0], half_width=10.0).run()
    mass = 4 / 3 * np.pi * r**3 * 8500.0
    ke = 0.5 * np.sum(mass * (vx**2 + vy**2))
    np.testing.assert_allclose(fields.results.kinetic, [ke, ke], rtol=1e-14)
    np.testing.assert_allclose(fields.results.time, [0.0, 50e-9], rtol=1e-14)
    np.testing.assert_array_equal(fields.results.front[0], [x[1], 0.3])
    assert fields.results.moving.tolist() == [2, 2]
    ts = u.trajectory[0]
    assert ts.positions.dtype == np.float32
    assert ts.positions[1, 0] == pytest.approx(x[1] + 0.5, rel=1e-6)   # shifted by -xlo
    shots = Snapshots(u, 5e-9).run(frames=[1])
    np.testing.assert_allclose(shots.results.speed[0], np.hypot(vx, vy), rtol=1e-7)


def test_open_atoms_names_missing_columns(tmp_path: Path) -> None:
    path = tmp_path / "atoms.dump"
    path.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS mm mm pp\n"
                    "0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n")
    with pytest.warns(UserWarning, match="additional columns"), \
            pytest.raises(ValueError, match=r"no column\(s\) \['vx', 'vy', 'radius'\]"):
        open_atoms(path, 5e-9)


def test_evenly() -> None:
    assert evenly(10, 4) == [0, 3, 6, 9]
    assert evenly(2, 5) == [0, 1]
    assert evenly(0, 3) == []


# ---- a real run ----

def test_contact_map_places_the_loaded_beads_contacts(hex_run: tuple) -> None:
    """The loaded bead is the middle of row 0 (7 spacings along); its contacts with row 1 sit
    one radius from it at 60 and 120 degrees (to 1e-9 of a radius: lattice arithmetic and the
    1e-10 d gap)."""
    result, _ = hex_run
    cmap = contact_map(result)
    assert cmap.impact.x == pytest.approx(7 * D, rel=1e-9) and cmap.impact.y == 0.0
    first = np.isin(cmap.id1, cmap.impact.bead) | np.isin(cmap.id2, cmap.impact.bead)
    near = first & (cmap.y > 0)
    np.testing.assert_allclose(cmap.distance[near], R, rtol=1e-9)
    np.testing.assert_allclose(np.sort(cmap.angle[near]), [60.0, 120.0], atol=1e-7)
    assert cmap.peak[near].min() == cmap.peak.max()   # they carry the largest force
    assert len(cmap) == int(result.carried_force().sum())


def mirror_of(result: PackingResult) -> np.ndarray:
    """Row of each bead's mirror image about the load line (positions matched to 1e-6 d)."""
    a = result.atoms
    xc = impact_of(result.scene.load, result.loaded).x

    def key(x: np.ndarray, y: np.ndarray) -> list[tuple[int, ...]]:
        return [tuple(p) for p in np.round(np.column_stack([x, y]) / (1e-6 * D))
                .astype(np.int64)]

    where = {p: i for i, p in enumerate(key(a["x"], a["y"]))}
    return np.array([where[p] for p in key(2 * xc - a["x"], a["y"])])


def atom_asymmetry(result: PackingResult, dump: Path) -> tuple[float, float]:
    """Largest mirror mismatch of displacements and velocities over the dump, each relative to
    its largest value."""
    mirror, a = mirror_of(result), result.atoms
    u = open_atoms(dump, result.scene.dt)
    du = dv = umax = vmax = 0.0
    for ts in u.trajectory:
        ux, uy = ts.data["x"] - a["x"], ts.data["y"] - a["y"]
        vx, vy = ts.data["vx"], ts.data["vy"]
        du = max(du, np.abs(ux[mirror] + ux).max(), np.abs(uy[mirror] - uy).max())
        dv = max(dv, np.abs(vx[mirror] + vx).max(), np.abs(vy[mirror] - vy).max())
        umax = max(umax, np.abs(ux).max(), np.abs(uy).max())
        vmax = max(vmax, np.abs(vx).max(), np.abs(vy).max())
    return du / umax, dv / vmax


def contact_asymmetry(result: PackingResult) -> dict[str, float]:
    """Largest mismatch of mirrored contacts' alpha_max, peak force and dissipation, each
    relative to its largest value."""
    mirror, ids = mirror_of(result), result.atoms["id"].astype(int)
    row = {i: n for n, i in enumerate(ids)}
    index = {(int(p), int(q)): n for n, (p, q) in enumerate(result.contacts.pairs)}
    c = result.contacts
    out = {}
    for name, values in (("alpha_max", result.alpha_max), ("peak", c.peak),
                         ("dissipated", c.dissipated)):
        worst = 0.0
        for (p, q), n in index.items():
            mp, mq = ids[mirror[row[p]]], ids[mirror[row[q]]]
            m = index[(min(mp, mq), max(mp, mq))]     # the mirrored contact exists
            if not (np.isnan(values[n]) and np.isnan(values[m])):
                worst = max(worst, abs(values[n] - values[m]))
        out[name] = worst / np.nanmax(np.abs(values))
    return out


# Tolerance of the symmetry: 1e-9 of the largest value. The dumps carry 12 significant digits
# (%.12g): 5e-12 of a value, and a displacement is a difference of two coordinates ~250 times
# larger than it (0.14 m against 5.7e-4 m), so 12 digits of the coordinates give ~1e-9 of the
# largest displacement, the measured 9e-10; velocities and per-contact values differ by
# 6e-11 and 6e-12 (round-off of force sums taken in another order on either side). A load
# tilted by 1e-5 degrees gives ~4e-7 (test_mirror_check_can_fail).
SYMMETRY_TOL = 1e-9
DISPLACEMENT_TOL = 3e-9   # the 12 digits of the coordinates, see above


def test_hex_lattice_hit_on_one_bead_stays_mirror_symmetric(hex_run: tuple) -> None:
    result, out = hex_run
    du, dv = atom_asymmetry(result, out / "lammps" / "atoms.dump")
    assert du < DISPLACEMENT_TOL and dv < SYMMETRY_TOL, (du, dv)
    for name, err in contact_asymmetry(result).items():
        assert err < SYMMETRY_TOL, (name, err)


def test_mirror_check_can_fail(tilted_run: tuple) -> None:
    """A sideways push of 3.5e-6 N (1e-5 degrees of 20 kN) breaks the symmetry far above the
    tolerance: the check sees asymmetries of that size."""
    result, out = tilted_run
    du, dv = atom_asymmetry(result, out / "lammps" / "atoms.dump")
    assert dv > 100 * SYMMETRY_TOL and du > 10 * DISPLACEMENT_TOL, (du, dv)
    assert contact_asymmetry(result)["peak"] > 100 * SYMMETRY_TOL


def test_front_speeds_are_mirror_symmetric_and_anisotropic(hex_run: tuple) -> None:
    """Front speeds by direction (docs/packing.md): mirrored bins agree (the run is symmetric
    to 1e-9, so 1e-6 leaves room for the Theil-Sen median to pick a neighbouring pair); every
    speed lies between 300 and 1500 m/s (measured 730-840 here); along the lattice line at 60
    degrees the front is faster than between lattice lines at 30 degrees (by 15 % here, 6-10 %
    on larger lattices), and the spread of speeds is 2-30 % (measured 15 %)."""
    result, _ = hex_run
    fronts = {f.direction: f.speed for f in front_speeds(contact_map(result),
                                                         result.scene.t_end)}
    for a in (0.0, 30.0, 60.0):
        assert fronts[a] == pytest.approx(fronts[180.0 - a], rel=1e-6)
    speeds = np.array([fronts[a] for a in (0.0, 30.0, 60.0, 90.0)])
    assert np.all((speeds > 300) & (speeds < 1500)), speeds
    assert fronts[60.0] > fronts[30.0]
    assert 1.02 < speeds.max() / speeds.min() < 1.3, speeds


def test_kinetic_energy_of_the_dump_is_the_thermo(hex_run: tuple) -> None:
    """Per-frame kinetic energy from atoms.dump (masses 4/3 pi r^3 rho) equals compute ke at
    the same steps to 1e-9 (thermo writes 10 digits: 5e-10; the dump 12)."""
    result, out = hex_run
    u = open_atoms(out / "lammps" / "atoms.dump", result.scene.dt)
    cmap = contact_map(result)
    fields = AtomFields(u, result.scene.material.rho, result.scene.dt, cmap.impact,
                        threshold=0.03).run()
    e = energy_balance(result)
    steps = np.round(e.time / result.scene.dt)
    at = np.round(fields.results.time / result.scene.dt)
    common, i, j = np.intersect1d(at, steps, return_indices=True)
    assert common.size >= 20
    np.testing.assert_allclose(fields.results.kinetic[i], e.kinetic[j], rtol=1e-9,
                               atol=1e-9 * e.kinetic.max())
    # the front moves outward along the load line
    front90 = fields.results.front[:, 3]
    ok = np.isfinite(front90)
    assert np.all(np.diff(front90[ok]) >= 0) and front90[ok][-1] > 5 * D


def test_atoms_dump_is_standard_dump_custom(hex_run: tuple) -> None:
    """What OVITO reads: a standard dump custom, columns named as LAMMPS names them, sorted by
    id, one frame every atoms_every steps."""
    result, out = hex_run
    lines = (out / "lammps" / "atoms.dump").read_text().splitlines()
    n = result.atoms["id"].size
    assert lines[0] == "ITEM: TIMESTEP" and lines[2] == "ITEM: NUMBER OF ATOMS"
    assert int(lines[3]) == n and lines[4].startswith("ITEM: BOX BOUNDS")
    assert lines[8] == "ITEM: ATOMS id x y z vx vy radius"
    assert [int(s.split()[0]) for s in lines[9:9 + n]] == list(range(1, n + 1))
    assert len(lines) == (n + 9) * (SYMMETRIC.steps // SYMMETRIC.atoms_every + 1)


def test_figures_are_written(hex_run: tuple, tmp_path: Path) -> None:
    from granwave.figures.packing import write_figures  # noqa: PLC0415

    result, out = hex_run
    with_atoms = write_figures(result, tmp_path / "a", out / "lammps" / "atoms.dump")
    names = {p.name for p in with_atoms}
    expected = {"contact_network.png", "dissipation_map.png", "peak_force.png", "front.png",
                "energy.png", "snapshots.png"}
    assert expected <= names
    pytest.importorskip("PIL")
    assert "wave.gif" in names
    for p in with_atoms:
        assert p.stat().st_size > 5000, p
    without = {p.name for p in write_figures(result, tmp_path / "b")}
    assert without == expected - {"snapshots.png"}


# ---- model only what a scene requires ----

def run_dir_files(scene: PackingScene, out: Path) -> set[str]:
    quiet_run(scene, out)
    return {p.name for p in (out / "lammps").iterdir()}


def test_no_per_atom_dump_unless_asked(tmp_path: Path, hex_run: tuple) -> None:
    """Without atoms_every the run writes its log, the packing, the per-contact samples (in
    binary; the text dump only with --dump), atoms0.dump (one snapshot of the packing before
    the load, for atoms.csv) and load0.dump (one snapshot of the loaded bead and row 0); with
    it, atoms.dump too (the fixture)."""
    scene = PackingScene(lattice="hex", across=5, rows=5, load="bead", t_end=5e-6)
    files = run_dir_files(scene, tmp_path)
    assert files == {"log.lammps", "packing.data", "contacts.r0.samples", "atoms0.dump",
                     "load0.dump"}
    for once in ("atoms0.dump", "load0.dump"):
        assert (tmp_path / "lammps" / once).read_text().count("ITEM: TIMESTEP") == 1
    assert (hex_run[1] / "lammps" / "atoms.dump").is_file()


def test_no_rotation_small_skin_no_ghost_velocities(tmp_path: Path) -> None:
    """packing.in integrates translation only (fix nve, not nve/sphere: omega and torque stay
    zero), with a skin of 0.1 R (beads move by far less than a radius) and no ghost
    velocities (normal forces need none)."""
    scene = PackingScene(lattice="hex", across=5, rows=5, load="bead", t_end=5e-6)
    lmp = new_lammps(["-log", "none", "-screen", "none", "-nocite"])
    try:
        for name, value in {**scene.variables(str(tmp_path)), "run": "no"}.items():
            lmp.command(f'variable {name} index "{value}"')
        lmp.file(str(input_path("packing.in")))
        lmp.command(f"run {scene.steps}")
        info = tmp_path / "info.txt"
        lmp.command(f"info fixes communication out overwrite {info}")
        text = info.read_text()
        omega = lmp.numpy.extract_atom("omega")
        torque = lmp.numpy.extract_atom("torque")
        assert np.all(omega == 0) and np.all(torque == 0)
    finally:
        lmp.close()
    styles = {line.split("style = ")[1].split(",")[0] for line in text.splitlines()
              if line.startswith("Fix[")}
    assert "nve" in styles and not any(s.startswith("nve/") for s in styles), styles
    cutoff = float(text.split("Communication cutoff = ")[1].split()[0])
    assert cutoff == pytest.approx(D + 0.1 * R, rel=1e-6)
    assert "Communicate velocities for ghost atoms = no" in text


def test_history_only_where_contacts_yield(tmp_path: Path) -> None:
    """Below yield no contact gets a record: a pag packing pushed at a fifth of the yield force
    runs with room for one record per bead (max_contacts 1), dissipating nothing; at 20 kN the
    loaded bead yields against two neighbours and one record is not enough."""
    scene = PackingScene(lattice="hex", across=5, rows=5, load="bead", t_end=20e-6)
    law = scene.law()
    gentle = scene.with_(P=0.2 * law.force_y(R / 2))
    variables = {**gentle.variables(str(tmp_path)), "max_contacts": "1"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        run_input(input_path("packing.in"), variables, gentle.steps, tmp_path / "log.lammps")
    text = (tmp_path / "log.lammps").read_text()
    from granwave.core.logs import parse_thermo  # noqa: PLC0415

    thermo = parse_thermo(text, last_only=False)
    assert max(thermo["v_dissipated"]) == 0.0 and thermo["c_ke"][-1] > 0
    hard = {**scene.variables(str(tmp_path)), "max_contacts": "1"}
    with pytest.raises(Exception, match="would remember more than 1 contacts"), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        run_input(input_path("packing.in"), hard, scene.steps, tmp_path / "log2.lammps")


def test_granwave_packing_writes_figures_into_dir(tmp_path: Path) -> None:
    """The fixed interface: ``granwave packing`` writes the figures beside its files; wave
    snapshots only with per-atom dumps (--atoms-every > 0)."""
    import subprocess  # noqa: PLC0415

    from tests.conftest import BIN  # noqa: PLC0415

    run = subprocess.run([str(BIN / "granwave"), "packing", "--lattice", "hex", "--across", "7",
                          "--rows", "5", "--load", "bead", "--t-end", "10e-6", "--out",
                          str(tmp_path)], capture_output=True, text=True, timeout=120,
                         check=False)
    assert run.returncode == 0, run.stderr
    names = {p.name for p in tmp_path.iterdir()}
    assert {"packing.data", "atoms.csv", "contacts.csv", "summary.json", "contact_network.png",
            "dissipation_map.png", "peak_force.png", "front.png", "energy.png"} <= names
    assert "snapshots.png" not in names and "wave.gif" not in names


def test_summary_names_both_dissipations(hex_run: tuple, tmp_path: Path) -> None:
    """``dissipated_J`` is the run's total (the thermo sum, summary.json's ``dissipated``);
    ``dissipated_in_packing_J`` sums the packing's contacts. With a bead load they agree to
    the thermo's 10 printed digits (1e-9 relative, plus the per-contact dump's 12); a
    striker's yielded contacts are in the total only."""
    result, _ = hex_run
    s = summary(result)
    assert s["dissipated_J"] == result.summary()["dissipated"] > 0
    assert s["dissipated_in_packing_J"] == pytest.approx(s["dissipated_J"], rel=1e-9)
    hit = quiet_run(PackingScene(lattice="hex", across=2, rows=1, load="striker", v=1.0,
                                 t_end=30e-6), tmp_path)
    struck = summary(hit)
    assert struck["dissipated_J"] == hit.summary()["dissipated"] > 0
    assert struck["dissipated_in_packing_J"] < 0.5 * struck["dissipated_J"]


def test_figures_of_a_packing_without_bead_contacts(tmp_path: Path) -> None:
    """A striker between two beads that part: no contact between beads carried force, so the
    contact maps have nothing to draw; granwave packing still ends, with the energy figure and
    a warning, instead of failing after the run."""
    from granwave.figures.packing import write_figures  # noqa: PLC0415

    result = quiet_run(PackingScene(lattice="hex", across=2, rows=1, load="striker", v=1.0,
                                    t_end=30e-6), tmp_path)
    assert len(contact_map(result)) == 0
    with pytest.warns(UserWarning, match="no contact between beads of the packing"):
        written = write_figures(result, tmp_path / "figs")
    assert [p.name for p in written] == ["energy.png"] and written[0].is_file()
