"""Deposited packings (``preparation="deposit"``): disks dropped one by one onto a floor, each
rolling without friction until two contacts hold it (pair_style/deposition.cpp through
granwave.packing.deposit).

1. closed-form placements of a few disks (floor, a cradle, a side wall, the periodic seam);
2. properties of random deposits of 2400 disks, checked here with numpy and scipy alone: no
   overlap, inside the box, every disk held against gravity, coordination near 4, seeds;
3. refusals of bad input (deposit() and PackingScene);
4. end to end through LAMMPS: prepare(), run_packing(), the CLI, and two ranks.

Two cases found while writing them, which failed before, close the file.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from granwave.packing import PackingScene, run_packing
from granwave.packing.deposit import GAP_REL, Deposition, deposit, draw
from granwave.packing.prepare import prepare
from granwave.packing.random_packing import REST, box_width, smallest_alpha_y
from granwave.packing.results import PackingResult
from granwave.packing.stored import read_packing
from tests.conftest import random_packing_cli

# Closed-form positions: each comes from a handful of atan2/cos/sin/acos/sqrt evaluations of
# O(1) arguments, each good to about an ulp (1e-16 relative); 1e-12 of the disk size leaves
# four orders for that and is still three orders below the C++ contact tolerance (1e-9).
REL = 1e-12
# the C++ tolerances (deposition.cpp): touching below TOUCH of r_i + r_j, overlapping by at
# most OVERLAP of it
TOUCH = 1e-9
OVERLAP = 1e-9

# the end-to-end scene (as tests/test_packing_random.py's, deposited), hit for 20 us by a 2 kN
# bead pulse: the loaded floor bead may push into one contact only (the 20 kN pulse then
# overlaps it beyond gran/ep's warn_overlap, 0.2 R*)
SCENE = PackingScene(lattice="random", across=8, rows=12, polydispersity=0.2, seed=5,
                     preparation="deposit", load="bead", P=2e3, t_end=20e-6, sample_every=200)
# every file a random run writes into its directory (run_packing's docstring)
RUN_FILES = ("packing.data", "atoms.csv", "contacts.csv", "summary.json", "preparation.json",
             "lammps/prepared.data")
DEPOSITION_KEYS = {"path", "height", "overlap_rest", "alpha_y", "wall_time"}


def _dep(radius: list[float], drop: list[float], width: float,
         periodic: bool = False) -> tuple[np.ndarray, np.ndarray]:
    return deposit(np.asarray(radius, float), np.asarray(drop, float), width, periodic)


def _close(got: float, want: float, scale: float) -> None:
    assert abs(got - want) <= REL * scale, (got, want, (got - want) / scale)


# ---------------------------------------------------------------------------------------------
# 1. closed-form placements
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("r", [1.0, 4.7625e-3])
@pytest.mark.parametrize("periodic", [False, True])
def test_one_disk_rests_on_the_floor(r: float, periodic: bool) -> None:
    """A single disk falls straight down: x its drop point, y = r (the floor's height is
    r itself, no arithmetic, so these are exact)."""
    x, y = _dep([r], [3.7 * r], 20.0 * r, periodic)
    assert x[0] == 3.7 * r and y[0] == r


@pytest.mark.parametrize("r", [1.0, 4.7625e-3, 250.0])
@pytest.mark.parametrize("x1", [7.0, 10.0, 13.3])
def test_second_disk_on_the_top_rolls_to_plus_x(r: float, x1: float) -> None:
    """Two equal disks dropped at one x: the second lands on the exact top, rolls to the +x
    side (the rule's choice at the top) and ends on the floor touching the first."""
    x, y = _dep([r, r], [x1 * r, x1 * r], 20.0 * r)
    assert (x[0], y[0]) == (x1 * r, r)
    _close(x[1], x1 * r + 2.0 * r, r)
    _close(y[1], r, r)


@pytest.mark.parametrize("s", [2.2, 3.0, 3.9])
@pytest.mark.parametrize("offset", [0.0, -0.3, 0.45])
@pytest.mark.parametrize("r", [1.0, 4.7625e-3])
def test_third_disk_rests_in_the_cradle(s: float, offset: float, r: float) -> None:
    """Two equal disks on the floor s apart (2r < s < 4r): a third dropped between them (at
    the midpoint, or off it: it lands on one and rolls into the cradle) rests at the midpoint,
    at height r + sqrt((2r)^2 - (s/2)^2)."""
    x1 = 8.0 * r
    mid = x1 + 0.5 * s * r
    x, y = _dep([r, r, r], [x1, x1 + s * r, mid + offset * r], 20.0 * r)
    _close(x[1], x1 + s * r, r)     # the second one did not touch the first: the floor
    _close(x[2], mid, r)
    _close(y[2], r + math.sqrt((2.0 * r) ** 2 - (0.5 * s * r) ** 2), r)


@pytest.mark.parametrize("side", ["left", "right"])
def test_small_disk_rests_on_a_big_one_against_the_wall(side: str) -> None:
    """A disk of radius 2 against the wall, then one of radius 1 dropped touching the wall: it
    is held by the wall and the big disk at (1, 2 + 2 sqrt 2) (mirrored at the right wall)."""
    width = 20.0

    def mirror(x: float) -> float:
        return x if side == "left" else width - x

    x, y = _dep([2.0, 1.0], [mirror(2.0), mirror(1.0)], width)
    _close(x[0], mirror(2.0), 1.0)
    _close(y[0], 2.0, 1.0)
    _close(x[1], mirror(1.0), 1.0)
    _close(y[1], 2.0 + 2.0 * math.sqrt(2.0), 1.0)


@pytest.mark.parametrize("drop", [1.0, 1.6, 2.2])
def test_small_disk_rolls_to_the_wall(drop: float) -> None:
    """A big disk (radius 2) 0.5 from the left wall leaves no room for a disk of radius 1 to
    reach the floor; dropped touching the wall, or on the big one's left side (it rolls to the
    wall), the small one rests against the wall at (1, 2 + sqrt(3^2 - 1.5^2))."""
    x, y = _dep([2.0, 1.0], [2.5, drop], 20.0)
    _close(x[1], 1.0, 1.0)
    _close(y[1], 2.0 + math.sqrt(9.0 - 2.25), 1.0)


def _image_dx(a: np.ndarray | float, b: np.ndarray | float, width: float) -> np.ndarray:
    d = np.asarray(a) - np.asarray(b)
    return d - width * np.round(d / width)


@pytest.mark.parametrize(("first", "second", "want"), [
    (0.3, 19.9, 18.3),     # second lands left of the first, rolls to -x, across the seam
    (19.8, 0.1, 1.8),      # second lands right of the first, rolls to +x, across the seam
])
def test_periodic_pair_touches_through_the_seam(first: float, second: float,
                                                 want: float) -> None:
    """Periodic (width 20, r = 1): the second disk lands on the first across the seam and rolls
    down to the floor beside it, touching through the period (minimal-image distance 2r), at
    x wrapped into [0, width)."""
    width = 20.0
    x, y = _dep([1.0, 1.0], [first, second], width, periodic=True)
    _close(x[1], want, width)
    assert 0.0 <= x[1] < width
    _close(y[1], 1.0, 1.0)
    _close(float(np.hypot(_image_dx(x[1], x[0], width), y[1] - y[0])), 2.0, 1.0)


def test_periodic_cradle_across_the_seam() -> None:
    """Two floor disks 2.5 apart through the seam (at 1 and width - 1.5), a third dropped at
    x = 0: it rests in their cradle, at the midpoint width - 0.25, height 1 + sqrt(4 - 1.25^2)."""
    width = 20.0
    x, y = _dep([1.0, 1.0, 1.0], [1.0, width - 1.5, 0.0], width, periodic=True)
    _close(y[1], 1.0, 1.0)
    _close(x[2], width - 0.25, width)
    _close(y[2], 1.0 + math.sqrt(4.0 - 1.25**2), 1.0)


# ---------------------------------------------------------------------------------------------
# 2. properties of random deposits, checked independently of the C++
# ---------------------------------------------------------------------------------------------

BIG = {"across": 40, "rows": 60, "polydispersity": 0.2}     # 2400 disks, 40 diameters wide
_CACHE: dict[tuple[bool, int], tuple[np.ndarray, ...]] = {}


def _big(periodic: bool, seed: int) -> tuple[np.ndarray, ...]:
    """radius, drop, x, y, width of a big random deposit (computed once)."""
    key = (periodic, seed)
    if key not in _CACHE:
        scene = PackingScene(lattice="random", seed=seed, periodic_across=periodic,
                             preparation="deposit", **BIG)
        radius, drop = draw(scene)
        width = box_width(scene)
        x, y = deposit(radius, drop, width, periodic)
        _CACHE[key] = (radius, drop, x, y, np.float64(width))
    return _CACHE[key]


def _pairs(radius: np.ndarray, x: np.ndarray, y: np.ndarray, width: float,
           periodic: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every pair (i < j) closer than the largest diameter (scipy, minimal images if periodic):
    i, j, and the vector from j's centre to i's."""
    pts = np.column_stack([np.mod(x, width) if periodic else x, y])
    box = [width, float(y.max()) + 4.0 * float(radius.max())] if periodic else None
    tree = cKDTree(pts, boxsize=box)
    ij = tree.query_pairs(2.0 * float(radius.max()) * (1.0 + 1e-6), output_type="ndarray")
    i, j = ij.min(axis=1), ij.max(axis=1)
    dx = _image_dx(x[i], x[j], width) if periodic else x[i] - x[j]
    return i, j, dx, y[i] - y[j]


def _touching(radius: np.ndarray, x: np.ndarray, y: np.ndarray, width: float,
              periodic: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The touching pairs: gap below TOUCH (r_i + r_j), the C++ tolerance (measured: touching
    pairs are within 1e-14 of contact, the nearest non-touching ones 5e-5 away, so the count
    does not hang on it)."""
    i, j, dx, dy = _pairs(radius, x, y, width, periodic)
    d = radius[i] + radius[j]
    keep = np.hypot(dx, dy) - d < TOUCH * d
    return i[keep], j[keep], dx[keep], dy[keep]


def _holds(normals: list[tuple[float, float]]) -> bool:
    """Two of these contact normals (unit, from the contact to the disk's centre) hold a disk
    against gravity: up = la a + mu b with la, mu >= 0 (Cramer's rule on the 2x2 system)."""
    for k, (ax, ay) in enumerate(normals):
        for bx, by in normals[k + 1:]:
            det = ax * by - ay * bx
            if det == 0.0:
                continue
            la = (0.0 * by - 1.0 * bx) / det
            mu = (ax * 1.0 - ay * 0.0) / det
            if la >= 0.0 and mu >= 0.0:
                return True
    return False


@pytest.mark.parametrize("periodic", [False, True])
def test_random_deposit_does_not_overlap_and_stays_in_the_box(periodic: bool) -> None:
    """No pair overlaps by more than OVERLAP of r_i + r_j (the C++ check); every disk lies on
    or above the floor and inside the walls, or in [0, width) if periodic. "tiny" is 1e-12 r:
    a wall or floor contact is placed to a few ulps (measured: 5e-15 r)."""
    radius, _, x, y, width = _big(periodic, 1)
    i, j, dx, dy = _pairs(radius, x, y, width, periodic)
    d = radius[i] + radius[j]
    gap = (np.hypot(dx, dy) - d) / d
    assert i.size > radius.size       # the search found the network (about 2 pairs a disk)
    assert gap.min() >= -OVERLAP, (gap.min(), i[np.argmin(gap)], j[np.argmin(gap)])
    tiny = 1e-12 * radius
    assert np.all(y - radius >= -tiny)
    if periodic:
        assert np.all((x >= 0.0) & (x < width))
    else:
        assert np.all(x - radius >= -tiny) and np.all(x + radius <= width + tiny)


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("seed", [1, 2])
def test_every_disk_is_held_against_gravity(periodic: bool, seed: int) -> None:
    """Each disk touches the floor, or two of its supports hold it up: contacts with disks
    dropped before it (those below, which held it when it came to rest; the disks dropped
    later can only add support, so leaving them out makes the check stricter) and a side
    wall it touches. Generic radii make three exact contacts a coincidence, so a disk has at
    most two supports, and mean coordination at most 4."""
    radius, _, x, y, width = _big(periodic, seed)
    n = radius.size
    i, j, dx, dy = _touching(radius, x, y, width, periodic)
    length = np.hypot(dx, dy)
    normals: list[list[tuple[float, float]]] = [[] for _ in range(n)]
    for a, ux, uy, s in zip(j, dx, dy, length, strict=True):   # j > i: i supports j
        normals[a].append((float(-ux / s), float(-uy / s)))
    # touching the floor: placed at y = r to an ulp or two; a wall: as the C++ says, within
    # TOUCH of r_i + r_on (at most r_i + rmax)
    floor = np.abs(y - radius) < 1e-12 * radius
    wall_tol = TOUCH * (radius + radius.max())
    left = np.zeros(n, bool) if periodic else x - radius < wall_tol
    right = np.zeros(n, bool) if periodic else width - x - radius < wall_tol
    unheld, supports = [], np.zeros(n, int)
    for k in range(n):
        normal = list(normals[k])
        if left[k]:
            normal.append((1.0, 0.0))
        if right[k]:
            normal.append((-1.0, 0.0))
        supports[k] = len(normal) + int(floor[k])
        if not floor[k] and not _holds(normal):
            unheld.append((k, normal))
    assert not unheld, unheld[:3]
    assert supports.max() <= 2, np.flatnonzero(supports > 2)[:5]
    assert floor.sum() >= 0.5 * BIG["across"]     # the first layer: >= 20 of a 40 wide floor
    if not periodic:
        assert left.any() and right.any()         # the walls were met (and counted)


@pytest.mark.parametrize("periodic", [False, True])
def test_coordination_is_near_four(periodic: bool) -> None:
    """Mean number of touching disks per disk, below the top 3 rows-worth (3 mean diameters)
    of the deposit: each disk rests on 2 earlier ones and, on average, carries 2 later ones,
    so 4 in the bulk; floor and wall contacts (not counted) lower it a little (measured 3.91
    between walls, 3.96 periodic). 4.1 allows no disk with a third support to speak of, 3.5
    would mean one disk in eight short of a support."""
    radius, _, x, y, width = _big(periodic, 1)
    i, j, _, _ = _touching(radius, x, y, width, periodic)
    z = np.bincount(i, minlength=radius.size) + np.bincount(j, minlength=radius.size)
    r_mean = float(np.mean(radius))
    below = y < y.max() - 3 * 2.0 * r_mean
    assert below.sum() > 0.9 * radius.size
    assert 3.5 < z[below].mean() < 4.1, z[below].mean()


@pytest.mark.parametrize("periodic", [False, True])
def test_same_seed_same_deposit(periodic: bool) -> None:
    """The same seed draws the same radii and drops, and deposits them to the same bits;
    another seed gives another deposit."""
    radius, drop, x, y, width = _big(periodic, 1)
    scene = PackingScene(lattice="random", seed=1, periodic_across=periodic,
                         preparation="deposit", **BIG)
    r2, d2 = draw(scene)
    np.testing.assert_array_equal(r2, radius)
    np.testing.assert_array_equal(d2, drop)
    x2, y2 = deposit(r2, d2, float(width), periodic)
    np.testing.assert_array_equal(x2, x)
    np.testing.assert_array_equal(y2, y)
    _, _, x3, y3, _ = _big(periodic, 2)
    assert not np.array_equal(x3, x) and not np.array_equal(y3, y)
    assert abs(float(np.mean(y3)) - float(np.mean(y))) < 0.05 * float(np.mean(y))   # alike


# ---------------------------------------------------------------------------------------------
# 3. refusals
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("radius", "drop", "width", "periodic", "message"), [
    ([1.0, -1.0], [5.0, 6.0], 20.0, False, "every radius must be finite and > 0, got min -1.0"),
    ([1.0, 0.0], [5.0, 6.0], 20.0, True, "every radius must be finite and > 0, got min 0.0"),
    ([1.0, math.nan], [5.0, 6.0], 20.0, False, "every radius must be finite and > 0"),
    ([1.0, 1.0], [5.0, 0.5], 20.0, False, "sphere 2 is dropped at x = 0.5, outside [1.0, 19.0]"),
    ([1.0, 2.0], [5.0, 18.5], 20.0, False, "sphere 2 is dropped at x = 18.5, outside [2.0, 18.0]"),
    ([1.0], [20.0], 20.0, True, "sphere 1 is dropped at x = 20.0, outside [0.0, 20.0)"),
    ([1.0], [-0.1], 20.0, True, "sphere 1 is dropped at x = -0.1, outside [0.0, 20.0)"),
    ([1.0, 2.0], [3.0, 4.0], 8.0, False, "width 8.0 must exceed four of the largest radii (8.0)"),
    ([1.0], [1.5], 7.9, True, "width 7.9 must exceed eight of the largest radii (8.0)"),
    ([1.0, 1.0], [5.0, 6.0, 7.0], 20.0, False, "got shapes (2,) and (3,)"),
    ([[1.0, 1.0]], [[5.0, 6.0]], 20.0, False, "got shapes (1, 2) and (1, 2)"),
    ([], [], 20.0, False, "got shapes (0,) and (0,)"),
])
def test_deposit_refuses(radius: list, drop: list, width: float, periodic: bool,
                         message: str) -> None:
    """deposit() refuses bad input with a message that names the bad value."""
    with pytest.raises(ValueError, match=re.escape(message)):
        deposit(np.asarray(radius, float), np.asarray(drop, float), width, periodic)


def test_drop_points_at_the_ends_are_accepted() -> None:
    """The ranges are closed between walls ([r, width - r]) and half-open periodic ([0, width)):
    their ends are valid drops (the refusals above are not off by one)."""
    x, _ = _dep([1.0, 1.0], [1.0, 19.0], 20.0)
    assert list(x) == [1.0, 19.0]
    x, _ = _dep([1.0], [0.0], 20.0, periodic=True)
    assert list(x) == [0.0]


def test_scene_refuses_bad_preparations(tmp_path: Path) -> None:
    """An unknown preparation; a deposit of a lattice, or of a stored packing."""
    with pytest.raises(ValueError, match="unknown preparation 'shake'"):
        SCENE.with_(preparation="shake")
    with pytest.raises(ValueError, match="preparation 'deposit' makes a random packing.*"
                                         "got lattice 'hex'"):
        PackingScene(lattice="hex", across=5, rows=4, preparation="deposit")
    data = tmp_path / "two.data"
    data.write_text("spheres\n\n2 atoms\n1 atom types\n\n0 1 xlo xhi\n0 1 ylo yhi\n"
                    "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n"
                    "1 1 0.0095 8500 0.3 0.2 0\n2 1 0.0095 8500 0.7 0.2 0\n")
    assert PackingScene(packing=str(data)).lattice == "random"     # a valid stored packing
    with pytest.raises(ValueError, match=re.escape(f"and packing '{data}'")):
        PackingScene(packing=str(data), preparation="deposit")


def test_scene_dict_round_trip() -> None:
    """to_dict() of a deposit has preparation "deposit" and from_dict() gives the scene back;
    a compressed one stores no preparation key (as before the choice existed) and reads back
    as compress."""
    data = SCENE.to_dict()
    assert data["preparation"] == "deposit"
    assert PackingScene.from_dict(data) == SCENE
    assert PackingScene.from_dict(json.loads(json.dumps(data))) == SCENE
    compressed = SCENE.with_(preparation="compress")
    assert "preparation" not in compressed.to_dict()
    assert PackingScene.from_dict(compressed.to_dict()).preparation == "compress"
    assert PackingScene.from_dict(compressed.to_dict()) == compressed


# ---------------------------------------------------------------------------------------------
# 4. end to end (LAMMPS)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def prepared(tmp_path_factory: pytest.TempPathFactory) -> Deposition:
    """prepare() of SCENE: the deposit stored by inputs/packing_deposited.in."""
    report = prepare(SCENE, tmp_path_factory.mktemp("deposit-prepare") / "deposit.data")
    assert isinstance(report, Deposition)
    return report


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, PackingResult]:
    """run_packing() of SCENE (deposited, then hit by the bead pulse): its directory and
    result."""
    out = tmp_path_factory.mktemp("deposit-run")
    result = run_packing(SCENE, out)
    assert result is not None
    return out, result


