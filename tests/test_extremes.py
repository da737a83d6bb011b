"""Stability at the extremes of the inputs: far below yield, strong and weak materials, unequal
and graded radii. Every run must close its energy balance and stay finite."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granwave.chain import ChainResult, run_scene
from granwave.chain.scene import ChainScene
from granwave.core.law import ContactLaw
from granwave.core.material import Material


def finite(result: ChainResult) -> None:
    """No NaN or infinity anywhere in the results."""
    assert np.all(np.isfinite(result.forces))
    for key, values in result.thermo.items():
        assert np.all(np.isfinite(values)), key


def test_far_below_yield_pag_is_hertz(tmp_path: Path) -> None:
    """A 2 N pulse never yields the brass contacts (F_y = 5.0 N): pag and thornton give the
    Hertz chain's peak forces and dissipate nothing."""
    law = ContactLaw("pag", 115e9, 0.3, 550e6)
    assert law.force_y(4.7625e-3 / 2) > 2.0 * 2  # margin: contact forces stay below ~P
    runs = {m: run_scene(ChainScene(n_beads=30, P=2.0, t_end=300e-6, model=m), tmp_path / m)
            for m in ("hertz", "pag", "thornton")}
    hertz = runs["hertz"].peak_forces()
    assert hertz.max() < law.force_y(4.7625e-3 / 2)
    for model in ("pag", "thornton"):
        finite(runs[model])
        # the Hertz branch of the plastic laws is the same formula evaluated in another order:
        # agreement to rounding (measured: identical to the 12 digits written)
        assert runs[model].peak_forces() == pytest.approx(hertz, rel=1e-11, abs=1e-30)
        assert runs[model].thermo["v_dissipated"][-1] == 0.0


@pytest.mark.parametrize("sigma_y", [400e6, 1500e6])
def test_yield_strength_range(tmp_path: Path, sigma_y: float) -> None:
    """The paper's fitted range of yield strengths: closure within 1e-5, finite, dissipative."""
    scene = ChainScene(n_beads=40, t_end=80e-6, material=Material(sigma_y=sigma_y))
    result = run_scene(scene, tmp_path)
    finite(result)
    # same bound as the chain test (Verlet error ~4e-6 early in the pulse)
    assert result.energy_closure() < 1e-5
    assert result.thermo["v_dissipated"][-1] > 0.1 * result.thermo["v_work"][-1]


@pytest.mark.parametrize(
    "changes",
    [
        {"profile": "alternating", "radius2": 4 * 4.7625e-3},
        {"profile": "alternating", "radius2": 4.7625e-3 / 4},
        {"profile": "tapered", "taper": 0.9},  # radius ratio 0.9^19 = 0.135 along the chain
        {"profile": "tapered", "taper": 1.05},
    ],
)
def test_unequal_radii(tmp_path: Path, changes: dict[str, object]) -> None:
    """Radius ratios up to 4 between neighbours, and graded chains: finite, closed, dissipative."""
    scene = ChainScene(n_beads=20, t_end=60e-6, **changes)  # type: ignore[arg-type]
    result = run_scene(scene, tmp_path)
    finite(result)
    assert result.energy_closure() < 1e-5
    assert result.peak_forces()[0] > 0.0
    assert result.thermo["v_dissipated"][-1] > 0.0
