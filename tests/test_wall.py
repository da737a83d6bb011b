"""fix wall/gran_ep (issue 13, item 4): a bead on a flat wall against closed forms, the law,
conservation, MPI, restart and bad input.

A bead of radius R and mass m on a rigid wall is the gran/ep contact with R* = R, m* = m and
E* = E / (1 - nu^2) (the wall's term of 1/E* vanishes). Most scenes are
``inputs/two_bead.in -var wall rigid``: bead 1 alone, at +v toward the wall x = R1 it touches.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from lammps import LMP_STYLE_ATOM, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
from scipy.special import gamma

from granwave.core.law import ContactLaw
from tests.conftest import BRASS, INPUTS, run_lmp

Factory = Callable[..., Any]

E, NU, SY, R, RHO = BRASS["E"], BRASS["nu"], BRASS["sigma_y"], BRASS["R"], BRASS["rho"]
MASS = 4.0 / 3.0 * math.pi * R**3 * RHO
ESTAR_RIGID = E / (1.0 - NU**2)
# the global vector of the fix, 1-based as in f_wall[n]
FORCE, IMPULSE, DISSIPATED, ELASTIC, TOUCHING = 1, 2, 3, 4, 5
# 2 int_0^1 dx / sqrt(1 - x^(5/2)) = (4/5) B(2/5, 1/2): t_c = HERTZ_TC delta_max / v
HERTZ_TC = 0.8 * gamma(0.4) * gamma(0.5) / gamma(0.9)


def wall_run(factory: Factory, t_end: float | None = None, **variables: Any) -> Any:
    """``two_bead.in -var wall rigid`` in-process; ``t_end`` 1 step if given as 0."""
    settings: dict[str, Any] = {"wall": "rigid", "thermo_every": 10**7, **variables}
    if t_end is not None:
        settings["t_end"] = t_end
    lmp = factory(**settings)
    lmp.file(str(INPUTS / "two_bead.in"))
    return lmp


def wall_vector(lmp: Any, n: int) -> float:
    """f_wall[n] of the last force computation."""
    return float(lmp.extract_fix("wall", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, n - 1))


def peak_overlap(lmp: Any) -> float:
    """The per-atom output of the fix for bead 1: its largest overlap with the wall."""
    return float(lmp.numpy.extract_fix("wall", LMP_STYLE_ATOM, LMP_TYPE_VECTOR)[0])


def test_hertz_constant() -> None:
    """The 2.9432 of the issue is the integral used here, to its 5 digits."""
    assert HERTZ_TC == pytest.approx(2.9432, abs=1e-4)


# --- 1. Hertz sphere on a rigid wall ------------------------------------------------------


@pytest.mark.parametrize("v", [0.2, 1.0, 5.0])
def test_hertz_sphere_on_rigid_wall(lammps_factory: Factory, v: float) -> None:
    """Largest overlap (15 m v^2 / (16 E* sqrt(R)))^(2/5), contact time 2.9432 delta_max / v,
    restitution 1 and no dissipation, at three speeds."""
    lmp = wall_run(lammps_factory, model="hertz", v=v, dt=1e-9)
    delta = (15.0 * MASS * v * v / (16.0 * ESTAR_RIGID * math.sqrt(R))) ** 0.4
    # dt = 1 ns resolves the 24-45 us contacts with (dt/t_c)^2 ~ 1e-9 energy error, and the
    # contact time, counted in whole steps, to 1 ns in >= 24 us (4e-5, inside 1e-4); the
    # sampled peak misses the true one by a t^2 term ~ a dt^2 / 8 ~ 1e-9 of delta. Measured:
    # overlap 4e-10, contact time 2.6e-5, restitution 1e-11 off
    assert peak_overlap(lmp) == pytest.approx(delta, rel=1e-4)
    assert lmp.extract_variable("contact_time") == pytest.approx(HERTZ_TC * delta / v, rel=1e-4)
    assert lmp.extract_variable("restitution") == pytest.approx(1.0, abs=1e-4)
    assert wall_vector(lmp, DISSIPATED) == 0.0
    assert wall_vector(lmp, TOUCHING) == 0.0


# --- 2. Thornton: the 1997 closed form --------------------------------------------------------


def thornton_restitution(v: float, estar: float, rstar: float, mstar: float,
                         sigma_y: float) -> float:
    """Thornton (1997), Eq. 38: the restitution of an elastic-perfectly plastic sphere at impact
    speed v above the yield speed v_y, where 1/2 m* v_y^2 is the Hertz work to yield
    (8/15 E* sqrt(R*) alpha_y^(5/2), alpha_y = (pi p_y / (2 E*))^2 R*, p_y = 1.6 sigma_y).
    Written from the paper, independently of contact_law.h."""
    p_y = 1.6 * sigma_y
    alpha_y = (math.pi * p_y / (2.0 * estar)) ** 2 * rstar
    v_y = math.sqrt(2.0 / mstar * 8.0 / 15.0 * estar * math.sqrt(rstar) * alpha_y**2.5)
    r = v_y / v
    return (math.sqrt(6.0 * math.sqrt(3.0) / 5.0) * math.sqrt(1.0 - r * r / 6.0)
            * (r / (r + 2.0 * math.sqrt(6.0 / 5.0 - r * r / 5.0))) ** 0.25)


@pytest.mark.parametrize("v", [0.2, 1.0, 5.0])
def test_thornton_restitution_closed_form(lammps_factory: Factory, v: float) -> None:
    """Thornton on a rigid wall: e from LAMMPS equals Thornton's closed form with R* = R,
    m* = m, E* = E / (1 - nu^2)."""
    lmp = wall_run(lammps_factory, model="thornton", v=v, dt=1e-9)
    e = lmp.extract_variable("restitution")
    expected = thornton_restitution(v, ESTAR_RIGID, R, MASS, SY)
    # the closed form is exact for the model (it equals quadrature of the law to 1e-14); what
    # is left is velocity Verlet's error at 1 ns in a >= 20 us contact, measured <= 2e-10
    assert e == pytest.approx(expected, abs=1e-4)
    # what the bead lost is what the wall reports as dissipated (Verlet error, as above)
    assert wall_vector(lmp, DISSIPATED) == pytest.approx(0.5 * MASS * v * v * (1.0 - e * e),
                                                         rel=1e-6)


@pytest.mark.parametrize(("model", "pag_form"),
                         [("pag", "printed"), ("pag", "continuous"), ("thornton", "printed")])
def test_wall_is_the_symmetry_plane_of_two_beads(lammps_factory: Factory, model: str,
                                                 pag_form: str) -> None:
    """Two equal beads meeting at relative speed 2 v press their plane of symmetry, a rigid
    frictionless flat, as one bead at v presses a rigid wall: the wall's R* = R, E* = E/(1-nu^2)
    and overlap delta give the pair's law at R/2, E/(2(1-nu^2)) and 2 delta, so restitution and
    contact time agree and the wall dissipates half of the pair's energy."""
    common = {"model": model, "pag_form": pag_form, "dt": 1e-9, "thermo_every": 10**7}
    wall = lammps_factory(wall="rigid", v=1.0, **common)
    wall.file(str(INPUTS / "two_bead.in"))
    pair = lammps_factory(v=2.0, **common)
    pair.file(str(INPUTS / "two_bead.in"))
    # the same discrete motion in both (the pair's relative coordinate is 2x the wall's), up to
    # round-off of the scaled arithmetic: measured 2e-12
    assert wall.extract_variable("restitution") == pytest.approx(
        pair.extract_variable("restitution"), abs=1e-9)
    assert wall.extract_variable("contact_time") == pair.extract_variable("contact_time")
    assert wall.extract_variable("dissipated") == pytest.approx(
        0.5 * pair.extract_variable("dissipated"), rel=1e-9)
    assert wall.extract_variable("dissipated") > 0.0