@pytest.fixture(scope="module")
def ran(run: tuple[Path, PackingResult]) -> Path:
    """The directory of run_packing() of SCENE."""
    return run[0]


def _by_height(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.lexsort((x, y))


def test_prepare_stores_the_deposit(prepared: Deposition) -> None:
    """The stored packing is deposit()'s of radii (1 + GAP_REL) times the drawn ones (so that
    neighbours are GAP_REL apart), bead for bead, with the drawn radii: IDs are renumbered by
    position, so compare sorted by (y, x). 1e-12 relative: the centres travel as %.17g text
    (exact both ways) and the minimisation finds no force to move them (measured: equal to the
    bit); radii pass as diameters (a last-bit rounding, measured 3e-18 m)."""
    radius, drop = draw(SCENE)
    x, y = deposit(radius * (1.0 + GAP_REL), drop, box_width(SCENE), SCENE.periodic_across)
    stored = read_packing(prepared.path)
    assert stored.grains == radius.size == SCENE.grains
    a, b = _by_height(x, y), _by_height(stored.x, stored.y)
    np.testing.assert_allclose(stored.x[b], x[a], rtol=REL, atol=0.0)
    np.testing.assert_allclose(stored.y[b], y[a], rtol=REL, atol=0.0)
    np.testing.assert_allclose(stored.radius[b], radius[a], rtol=REL, atol=0.0)
    np.testing.assert_array_equal(np.sort(stored.ids), np.arange(1, radius.size + 1))
    assert stored.box[0] == 0.0 and stored.box[1] == pytest.approx(box_width(SCENE), rel=REL)


def test_prepare_reports_a_packing_at_rest(prepared: Deposition) -> None:
    """The report: no two spheres overlap (the deposit leaves neighbours GAP_REL (r_i + r_j)
    apart, 1e-12 m, which the %.17g centres keep to 1e-16 relative), checked by the input
    and again on the stored file, where every neighbour lies within 2 GAP_REL of touching;
    the height spans the deposit."""
    alpha_y = smallest_alpha_y(SCENE)
    assert prepared.alpha_y == alpha_y
    assert prepared.overlap_rest == 0.0
    stored = read_packing(prepared.path)
    _, overlaps = stored.overlaps()
    assert overlaps.size == 0
    centres = np.column_stack([stored.x, stored.y])
    pairs = cKDTree(centres).query_pairs(2.0 * stored.radius.max() * (1.0 + 1e-6),
                                         output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = stored.radius[i] + stored.radius[j]
    gap = np.hypot(*(centres[i] - centres[j]).T) - d
    touching = gap < 1e-6 * d
    assert touching.sum() >= stored.grains      # most spheres rest on two (measured z ~ 3.6)
    assert np.all(gap[touching] > 0.0) and np.all(gap[touching] < 2.0 * GAP_REL * d[touching])
    # the docstring says "height of the deposit's centres"; the input prints ly, the top of
    # the highest disk: either is between these
    assert stored.y.max() <= prepared.height <= float(np.max(stored.y + stored.radius)) * (1 + REL)
    assert prepared.wall_time > 0.0


def test_run_on_the_deposit(run: tuple[Path, PackingResult], prepared: Deposition) -> None:
    """run_packing() writes every file; it prepared the same packing prepare() does (bytes);
    the packing starts at rest (no kinetic energy, elastic energy of rounding overlaps) and
    the pulse's energy closes as in the other packing tests."""
    ran, result = run
    for name in RUN_FILES:
        assert (ran / name).is_file(), name
    assert (ran / "lammps" / "prepared.data").read_bytes() == prepared.path.read_bytes()
    report = json.loads((ran / "preparation.json").read_text())
    assert set(report) == DEPOSITION_KEYS and report["path"] == "prepared.data"
    assert report["height"] == prepared.height
    assert report["overlap_rest"] == prepared.overlap_rest
    summary = json.loads((ran / "summary.json").read_text())
    assert summary["scene"]["preparation"] == "deposit"
    assert summary["grains"] == SCENE.grains
    # the same closure bound as tests/test_packing_random.py's runs (measured 2e-6)
    assert summary["energy_closure"] < 1e-5
    stored = read_packing(ran / "packing.data")
    first = read_packing(prepared.path)
    np.testing.assert_array_equal(stored.x, first.x)
    np.testing.assert_array_equal(stored.y, first.y)
    thermo = result.thermo
    assert thermo["Step"][0] == 0 and thermo["c_ke"][0] == 0.0
    # stored elastic energy at step 0: measured 3e-33 J (overlaps of 1e-17 m); 1e-12 of the
    # pulse's work (0.038 J) would take overlaps of about 1e-7 R in every contact
    assert thermo["PotEng"][0] < 1e-12 * summary["work"]
    assert summary["work"] > 0.01      # the 2 kN pulse did work (measured 0.038 J)


def _cli(out: Path, mpi: int = 0) -> subprocess.CompletedProcess[str]:
    return random_packing_cli(SCENE, out, mpi)


def test_cli_preparation_deposit(tmp_path: Path, ran: Path) -> None:
    """``granwave packing ... --preparation deposit`` writes preparation.json with the
    Deposition's fields, and runs the same scene as run_packing (the same atoms.csv)."""
    proc = _cli(tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = json.loads((tmp_path / "preparation.json").read_text())
    assert set(report) == DEPOSITION_KEYS
    assert report["path"] == "prepared.data"
    assert 0.0 <= report["overlap_rest"] < REST * report["alpha_y"]
    assert report["height"] > 0.0 and report["wall_time"] > 0.0
    assert (tmp_path / "atoms.csv").read_bytes() == (ran / "atoms.csv").read_bytes()
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scene"]["preparation"] == "deposit"


@pytest.mark.mpi
def test_two_ranks_equal_serial(tmp_path: Path, ran: Path) -> None:
    """Under ``mpiexec -n 2`` the deposit is made on rank 0 alone: the same packing and the
    same atoms.csv, byte for byte, as the serial run (as tests/test_packing_random.py's
    two-rank test, by the CLI)."""
    proc = _cli(tmp_path, mpi=2)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert '"ranks": 2' in (tmp_path / "summary.json").read_text()
    for name in ("atoms.csv", "packing.data", "lammps/prepared.data"):
        assert (tmp_path / name).read_bytes() == (ran / name).read_bytes(), name


# ---------------------------------------------------------------------------------------------
# two cases found while writing these tests (both failed before the fix)
# ---------------------------------------------------------------------------------------------


def test_equal_disks_roll_off_an_equator_onto_a_touching_disk() -> None:
    """Equal disks (R = the default 4.7625 mm): A on the floor at a, B beside it at a + 2R, C
    in their cradle, D dropped on C's left side. D rolls to C's equator at (a - R,
    R + sqrt(3) R), exactly where it touches A, and falls from there: A's landing height may
    come out an ulp above D's (measured 1.7e-18 m), which fall() must still take as touching
    (it skipped A before, and D fell through it). D then rolls down A to the floor at a - 2R.
    Which a trips on it is rounding (a quarter of them did), so 40 are tried; the scene is
    one that failed at disk 4."""
    r = 4.7625e-3
    for a in [0.05, 0.06, 0.03, *np.linspace(5 * r, 25 * r, 37)]:
        x, y = _dep([r] * 4, [a, a + 0.3 * r, a + 0.9 * r, a + 0.7 * r], 40 * r)
        _close(x[3], a - 2 * r, r)
        _close(y[3], r, r)
    scene = PackingScene(lattice="random", across=6, rows=12, polydispersity=0.0, seed=17,
                         preparation="deposit")
    radius, drop = draw(scene)
    deposit(radius, drop, box_width(scene), False)


def test_narrow_periodic_boxes_are_refused() -> None:
    """A rolling disk meets spheres up to 2 r_i + r_on + r_m <= 4 rmax... from its support's
    centre, so in a period narrower than 8 rmax it could meet two images of one sphere, of
    which gw_deposit sees one (a disk rolled through the other: width 10 below, and
    across = 4, polydispersity 0.2 for 19 of seeds 1..40). Such periods are refused by
    deposit() and PackingScene; just wider ones deposit cleanly for every seed tried."""
    with pytest.raises(ValueError, match=r"width 10\.0 must exceed eight of the largest radii"):
        deposit(np.array([1.549, 1.5543, 1.0276]), np.array([2.8075, 7.7482, 9.9854]), 10.0,
                True)
    with pytest.raises(ValueError, match=r"periodic deposit is across = 4 .* 4\.8"):
        PackingScene(lattice="random", across=4, rows=12, polydispersity=0.2, seed=4,
                     periodic_across=True, preparation="deposit")
    for seed in range(1, 41):
        scene = PackingScene(lattice="random", across=5, rows=12, polydispersity=0.2,
                             seed=seed, periodic_across=True, preparation="deposit")
        radius, drop = draw(scene)
        x, y = deposit(radius, drop, box_width(scene), True)
        i, j, dx, dy = _pairs(radius, x, y, box_width(scene), True)
        d = radius[i] + radius[j]
        assert np.all(np.hypot(dx, dy) - d >= -OVERLAP * d), seed


def test_narrow_boxes_between_walls_are_refused() -> None:
    """Between walls a sphere must fit beside the largest one (width > 4 rmax, deposit()'s
    bound): the scene refuses a narrower box up front, before any preparation; the fuzzing
    that found it (1440 scenes: polydispersity 0-0.9, across 3-20, walls and periodic) then
    deposited every accepted scene."""
    with pytest.raises(ValueError, match=r"a deposit is across = 3 .* two of the largest "
                                         r"diameters, 2 \(1 \+ polydispersity\) = 3\.8"):
        PackingScene(lattice="random", across=3, rows=5, polydispersity=0.9,
                     preparation="deposit")
    scene = PackingScene(lattice="random", across=4, rows=5, polydispersity=0.9, seed=3,
                         preparation="deposit")
    radius, drop = draw(scene)
    deposit(radius * (1.0 + GAP_REL), drop, box_width(scene), False)
