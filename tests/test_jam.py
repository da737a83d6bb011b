"""Jammed packings (``preparation="jam"``): disks started at random, jammed by FIRE under a
lid whose pressure falls stage by stage, then expanded until nothing overlaps
(pair_style/jamming.cpp through granwave.packing.jam).

1. closed forms: one disk and a row of touching disks squeezed between the floor and the lid,
   and the expansion of overlapping disks;
2. random packings of 1600 disks, checked with numpy and scipy alone: no overlap after the
   expansion, inside the box, and jammed as a compressed packing is (the rattler criterion
   that empties a deposit);
3. refusals of bad input;
4. end to end through LAMMPS: prepare(), the CLI, and two ranks.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from granwave.packing import PackingScene
from granwave.packing.deposit import GAP_REL, deposit
from granwave.packing.deposit import draw as draw_deposit
from granwave.packing.jam import FTOL, PRESSURES, Jamming, expand, jam, jammed
from granwave.packing.prepare import prepare
from granwave.packing.random_packing import REST, box_width, smallest_alpha_y
from granwave.packing.stored import contact_overlaps, coordination, read_packing
from tests.conftest import random_packing_cli

# a contact of the stored packing: a gap below 1e-4 R (benchmarks/packing_prepare_scale.py's
# criterion, with which the compressed packings were measured)
CONTACT_GAP = 1e-4
# the end-to-end scene (tests/test_deposit.py's, jammed)
SCENE = PackingScene(lattice="random", across=8, rows=12, polydispersity=0.2, seed=5,
                     preparation="jam", load="bead", P=2e3, t_end=20e-6, sample_every=200)
JAMMING_KEYS = {"path", "height", "iterations", "expansion", "overlap_rest", "alpha_y",
                "wall_time"}


# ---------------------------------------------------------------------------------------------
# 1. closed forms
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("p", [1e-2, 1e-4])
def test_one_disk_between_floor_and_lid(periodic: bool, p: float) -> None:
    """One disk of radius 1/2 in a box 5 wide under the lid at pressure p: the lid's load p W
    presses it into the floor and the lid alike (unit stiffness), so y = r - p W and the lid
    stands at 2 r - 2 p W; x does not move. ftol 1e-8: at rest the disk's force is below
    1e-8 p and the lid's, over the width, below 1e-8 p too, so the lid's overlap is within
    1e-8 p W of p W and the floor's within 1e-8 p of the lid's: y within 1e-8 p (1 + W), the
    height (y + r less the lid's overlap) within 1e-8 p (1 + 2 W)."""
    r, width = 0.5, 5.0
    x, y, height, its = jam(np.array([r]), np.array([2.5]), np.array([0.7]), width, periodic,
                            1.3, pressures=(p,), ftol=1e-8)
    assert x[0] == 2.5
    assert abs(y[0] - (r - p * width)) <= 1e-8 * p * (1.0 + width)
    assert abs(height - (2.0 * r - 2.0 * p * width)) <= 1e-8 * p * (1.0 + 2.0 * width)
    assert len(its) == 1 and its[0] > 0


def test_row_of_touching_disks_shares_the_load() -> None:
    """Ten equal disks side by side in a period of ten diameters, just touching: the lid's
    load p W spreads evenly (p D per disk), so each sits p D into the floor and the lid at
    D - 2 p D, and the side contacts carry nothing (x does not move); the stages end where
    the last pressure's balance is, as if it had been the only one. Tolerance as above."""
    n, p = 10, 1e-3
    x0 = np.arange(n) + 0.5
    x, y, height, its = jam(np.full(n, 0.5), x0, np.full(n, 0.8), float(n), True, 1.6,
                            pressures=(1e-2, p), ftol=1e-8)
    np.testing.assert_array_equal(x, x0)
    np.testing.assert_allclose(y, 0.5 - p, rtol=0.0, atol=2e-8 * p)
    assert abs(height - (1.0 - 2.0 * p)) <= 4e-8 * p
    assert len(its) == 2


def test_each_stage_is_reported_as_it_ends() -> None:
    """stage_done hears every stage, in order, with the iterations jam() returns; and the
    callback changes nothing."""
    heard: list[tuple[int, int]] = []
    args = (np.full(2, 0.5), np.array([1.0, 1.8]), np.array([0.6, 0.5]), 6.0, False, 1.2)
    x, y, h, its = jam(*args, pressures=(1e-2, 1e-3, 1e-4),
                       stage_done=lambda s, k: heard.append((s, k)))
    assert heard == [(0, its[0]), (1, its[1]), (2, its[2])]
    x2, y2, h2, its2 = jam(*args, pressures=(1e-2, 1e-3, 1e-4))
    assert (list(x2), list(y2), h2, its2) == (list(x), list(y), h, its)


def test_expand_leaves_overlaps_just_touching() -> None:
    """Two disks of radius 1, 1.9 apart (overlap 0.1), between walls 10 apart: expanded about
    the origin by 1 + 0.1/1.9 (times 1 + GAP_REL), they end 2 (1 + GAP_REL) apart; a disk
    pressed 0.1 into the floor (y = 0.9) needs 1 + 0.1/0.9 instead, and one 0.1 into the left
    wall the same; the width grows with them. 1e-15: a handful of roundings of O(1) numbers."""
    r = np.ones(2)
    x, y, width, eps = expand(r, np.array([3.0, 4.9]), np.array([1.5, 1.5]), 10.0, False)
    assert eps == pytest.approx((1.0 + 0.1 / 1.9) * (1.0 + GAP_REL) - 1.0, rel=1e-12)
    assert np.hypot(x[1] - x[0], y[1] - y[0]) == pytest.approx(2.0 * (1.0 + GAP_REL), rel=1e-15)
    assert width == pytest.approx(10.0 * (1.0 + eps), rel=1e-15)
    _, y, _, eps = expand(r, np.array([3.0, 6.0]), np.array([0.9, 1.5]), 10.0, False)
    assert eps == pytest.approx((1.0 + 0.1 / 0.9) * (1.0 + GAP_REL) - 1.0, rel=1e-12)
    assert y[0] == pytest.approx(1.0 + GAP_REL, rel=1e-15)
    x, _, _, eps = expand(r, np.array([0.9, 6.0]), np.array([1.5, 1.5]), 10.0, False)
    assert x[0] == pytest.approx(1.0 + GAP_REL, rel=1e-15)
    # periodic: the wall does not count, the pair across the seam does
    x, _, width, eps = expand(r, np.array([0.9, 9.0]), np.array([1.5, 1.5]), 10.0, True)
    assert eps == pytest.approx((1.0 + 0.1 / 1.9) * (1.0 + GAP_REL) - 1.0, rel=1e-12)
    assert width + x[0] - x[1] == pytest.approx(2.0 * (1.0 + GAP_REL), rel=1e-15)


# ---------------------------------------------------------------------------------------------
# 2. random packings
# ---------------------------------------------------------------------------------------------


def _jammed(scene: PackingScene) -> tuple[np.ndarray, ...]:
    """The scene's jammed and expanded packing, as jam_here stores it (without LAMMPS)."""
    radius, x, y, width, eps, _, its = jammed(scene)
    return radius, x, y, np.array([width, eps, sum(its)])


@pytest.fixture(scope="module", params=[False, True], ids=["walls", "periodic"])
def big(request: pytest.FixtureRequest) -> tuple[PackingScene, tuple[np.ndarray, ...]]:
    scene = PackingScene(lattice="random", across=40, rows=40, polydispersity=0.2, seed=1,
                         preparation="jam", periodic_across=request.param)
    return scene, _jammed(scene)


def test_expanded_packing_does_not_overlap_and_stays_in_the_box(
        big: tuple[PackingScene, tuple[np.ndarray, ...]]) -> None:
    """No pair overlaps (every neighbour at least GAP_REL of touching, less 1e-15 relative for
    the scaling's rounding); no disk crosses the floor or a wall of the grown box; the
    expansion is small (contacts at the last pressure overlap about 1e-8 D; the largest
    overlap, which sets it, measured 1e-7 D)."""
    scene, (radius, x, y, (width, eps, _)) = big
    pairs, alpha = contact_overlaps(x, y, radius, width if scene.periodic_across else None,
                                    gap=1e-3 * scene.radius)
    d = radius[pairs[:, 0]] + radius[pairs[:, 1]]
    assert np.all(-alpha >= 0.999 * GAP_REL * d)
    assert np.all(y - radius >= 0.0)
    if not scene.periodic_across:
        assert np.all(x - radius >= 0.0) and np.all(x + radius <= width)
    assert 0.0 < eps < 1e-6


def test_as_well_jammed_as_a_compressed_packing(
        big: tuple[PackingScene, tuple[np.ndarray, ...]]) -> None:
    """The stored packing is rigid by the rattler criterion: removing grains with fewer than 3
    contacts (gap < 1e-4 R) until none is left keeps more than 40 % of them, with z above
    3.7. Compressed packings of 1600 grains with walls kept 51-60 % with z 3.80-3.87
    (docs/performance.md, seeds 1-2); jammed ones, seeds 1-3, measured 55-62 % with z
    3.81-3.85 with walls, 63-79 % with z 3.88-3.89 periodic. The deposit of the same radii,
    stable under gravity only, keeps none."""
    scene, (radius, x, y, (width, _, _)) = big
    period = width if scene.periodic_across else None
    z_all, z, rattlers = coordination(x, y, radius, period, CONTACT_GAP * scene.radius)
    assert 1.0 - rattlers > 0.4 and z > 3.7, (z_all, z, rattlers)
    assert 3.5 < z_all < 4.2
    # and its contacts just touch: the expansion leaves gaps of about the largest overlap at
    # the last pressure (measured: 90 % below 1.6e-3 alpha_y; a compressed packing's release
    # 9e-4), where stopping at 1e-6 left 0.16 alpha_y
    pairs, alpha = contact_overlaps(x, y, radius, period, gap=CONTACT_GAP * scene.radius)
    assert np.percentile(-alpha, 90) < 0.01 * smallest_alpha_y(scene)
    r_dep, drop = draw_deposit(scene)
    xd, yd = deposit(r_dep * (1.0 + GAP_REL), drop, box_width(scene), scene.periodic_across)
    _, _, rattlers_dep = coordination(xd, yd, r_dep, box_width(scene) if period else None,
                                      CONTACT_GAP * scene.radius)
    assert rattlers_dep > 0.99


def test_same_seed_same_jam() -> None:
    """The jam is deterministic: the same scene twice gives the same centres, to the bit; its
    radii are those a deposit of the seed draws."""
    scene = PackingScene(lattice="random", across=10, rows=10, polydispersity=0.2, seed=3,
                         preparation="jam")
    first, second = _jammed(scene), _jammed(scene)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(first[0], draw_deposit(scene)[0])


# ---------------------------------------------------------------------------------------------
# 3. refusals
# ---------------------------------------------------------------------------------------------

_R = np.array([0.5, 0.5])
_X = np.array([1.0, 3.0])
_Y = np.array([0.5, 0.5])


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"radius": np.array([0.5])}, "radius, x and y must be equal 1-d arrays"),
    ({"radius": np.array([0.5, -0.5])}, r"every radius must be > 0, got min -0\.5"),
    ({"x": np.array([1.0, np.nan])}, "radius, x and y must be finite"),
    ({"width": 2.0}, r"width 2\.0 must exceed four of the largest radii \(2\.0\)"),
    ({"width": 3.9, "periodic": True}, r"width 3\.9 must exceed eight .*\(4\.0\) when periodic"),
    ({"height": 0.0}, "height must be > 0, got 0.0"),
    ({"pressures": ()}, "pressures must be finite and > 0"),
    ({"pressures": (1e-3, 0.0)}, r"pressures must be finite and > 0, got \(0\.001, 0\.0\)"),
    ({"ftol": 0.0}, "ftol must be > 0"),
    ({"max_iterations": 0}, "max_iterations >= 1, got .* and 0"),
])
def test_jam_refuses(kwargs: dict, message: str) -> None:
    args = {"radius": _R, "x": _X, "y": _Y, "width": 6.0, "periodic": False, "height": 1.0,
            **kwargs}
    with pytest.raises(ValueError, match=message):
        jam(**args)