# --- 3. pag: the force is ContactLaw's ----------------------------------------------------------


@pytest.mark.parametrize("pag_form", ["printed", "continuous"])
def test_pag_wall_force_is_the_law(lammps_factory: Factory, pag_form: str) -> None:
    """At 60 steps through a pag contact (loading, yield, unloading), f_wall[1], the force on
    the bead and f_wall[4] equal granwave.core.law.ContactLaw with R* = R and the rigid wall's
    E*, in the state (overlap, largest overlap) sampled at the same step."""
    lmp = wall_run(lammps_factory, t_end=1e-9, model="pag", pag_form=pag_form, v=1.0, dt=1e-9)
    law = ContactLaw("pag", sigma_y=SY, pag_form=pag_form, estar=ESTAR_RIGID)
    seen_unloading = False
    for _ in range(70):
        lmp.command("run 500 post no")
        x = float(lmp.numpy.extract_atom("x")[0, 0])
        fx = float(lmp.numpy.extract_atom("f")[0, 0])
        alpha = R - (R - x)  # the wall is x = R1 = R
        peak = peak_overlap(lmp)
        force, energy = (float(a[0]) for a in law.force(R, alpha, peak))
        # one C++ evaluation against another of the same law: round-off only (measured
        # <= 6e-14, largest near alpha_R where F -> 0; abs covers F = 0 there)
        assert wall_vector(lmp, FORCE) == pytest.approx(force, rel=1e-12, abs=1e-12)
        assert -fx == pytest.approx(force, rel=1e-12, abs=1e-12)
        assert wall_vector(lmp, ELASTIC) == pytest.approx(energy, rel=1e-12, abs=1e-18)
        seen_unloading |= 0.0 < alpha < peak and force > 0.0
    assert seen_unloading
    assert peak > law.alpha_y(R) * 10  # well beyond yield


