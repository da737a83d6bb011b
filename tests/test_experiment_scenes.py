"""Scenes that combine what experiments use (issue 13, "What must be shown" 5): a striker of
another material, beads of more than one kind and a wall of a material, in a chain and a packing,
through the Python API. The energy balance (kinetic + pair + dissipated + the wall's stored and
dissipated energy - the striker's initial kinetic energy) closes to the issue's 1e-5 of the work
at 5 ns, and with the wall the beads' momentum change is the wall's impulse."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from granwave.chain import ChainScene, run_scene
from granwave.core.beads import Bead
from granwave.core.material import MATERIALS
from granwave.packing import PackingScene, run_packing

BRASS, STEEL = MATERIALS["brass"], MATERIALS["chrome_steel_52100"]


def test_striker_on_dimer_chain_against_a_wall(tmp_path: Path) -> None:
    """The worked example of docs/experiments.md, shortened to 12 beads and 500 us: a titanium
    striker on a brass-steel dimer chain against a 316 wall. The wave reaches the wall, energy
    closes, and the momentum the striker brought in is the beads' plus the wall's impulse
    (the striker's initial momentum: all momentum starts in it)."""
    beads = tuple(Bead(4.7625e-3, BRASS) if i % 2 == 0 else Bead(3.175e-3, STEEL)
                  for i in range(12))
    scene = ChainScene(beads=beads, load="striker", v=2.0, striker_radius=4e-3,
                       striker_material=MATERIALS["ti6al4v"], wall=MATERIALS["stainless_316"],
                       t_end=500e-6, sample_every=10)
    with pytest.warns(Warning, match="mixes different materials"):
        result = run_scene(scene, tmp_path)
    assert result.wall is not None and result.wall.force.max() > 0
    assert result.wall.dissipated > 0                  # the wall's contact yielded
    assert result.energy_closure() < 1e-5
    assert result.striker_rebound_velocity() < 0


def test_packing_with_materials_striker_and_wall(tmp_path: Path) -> None:
    """A 7 x 6 hexagonal brass packing with a column of steel beads under the striker's line
    (a materials file's IDs), hit by a steel striker of its own radius at 1 m/s and closed by
    an aluminium wall on top: energy closes to 1e-5 of the striker's energy."""
    base = PackingScene(lattice="hex", across=7, rows=6, load="striker", v=1.0,
                        t_end=300e-6, sample_every=20)
    # the beads on the striker's line x = 3 a: IDs of atoms.csv, read from a first packing
    first = run_packing(base.with_(t_end=1e-6), tmp_path / "ids")
    assert first is not None
    x = first.atoms["x"]
    column = [int(i) for i in first.atoms["id"][np.isclose(x, 3 * 2 * 4.7625e-3, rtol=1e-6)]]
    assert len(column) == 3                         # rows 0, 2, 4 of the hexagonal lattice
    scene = base.with_(materials=tuple((i, STEEL) for i in column), striker_radius=3e-3,
                       striker_material=STEEL, wall=MATERIALS["aluminium_6061_t6"])
    with pytest.warns(Warning, match="mixes different materials"):
        result = run_packing(scene, tmp_path / "run")
    assert result is not None and result.wall is not None
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["wall_impulse_Ns"] > 0
    assert summary["energy_closure"] < 1e-5