def test_a_stage_that_does_not_come_to_rest_says_so() -> None:
    """One iteration cannot bring two overlapping disks to rest: the error names the stage,
    its pressure and the largest force left."""
    with pytest.raises(RuntimeError, match=r"stopped at pressure 0\.01 \(stage 1 of 2\): not at "
                                           r"rest after 1 iterations at pressure 0\.01 \(largest "
                                           r"force [0-9.e+-]+ of a contact's\)"):
        jam(_R, np.array([1.0, 1.5]), _Y, 6.0, False, 1.0, pressures=(1e-2, 1e-3),
            max_iterations=1)


def test_scene_refuses_narrow_jams() -> None:
    """A jam's box is held to the deposit's bound, up front."""
    with pytest.raises(ValueError, match=r"a jammed packing is across = 3 .* two of the "
                                         r"largest diameters"):
        PackingScene(lattice="random", across=3, rows=5, polydispersity=0.9, preparation="jam")
    with pytest.raises(ValueError, match="preparation 'jam' makes a random packing"):
        PackingScene(lattice="hex", across=5, rows=4, preparation="jam")


def test_settings_are_the_documented_ones() -> None:
    """The stages fall by tens from 1e-2 to 1e-8 (the last contacts overlap about 1e-8 D) at
    ftol 0.03 (docs/packing.md)."""
    assert PRESSURES == (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8) and FTOL == 0.03