# --- 4. impulse and energy ----------------------------------------------------------------------


@pytest.mark.parametrize("model", ["hertz", "pag"])
@pytest.mark.parametrize("adaptive", [False, True])
def test_impulse_and_energy(lammps_factory: Factory, model: str, adaptive: bool) -> None:
    """f_wall[2] equals minus the bead's momentum change along the wall normal (+x) at every
    sample, also with the step changing under fix dt/gran_ep, which must follow the wall's
    contact; ke + f_wall[3] + f_wall[4] stays the initial kinetic energy."""
    v = 1.0
    lmp = wall_run(lammps_factory, t_end=1e-9, model=model, v=v, dt=1e-9)
    if adaptive:
        lmp.command("fix adapt all dt/gran_ep 10 0.05 max 2e-8")
    ke0 = 0.5 * MASS * v * v
    worst_p = worst_e = 0.0
    for _ in range(80):
        lmp.command("run 500 post no")
        vx = float(lmp.numpy.extract_atom("v")[0, 0])
        impulse = wall_vector(lmp, IMPULSE)
        worst_p = max(worst_p, abs(impulse - MASS * (v - vx)) / (MASS * v))
        total = (lmp.extract_compute("ke", 0, 0) + wall_vector(lmp, DISSIPATED)
                 + wall_vector(lmp, ELASTIC))
        worst_e = max(worst_e, abs(total - ke0) / ke0)
    assert lmp.extract_variable("restitution") > 0.0  # the bead has left the wall
    # velocity Verlet's two half kicks take dt (F_prev + F_now)/2 per step, so the identity is
    # exact up to round-off (measured <= 1.4e-14); an impulse F_now dt would miss by ~1e-4
    assert worst_p < 1e-6
    if adaptive:
        # only the wall touches: without its contact fix dt/gran_ep would keep dt = 1 ns
        assert lmp.extract_global("dt") > 5e-9
        assert lmp.extract_fix("adapt", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, 0) == 0.0  # apart
    if model == "hertz":
        assert wall_vector(lmp, DISSIPATED) == 0.0
    # Verlet's energy error while in contact, O((omega dt)^2): measured 1.4e-9 (hertz) and
    # 4e-9 (pag) at 1 ns, 7e-7 and 5e-7 at the adaptive step (<= 20 ns); bounds 10x to 1000x
    assert worst_e < (1e-5 if adaptive else 1e-6)


# --- 5. MPI and restart -------------------------------------------------------------------------

SCENE = """
units si
atom_style sphere
atom_modify map array
newton off
boundary f f f
region box block -0.03 0.03 -0.06 0.06 -0.03 0.03
create_box 1 box
create_atoms 1 single 0.0 -1e-4 -0.01
create_atoms 1 single 0.0 1e-4 0.01
create_atoms 1 single 0.0 0.02 0.0
set type 1 diameter {d}
set type 1 density {rho}
velocity all set 0.0 0.0 0.0
set atom 1 vx 1.0 vy 10.0
set atom 2 vx 2.0 vy -10.0
set atom 3 vx 0.5
pair_style gran/ep
pair_coeff 1 1 pag {E} {nu} {sy}
"""
# beads 1 and 2 cross y = 0, the boundary of the two ranks' domains, 10 us into their ~30 us
# wall contacts; reneighbouring every step migrates them at once
DYNAMICS = """
neighbor 5e-4 bin
neigh_modify every 1 delay 0 check no
timestep 1e-9
fix move all nve
fix wall all wall/gran_ep xhi {R} rigid
thermo 0
"""
OUTPUT = """
write_dump all custom final.txt id x y z vx vy vz f_wall modify sort id format float %.17g
print "wall $(f_wall[1]:%.17g) $(f_wall[2]:%.17g) $(f_wall[3]:%.17g) $(f_wall[4]:%.17g)" &
  file wall.txt
"""
STEPS = 40000
SPLIT = 15000  # mid-contact: every bead touches the wall at 15 us
PARAMS = {"d": 2 * R, "rho": RHO, "E": E, "nu": NU, "sy": SY, "R": R}


