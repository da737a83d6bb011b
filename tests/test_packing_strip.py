"""A plane wave across a periodic strip (issue 8, item 1): LAMMPS against the chain of rows.

A hexagonal or square strip, periodic across and pushed on all of row 0, is by symmetry a 1-D
chain of rows (granwave.packing.strip). The reference solver integrates that chain with the
exact geometry of the offset rows; LAMMPS' per-row alpha_max at dt = 5 ns must agree with it to
1e-4, and the small-strain mapping (alpha = Delta cos 30) must not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from granwave.chain.reference import ChainModel, RowGeometry, solve_chain
from granwave.packing import PackingResult, PackingScene, run_packing
from granwave.packing.strip import (
    check_strip,
    lattice_constant,
    row_alpha_max,
    row_of_atoms,
    solve_strip,
    strip_geometry,
)
from tests.conftest import BRASS

D = 2.0 * BRASS["R"]
ROWS = 20
ACROSS = 4
# long enough for the leading rows to peak and unload (hertz reaches row ~8, pag row ~6),
# short enough for a few seconds of per-step dumps
T_END = 40e-6
CASES = [(lattice, model) for lattice in ("hex", "square") for model in ("pag", "hertz")]


def strip_scene(lattice: str, model: str) -> PackingScene:
    # sample_every 1: a contact that never yielded (every hertz contact) reports its current
    # overlap, so its alpha_max is the largest over the dump's frames: every step here
    return PackingScene(lattice=lattice, periodic_across=True, across=ACROSS, rows=ROWS,
                        load="row", model=model, dt=5e-9, t_end=T_END, sample_every=1,
                        thermo_every=200)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], PackingResult]:
    """One LAMMPS run per lattice and model, shared by the tests below."""
    out: dict[tuple[str, str], PackingResult] = {}
    for lattice, model in CASES:
        result = run_packing(strip_scene(lattice, model),
                             tmp_path_factory.mktemp(f"strip_{lattice}_{model}"))
        assert result is not None
        out[lattice, model] = result
    return out


def test_row_geometry_exact_and_derivatives() -> None:
    """Overlap, slope and curvature of hexagonal rows against the plain formulas."""
    a = D * (1 + 1e-10)
    g = RowGeometry(s=a / 2, h=math.sqrt(3) / 2 * a, d=D, z=2)
    delta = np.array([0.0, 1e-6, 1e-4, 5e-4]) * D
    plain = D - np.hypot(g.s, g.h - delta)
    # the factored form and d - r differ by the rounding of d - r: ~1e-18 m on overlaps
    # >= 1e-10 m, far below this
    assert np.allclose(g.overlap(delta), plain, rtol=1e-9, atol=1e-17)
    assert abs(float(g.overlap(np.array(g.touch()))[()])) < 1e-20
    eps = 1e-9 * D
    x = np.array([1e-5, 3e-4]) * D
    slope_fd = (g.overlap(x + eps) - g.overlap(x - eps)) / (2 * eps)
    curv_fd = (g.slope(x + eps) - g.slope(x - eps)) / (2 * eps)
    # central differences over 1e-9 d: truncation ~1e-18, rounding ~1e-16 / 1e-9 ~ 1e-7
    assert np.allclose(g.slope(x), slope_fd, rtol=1e-6)
    assert np.allclose(g.curvature(x), curv_fd, rtol=1e-5)
    assert float(g.slope(np.array(0.0))) == pytest.approx(math.cos(math.pi / 6), rel=1e-12)
    small = RowGeometry(s=g.s, h=g.h, d=D, z=2, small_strain=True)
    # alpha = Delta cos 30 - gap (the gap a - d is known to the rounding of a, ~1e-18 m)
    assert np.allclose(small.overlap(delta), delta * math.sqrt(3) / 2 - 1e-10 * D,
                       rtol=1e-12, atol=1e-17)
    # and too large by s^2 Delta / (2 r0^3 cos 30) = Delta / (4 sqrt(3) d) relative, to
    # leading order (the next is ~(Delta/d)^2: 1e-5 of the 1.4e-3 at Delta = 1e-2 d)
    big = np.array([1e-2 * D])
    excess = small.overlap(big)[0] / g.overlap(big)[0] - 1
    assert excess == pytest.approx(1e-2 / (4 * math.sqrt(3)), rel=2e-2)


def test_square_rows_are_the_chain() -> None:
    """Rows with s = 0 and z = 1 integrate the same chain as the overlap coordinates."""
    scene = strip_scene("square", "pag")
    ref = solve_strip(scene, t_end=30e-6, rtol=1e-12)
    model = ref.model
    gap = lattice_constant(scene) - D
    chain = solve_chain(ChainModel(masses=model.masses, rstar=model.rstar, law=model.law,
                                   P=model.P, T=model.T, gap=gap), 30e-6, rtol=1e-12)
    am, am_chain = ref.alpha_max[-1], chain.alpha_max[-1]
    k = am_chain > 1e-3 * am_chain.max()
    assert k.sum() >= 4
    # two integrations of one ODE in different variables at rtol 1e-12: measured <= 2.3e-10
    # (2.6e-7 at rtol 1e-10 on the row at 7e-3 of the largest: the integrators' errors)
    assert np.max(np.abs(am[k] / am_chain[k] - 1)) < 1e-8


def test_hertz_strip_reference_conserves_energy() -> None:
    """z F(alpha) c is the force of the potential z U(alpha(Delta)): the balance closes."""
    ref = solve_strip(strip_scene("hex", "hertz"), t_end=30e-6)
    assert np.all(ref.dissipated() == 0.0)
    # measured 1.5e-10 at rtol 1e-10 (the integrator's error); a force not derived from the
    # overlap (the angle frozen, z F cos 30, on the exact overlap) misses by 1.9e-3
    assert ref.energy_closure() < 1e-8


def test_strip_needs_a_periodic_row_load() -> None:
    with pytest.raises(ValueError, match="periodic_across=True"):
        check_strip(PackingScene(lattice="hex", across=4, rows=5, load="row"))
    with pytest.raises(ValueError, match="load 'row'"):
        check_strip(PackingScene(lattice="hex", periodic_across=True, across=4, rows=5))


@pytest.mark.parametrize(("lattice", "model"), CASES)
def test_strip_agrees_with_the_chain_of_rows(
    runs: dict[tuple[str, str], PackingResult], lattice: str, model: str
) -> None:
    """Per-row alpha_max of LAMMPS at 5 ns: symmetric across, and the reference's to 1e-4."""
    result = runs[lattice, model]
    scene = result.scene
    g = strip_geometry(scene)
    # the input's lattice is the geometry's: rows h apart, row n offset by n s (mod a)
    a = lattice_constant(scene)
    rows = row_of_atoms(scene, result.atoms["y"])
    x = result.atoms["x"]
    offset = np.mod(x - rows * g.s + 0.25 * a, a) - 0.25 * a
    assert np.max(np.abs(offset)) < 1e-12 * a       # positions carry ~1e-18 m rounding
    assert np.bincount(rows).tolist() == [ACROSS] * ROWS

    lammps = row_alpha_max(result)
    ref = solve_strip(scene)
    expected = ref.alpha_max[-1]
    compared = expected > 1e-2 * expected.max()      # rows the wave has reached
    # the leading rows have peaked and unloaded by t_end
    turned = ref.alpha[-1] < (1 - 1e-3) * expected
    assert compared.sum() >= 4 and (compared & turned).sum() >= 2
    # symmetry: every contact between two rows the same (z * across of them, all listed),
    # to the rounding of positions ~1e-2 m (1e-18 m; allowed 1e-16 m = 1e-14 d). Measured:
    # identical on these rows; ~1e-18 m apart on rows the front has barely touched
    listed = lammps[compared]
    assert np.all(listed > 0)
    assert np.max(listed.max(axis=1) - listed.min(axis=1)) <= 1e-14 * D
    err = np.abs(lammps[compared, 0] / expected[compared] - 1)
    # measured <= 3.9e-7 (hex), 2.6e-6 (square pag, on its front row): velocity Verlet at
    # 5 ns and the printed law's jumps (per-step sampling of hertz peaks: ~1e-7); the issue
    # asks for 1e-4
    assert err.max() <= 1e-4
    if lattice == "hex":
        small = solve_strip(scene, small_strain=True).alpha_max[-1]
        unloaded = compared & turned
        miss = np.abs(lammps[compared, 0] / small[compared] - 1)
        miss_unloaded = np.abs(lammps[unloaded, 0] / small[unloaded] - 1)
        # the small-strain mapping is off by ~alpha/d (alpha ~2e-2 d at row 0): measured up
        # to 2.6e-4 (pag) and 8.8e-4 (hertz) on the rows that have unloaded, and 2e-2, 4e-2
        # at the front, whose arrival it shifts; LAMMPS sees the exact geometry
        assert miss_unloaded.max() > 1e-4
        assert miss.max() > 1e-2
        assert miss.max() > 1e4 * err.max()
