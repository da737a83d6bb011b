"""Energy balance of packings (issue 8, item 5): kinetic + pe + dissipated = work at 5 ns.

Every scene kind on a small packing: hex and square lattices; a half-sine on one bead along +y
and at 30 degrees, on all of row 0, or a striker; pag (yielding) and hertz; free and periodic
sides. The runs are long enough for the wave to reach the sides and (periodic) cross them.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from granwave.packing import PackingResult, PackingScene, run_packing

# (load, direction in degrees from +x)
LOADS = [("bead", 90.0), ("bead", 30.0), ("row", 90.0), ("striker", 90.0)]
CASES = list(itertools.product(("hex", "square"), LOADS, ("pag", "hertz"), (False, True)))


def scene_of(lattice: str, load: tuple[str, float], model: str, periodic: bool) -> PackingScene:
    kind, direction = load
    # a 2 m/s brass striker yields its contacts (pag); the pulses are the default 20 kN, 10 us
    extra = {"v": 2.0} if kind == "striker" else {}
    return PackingScene(lattice=lattice, across=5, rows=7, periodic_across=periodic, load=kind,
                        direction=direction, model=model, dt=5e-9, t_end=100e-6,
                        sample_every=200, thermo_every=50, **extra)


def touches_the_sides(result: PackingResult) -> bool:
    """Whether a contact of a bead of the first or last column carried force."""
    x, ids = result.atoms["x"], result.atoms["id"].astype(int)
    tol = 0.25 * result.scene.radius
    side = set(ids[(x < x.min() + tol) | (x > x.max() - tol)].tolist())
    pairs = result.contacts.pairs[result.carried_force()]
    return any(int(i) in side or int(j) in side for i, j in pairs)


def crosses_the_boundary(result: PackingResult) -> bool:
    """Whether a contact between beads on opposite sides (a periodic one) carried force."""
    x = dict(zip(result.atoms["id"].astype(int).tolist(), result.atoms["x"].tolist(),
                 strict=True))
    d = 2.0 * result.scene.radius
    pairs = result.contacts.pairs[result.carried_force()]
    return any(abs(x.get(int(i), np.nan) - x.get(int(j), np.nan)) > 2.0 * d
               for i, j in pairs)


@pytest.mark.parametrize(("lattice", "load", "model", "periodic"), CASES,
                         ids=[f"{c[0]}-{c[1][0]}{c[1][1]:g}-{c[2]}-{'periodic' if c[3] else 'free'}"
                              for c in CASES])
def test_energy_closes(tmp_path: Path, lattice: str, load: tuple[str, float], model: str,
                       periodic: bool) -> None:
    result = run_packing(scene_of(lattice, load, model, periodic), tmp_path)
    assert result is not None
    th = {k: np.asarray(v) for k, v in result.thermo.items()}
    assert th["v_work"].size > 2000 / 50          # the balance is checked every 50 steps
    assert th["v_work"][-1] > 0
    dissipated = th["v_dissipated"][-1] / th["v_work"][-1]
    if model == "hertz":
        assert dissipated == 0.0
    else:
        assert dissipated > 0.3                   # the contacts yielded (measured 0.5-0.9)
    # the wave reaches the sides (measured: side contacts carry 17-67 % of the largest peak
    # force) and acts across a periodic boundary, wherever it spreads sideways: in a hex
    # lattice, or pushed obliquely (a square lattice pushed along +y moves its columns alone,
    # its in-row neighbours never touching)
    spreads = lattice == "hex" or load[1] != 90.0
    assert touches_the_sides(result) == (spreads or load[0] == "row")
    assert crosses_the_boundary(result) == (periodic and spreads)
    # measured <= 2.6e-6 (pag), 1.7e-7 (hertz): velocity Verlet's energy error at 5 ns, largest
    # while the pulse loads; the issue asks for 1e-5
    assert result.energy_closure() <= 1e-5