def scene_run(where: Path, body: str, nprocs: int = 1) -> tuple[np.ndarray, np.ndarray, str]:
    """Run ``body`` in ``where``; the final per-atom rows and f_wall[1..4]."""
    where.mkdir(parents=True, exist_ok=True)
    (where / "in.lmp").write_text(body.format(**PARAMS))
    proc = run_lmp(where / "in.lmp", nprocs=nprocs, cwd=where, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    atoms = np.loadtxt(where / "final.txt", skiprows=9)
    wall = np.array([float(w) for w in (where / "wall.txt").read_text().split()[1:]])
    return atoms, wall, proc.stdout


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> tuple[np.ndarray, np.ndarray]:
    atoms, wall, _ = scene_run(tmp_path_factory.mktemp("wall-serial"),
                               SCENE + DYNAMICS + f"run {STEPS}\n" + OUTPUT)
    return atoms, wall


def test_serial_scene_yields_and_keeps_momentum(serial: tuple[np.ndarray, np.ndarray]) -> None:
    """The scene's contacts yield; the impulse is the beads' momentum change (exact, as above)."""
    atoms, wall = serial
    assert wall[DISSIPATED - 1] > 0.0
    v0 = np.array([1.0, 2.0, 0.5])
    change = MASS * (v0 - atoms[:, 4]).sum()
    assert wall[IMPULSE - 1] == pytest.approx(change, rel=1e-12)
    assert (atoms[:, 4] < 0).all()  # all three have bounced


@pytest.mark.mpi
def test_two_ranks_equal_serial(tmp_path: Path, serial: tuple[np.ndarray, np.ndarray]) -> None:
    """On 2 ranks, with the yielded beads migrating mid-contact, the run is the serial one."""
    atoms, wall, out = scene_run(tmp_path, SCENE + DYNAMICS + f"run {STEPS}\n" + OUTPUT, 2)
    assert "1 by 2 by 1 MPI processor grid" in out
    # each bead's motion depends on its own record only, no sums enter it; the global outputs
    # are sums over ranks in another order, so round-off may differ (measured: all bitwise)
    np.testing.assert_allclose(atoms, serial[0], rtol=1e-10, atol=0.0)
    np.testing.assert_allclose(wall, serial[1], rtol=1e-10, atol=1e-300)


@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_restart_mid_contact_continues(tmp_path: Path, serial: tuple[np.ndarray, np.ndarray],
                                       nprocs: int) -> None:
    """write_restart at 15 us, all three beads on the wall; read on 1 or 2 ranks, the fix given
    again, the run goes on to the uninterrupted run's end."""
    first = SCENE + DYNAMICS + f"run {SPLIT}\nwrite_restart mid.restart\n"
    (tmp_path / "in.first").write_text(first.format(**PARAMS))
    proc = run_lmp(tmp_path / "in.first", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:]
    second = ("newton off\nread_restart mid.restart\n" + DYNAMICS
              + f"run {STEPS - SPLIT}\n" + OUTPUT)
    atoms, wall, _ = scene_run(tmp_path, second, nprocs)
    if nprocs == 1:
        # restart files hold positions, velocities and records in binary: bitwise
        np.testing.assert_array_equal(atoms, serial[0])
        np.testing.assert_array_equal(wall, serial[1])
    else:
        # global sums over ranks in another order may differ by round-off (measured: bitwise)
        np.testing.assert_allclose(atoms, serial[0], rtol=1e-10, atol=0.0)
        np.testing.assert_allclose(wall, serial[1], rtol=1e-10, atol=1e-300)


def test_restart_with_another_wall_is_refused(tmp_path: Path) -> None:
    """A restart continues only against the wall it was written with."""
    first = SCENE + DYNAMICS + "run 10\nwrite_restart mid.restart\n"
    (tmp_path / "in.first").write_text(first.format(**PARAMS))
    assert run_lmp(tmp_path / "in.first", cwd=tmp_path).returncode == 0
    second = ("newton off\nread_restart mid.restart\n"
              + DYNAMICS.replace("xhi {R} rigid", "xhi 0.006 rigid") + "run 10\n")
    (tmp_path / "in.second").write_text(second.format(**PARAMS))
    proc = run_lmp(tmp_path / "in.second", cwd=tmp_path)
    assert proc.returncode != 0
    assert "the restart file's wall is xhi" in proc.stdout + proc.stderr
    assert "another fix ID" in proc.stdout + proc.stderr


# --- 6. bad input -------------------------------------------------------------------------------

BASE = [
    "units si", "atom_style sphere", "atom_modify map array", "newton off",
    "boundary f f f", "region box block -0.03 0.03 -0.03 0.03 -0.03 0.03",
    "create_box 2 box", "create_atoms 1 single 0 0 0", f"set type 1 diameter {2 * R}",
    "set type 1 density 8500", "timestep 1e-9", "fix move all nve",
]
PAIR = ["pair_style gran/ep", f"pair_coeff 1 1 pag {E} {NU} {SY}",
        f"pair_coeff 2 2 pag {E} {NU} {SY}"]


@pytest.mark.parametrize(
    ("wall", "message"),
    [
        ("xmid 0.1 rigid", "FACE must be xlo, xhi, ylo, yhi, zlo or zhi, got xmid"),
        ("xhi edge rigid", "COORD must be a number, got edge"),
        ("xhi 0.01 steel", "WALLMAT must be rigid or E nu sigma_y, got steel"),
        ("xhi 0.01 rigid 1", "a rigid wall takes no material values, got 1 after rigid"),
        ("xhi 0.01 200e9 0.3", "takes 3 values (E nu sigma_y), got 2"),
        ("xhi 0.01 -200e9 0.3 9e8", "Young's modulus E must be > 0, got -200e9"),
        ("xhi 0.01 0 0.3 9e8", "Young's modulus E must be > 0, got 0"),
        ("xhi 0.01 200e9 0.5 9e8", "Poisson's ratio nu must be in (-1, 0.5), got 0.5"),
        ("xhi 0.01 200e9 -1 9e8", "Poisson's ratio nu must be in (-1, 0.5), got -1"),
        ("xhi 0.01 200e9 0.3 0", "yield strength sigma_y must be > 0, got 0"),
        ("xhi", "expects: ID group wall/gran_ep FACE COORD rigid|E nu sigma_y, got 1 values"),
    ],
)
def test_bad_wall_is_refused_by_name(lammps_factory: Factory, wall: str, message: str) -> None:
    """Each bad FACE, COORD or material stops at the fix command with the value named."""
    lmp = lammps_factory()
    lmp.commands_list(BASE + PAIR)
    with pytest.raises(Exception, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("|", r"\|")):
        lmp.command(f"fix wall all wall/gran_ep {wall}")


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        (["pair_style zero 0.01", "pair_coeff * *"],
         "requires pair_style gran/ep .* got pair style zero"),
        ([*PAIR, "fix adapt all dt/gran_ep 10 0.05", "fix wall all wall/gran_ep xhi 0.01 rigid"],
         "must be defined after fix wall/gran_ep wall"),
        ([*PAIR, "run_style respa 2 2"], "supports run_style verlet only, not respa"),
    ],
)
def test_bad_setting_is_refused_at_run(lammps_factory: Factory, setup: list[str],
                                       message: str) -> None:
    """A wall without gran/ep, or fix dt/gran_ep defined before the wall, stop the run before
    its first step."""
    lmp = lammps_factory()
    lmp.commands_list(BASE + setup)
    if not any("wall/gran_ep" in line for line in setup):
        lmp.command("fix wall all wall/gran_ep xhi 0.01 rigid")
    with pytest.raises(Exception, match=message):
        lmp.command("run 1")