# ---------------------------------------------------------------------------------------------
# 4. end to end (LAMMPS)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def prepared(tmp_path_factory: pytest.TempPathFactory) -> Jamming:
    """prepare() of SCENE: the jammed packing stored by inputs/packing_deposited.in."""
    report = prepare(SCENE, tmp_path_factory.mktemp("jam-prepare") / "jam.data")
    assert isinstance(report, Jamming)
    return report


def test_prepare_stores_the_jammed_packing(prepared: Jamming) -> None:
    """The stored packing is the expanded jam, bead for bead (sorted by height: IDs are
    renumbered by position; 1e-12 relative as for a deposit, whose centres travel the same
    way), in the grown box; nothing overlaps and the report says so."""
    radius, x, y, (width, eps, _) = _jammed(SCENE)
    stored = read_packing(prepared.path)
    a, b = np.lexsort((x, y)), np.lexsort((stored.x, stored.y))
    np.testing.assert_allclose(stored.x[b], x[a], rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(stored.y[b], y[a], rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(stored.radius[b], radius[a], rtol=1e-12, atol=0.0)
    assert stored.box[1] == pytest.approx(width, rel=1e-12)
    assert prepared.expansion == eps
    assert prepared.overlap_rest == 0.0 and prepared.alpha_y == smallest_alpha_y(SCENE)
    _, overlaps = stored.overlaps()
    assert overlaps.size == 0
    assert len(prepared.iterations) == len(PRESSURES) and min(prepared.iterations) > 0
    assert prepared.height > 0.0 and prepared.wall_time > 0.0


def _cli(out: Path, mpi: int = 0) -> subprocess.CompletedProcess[str]:
    return random_packing_cli(SCENE, out, mpi)


@pytest.fixture(scope="module")
def ran(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``granwave packing ... --preparation jam``, serial: its directory."""
    out = tmp_path_factory.mktemp("jam-cli")
    proc = _cli(out)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (out / "stdout.txt").write_text(proc.stdout)
    return out


def test_cli_preparation_jam(ran: Path, prepared: Jamming) -> None:
    """The CLI writes preparation.json with the Jamming's fields, stores the packing prepare()
    makes (bytes), and the run starts at rest and closes its energy as a deposit's does."""
    report = json.loads((ran / "preparation.json").read_text())
    assert set(report) == JAMMING_KEYS and report["path"] == "prepared.data"
    assert report["iterations"] == list(prepared.iterations)
    assert 0.0 <= report["overlap_rest"] < REST * report["alpha_y"]
    assert (ran / "lammps" / "prepared.data").read_bytes() == prepared.path.read_bytes()
    summary = json.loads((ran / "summary.json").read_text())
    assert summary["scene"]["preparation"] == "jam"
    assert summary["grains"] == SCENE.grains
    assert summary["energy_closure"] < 1e-5    # tests/test_deposit.py's bound
    assert summary["work"] > 0.01
    # a line of progress as each stage ends, with its iterations
    said = re.findall(r"jammed 96 grains at pressure (\S+) \(stage (\d) of 7\): (\d+) FIRE "
                      r"iterations", (ran / "stdout.txt").read_text())
    assert said == [(f"{p:g}", str(k + 1), str(n))
                    for k, (p, n) in enumerate(zip(PRESSURES, prepared.iterations, strict=True))]


@pytest.mark.mpi
def test_two_ranks_equal_serial(tmp_path: Path, ran: Path) -> None:
    """Under ``mpiexec -n 2`` the packing is jammed on rank 0 alone: the same packing and
    atoms.csv, byte for byte, as the serial run."""
    proc = _cli(tmp_path, mpi=2)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert '"ranks": 2' in (tmp_path / "summary.json").read_text()
    for name in ("atoms.csv", "packing.data", "lammps/prepared.data"):
        assert (tmp_path / name).read_bytes() == (ran / name).read_bytes(), name


def test_log_reports_the_jam(prepared: Jamming) -> None:
    """The store input's report line names the packing as jammed."""
    log = prepared.path.with_suffix(".log").read_text()
    assert re.search(r"granwave packing_deposited\.in: jammed at height \S+ m; stored: "
                     r"largest overlap 0 m", log)