def test_periodic_dimension_is_refused(lammps_factory: Factory) -> None:
    lmp = lammps_factory()
    lmp.commands_list([line.replace("boundary f f f", "boundary f p f") for line in BASE] + PAIR)
    with pytest.raises(Exception, match="the box is periodic in y"):
        lmp.command("fix wall all wall/gran_ep ylo -0.01 rigid")


def test_bead_beyond_the_wall_is_refused(lammps_factory: Factory) -> None:
    lmp = lammps_factory()
    lmp.commands_list(BASE + PAIR + ["fix wall all wall/gran_ep xhi -0.001 rigid"])
    with pytest.raises(Exception, match="atom 1 overlaps the wall by .* its centre is beyond"):
        lmp.command("run 0")


# --- faces and wall materials -------------------------------------------------------------------


@pytest.mark.parametrize("face", ["xlo", "xhi", "ylo", "yhi", "zlo", "zhi"])
def test_every_face(lammps_factory: Factory, face: str) -> None:
    """A Hertz bead thrown at each face bounces back at -v with the closed-form overlap; the
    impulse is positive, 2 m v, and the force pushes away from the wall."""
    v = 1.0
    axis, sign = "xyz".index(face[0]), (1.0 if face[1:] == "hi" else -1.0)
    velocity = [0.0, 0.0, 0.0]
    velocity[axis] = sign * v
    lmp = lammps_factory()
    lmp.commands_list([line.replace("create_box 2", "create_box 1") for line in BASE] + [
        "pair_style gran/ep", f"pair_coeff 1 1 hertz {E} {NU}",
        "velocity all set {} {} {}".format(*velocity),
        f"fix wall all wall/gran_ep {face} {sign * R} rigid", "run 20000 post no"])
    f = lmp.numpy.extract_atom("f")[0]
    assert -sign * f[axis] > 0.0 and f[axis] == -sign * wall_vector(lmp, FORCE)
    assert np.delete(f, axis).tolist() == [0.0, 0.0]
    lmp.command("run 30000 post no")
    vel = lmp.numpy.extract_atom("v")[0]
    delta = (15.0 * MASS * v * v / (16.0 * ESTAR_RIGID * math.sqrt(R))) ** 0.4
    # 1 ns steps, as the Hertz test above (there: restitution 1e-11, overlap 4e-10 off)
    assert vel[axis] == pytest.approx(-sign * v, rel=1e-6)
    assert peak_overlap(lmp) == pytest.approx(delta, rel=1e-4)
    assert wall_vector(lmp, IMPULSE) == pytest.approx(2.0 * MASS * v, rel=1e-6)


STEEL_WALL = (200e9, 0.29, 300e6)  # E, nu, sigma_y of a wall softer in yield than the brass


@pytest.mark.parametrize("model", ["hertz", "pag"])
def test_wall_of_a_material(lammps_factory: Factory, model: str) -> None:
    """A wall of E_w, nu_w, sigma_y_w: E* = 1/((1 - nu^2)/E + (1 - nu_w^2)/E_w), the smaller
    sigma_y; Hertz's overlap and pag's force follow them."""
    e_w, nu_w, sy_w = STEEL_WALL
    lmp = wall_run(lammps_factory, t_end=1e-9, model=model, v=1.0, dt=1e-9)
    lmp.command("unfix wall")
    lmp.command(f"fix wall all wall/gran_ep xhi {R} {e_w} {nu_w} {sy_w}")
    estar = 1.0 / ((1.0 - NU**2) / E + (1.0 - nu_w**2) / e_w)
    law = ContactLaw(model, sigma_y=min(SY, sy_w), estar=estar)
    for _ in range(8):
        lmp.command("run 2000 post no")
        x = float(lmp.numpy.extract_atom("x")[0, 0])
        force = float(law.force(R, R - (R - x), peak_overlap(lmp))[0][0])
        # round-off, as test_pag_wall_force_is_the_law
        assert wall_vector(lmp, FORCE) == pytest.approx(force, rel=1e-12)
    lmp.command("run 60000 post no")
    if model == "hertz":
        delta = (15.0 * MASS / (16.0 * estar * math.sqrt(R))) ** 0.4
        assert peak_overlap(lmp) == pytest.approx(delta, rel=1e-4)  # as the rigid Hertz test
        assert lmp.extract_variable("restitution") == pytest.approx(1.0, abs=1e-4)
    else:
        assert peak_overlap(lmp) > 10 * law.alpha_y(R)
        assert 0.0 < lmp.extract_variable("restitution") < 1.0


def test_bead_returns_along_its_dent(lammps_factory: Factory) -> None:
    """The wall record stays while the bead is away: thrown back at 0.5 m/s after a 1 m/s pag
    impact, the bead reloads along its stored branch below alpha_max, so it leaves at 0.5 m/s
    and the wall dissipates nothing more."""
    lmp = wall_run(lammps_factory, model="pag", v=1.0, dt=1e-9)
    dissipated, peak = wall_vector(lmp, DISSIPATED), peak_overlap(lmp)
    v_first = float(lmp.numpy.extract_atom("v")[0, 0])
    assert wall_vector(lmp, TOUCHING) == 0.0 and dissipated > 0.0
    lmp.command("set atom 1 vx 0.5")
    lmp.command("run 400000 post no")
    # the branch is elastic: Verlet's O((dt/t_c)^2) energy error only (1 ns; measured 3e-13)
    assert float(lmp.numpy.extract_atom("v")[0, 0]) == pytest.approx(-0.5, rel=1e-6)
    assert wall_vector(lmp, DISSIPATED) == dissipated  # the record did not change
    assert peak_overlap(lmp) == peak
    # both impacts in the impulse (setting vx is no wall impulse), exact as above
    v_last = float(lmp.numpy.extract_atom("v")[0, 0])
    assert wall_vector(lmp, IMPULSE) == pytest.approx(MASS * (1.0 - v_first + 0.5 - v_last),
                                                      rel=1e-12)


def test_bead_from_afar(lammps_factory: Factory) -> None:
    """A bead thrown from 6 neighbour skins away reaches the wall through several list builds
    (the fix follows only atoms within a skin of the wall, refreshed at every build) and
    bounces with Hertz's overlap."""
    v, gap = 10.0, 3e-3  # the skin of two_bead.in is 0.1 R = 0.48 mm
    lmp = wall_run(lammps_factory, t_end=5e-9, model="hertz", v=v, dt=5e-9)
    lmp.command(f"set atom 1 x {-gap}")
    lmp.command("run 0 post no")  # the wall force of the 1-step run is forgotten: apart now
    lmp.command("run 80000 post no")
    delta = (15.0 * MASS * v * v / (16.0 * ESTAR_RIGID * math.sqrt(R))) ** 0.4
    # 5 ns steps in a 21 us contact: (dt/t_c)^2 ~ 6e-8
    assert peak_overlap(lmp) == pytest.approx(delta, rel=1e-4)
    assert float(lmp.numpy.extract_atom("v")[0, 0]) == pytest.approx(-v, rel=1e-6)
    assert lmp.get_thermo("nbuild") >= 6  # each skin/2 of travel triggers a build


def test_pair_and_wall_together(lammps_factory: Factory) -> None:
    """Bead 1 hits bead 2, which rests against a rigid wall (two_bead.in's collision with a
    wall added): ke + pe + c_pair[1] + f_wall[3] + f_wall[4] stays the initial kinetic energy
    and f_wall[2] is minus the two beads' momentum change, at every sample."""
    v = 1.0
    lmp = lammps_factory(model="pag", v=v, dt=1e-9, t_end=1e-9, thermo_every=10**7)
    lmp.file(str(INPUTS / "two_bead.in"))
    lmp.command(f"fix wall all wall/gran_ep xhi {3 * R} rigid")  # touches bead 2 at x = 2R
    ke0, p0 = 0.5 * MASS * v * v, MASS * v
    worst_e = worst_p = 0.0
    for _ in range(150):
        lmp.command("run 1000 post no")
        total = (lmp.extract_compute("ke", 0, 0) + lmp.get_thermo("pe")
                 + lmp.numpy.extract_compute("pair", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)[0]
                 + wall_vector(lmp, DISSIPATED) + wall_vector(lmp, ELASTIC))
        worst_e = max(worst_e, abs(total - ke0) / ke0)
        p = MASS * float(lmp.numpy.extract_atom("v")[:, 0].sum())
        worst_p = max(worst_p, abs(wall_vector(lmp, IMPULSE) - (p0 - p)) / p0)
    assert wall_vector(lmp, DISSIPATED) > 0.0 and wall_vector(lmp, TOUCHING) == 0.0
    # Verlet's energy error at 1 ns (as in test_impulse_and_energy; measured 5e-9), and
    # round-off (measured 1.3e-14)
    assert worst_e < 1e-6
    assert worst_p < 1e-12


def test_minimize_is_refused(lammps_factory: Factory) -> None:
    lmp = lammps_factory()
    lmp.commands_list(BASE + PAIR + ["fix wall all wall/gran_ep xhi 0.01 rigid"])
    with pytest.raises(Exception, match="does not take part in energy minimisation"):
        lmp.command("minimize 0 0 10 10")
