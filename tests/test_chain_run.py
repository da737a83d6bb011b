"""The chain scene and its in-process run (``granwave.chain.run``): validation before LAMMPS
starts, and agreement with lmp."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from granwave.chain.run import contact_positions, run_scene
from granwave.chain.scene import ChainScene
from granwave.core.alerts import CoarsePulseWarning, OscillationWarning, PulseStepsWarning
from granwave.core.dumps import read_local
from granwave.core.material import Material
from tests.conftest import INPUTS, run_lmp


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"n_beads": 1}, "n_beads must be an integer >= 2"),
        ({"T": 0.0}, "pulse duration T must be > 0"),
        ({"T": -1e-6}, "pulse duration T must be > 0"),
        ({"radius": -1e-3}, "radius must be > 0"),
        ({"radius2": -1e-3, "profile": "alternating"}, "radius2 must be > 0"),
        ({"model": "hooke"}, "unknown model 'hooke'"),
        ({"profile": "random"}, "unknown profile"),
        ({"profile": "tapered", "taper": 1.0}, "taper must be > 0 and not 1"),
        ({"P": 20e3, "impulse": 1.0}, "contradictory load"),
        ({"P": None, "impulse": None}, "give the load as P"),
        ({"P": -5.0}, "amplitude P must be > 0"),
        ({"dt": 0.0}, "time step dt must be > 0"),
        ({"sample_every": -1}, "sample_every must be an integer >= 0"),
    ],
)
def test_bad_scene(changes: dict[str, object], message: str) -> None:
    """Each bad scene raises ValueError naming the value, before any LAMMPS work."""
    with pytest.raises(ValueError, match=message):
        ChainScene(**changes)  # type: ignore[arg-type]


def test_bad_material() -> None:
    with pytest.raises(ValueError, match="Poisson's ratio nu must be in"):
        Material(nu=0.5)


def test_load_from_impulse() -> None:
    """Impulse and T define P = pi I / (2 T); a consistent P and impulse are accepted."""
    scene = ChainScene(P=None, impulse=0.127, T=10e-6)
    assert scene.amplitude == pytest.approx(math.pi * 0.127 / 2e-5, rel=1e-15)
    both = ChainScene(P=20e3, impulse=2 * 20e3 * 10e-6 / math.pi, T=10e-6)
    assert both.total_impulse == pytest.approx(both.impulse, rel=1e-12)


def test_round_trip() -> None:
    scene = ChainScene(n_beads=7, profile="tapered", taper=0.9, material=Material(sigma_y=800e6))
    assert ChainScene.from_dict(scene.to_dict()) == scene


def test_contact_positions() -> None:
    """Contact points of a just-touching chain from the radii."""
    x = contact_positions([1.0, 2.0, 0.5])
    # centres 0, 3, 5.5; contact k sits at the right surface of bead k
    assert x.tolist() == [1.0, 5.0]


def test_in_process_run_matches_lmp(tmp_path: Path) -> None:
    """The in-process run (in chunks) gives the peak forces of ``lmp -in chain.in``."""
    scene = ChainScene(n_beads=30, t_end=60e-6, sample_every=20, thermo_every=1000)
    result = run_scene(scene, tmp_path / "in_process", chunks=7)
    direct = tmp_path / "direct"
    direct.mkdir()
    proc = run_lmp(INPUTS / "chain.in", scene.variables(str(direct)), cwd=direct)
    assert proc.returncode == 0, proc.stdout[-2000:]
    peak = np.zeros(scene.n_beads - 1)
    for frame in read_local(direct / "contacts.dump"):
        if frame.data.size:
            k = np.minimum(frame.column("c_pid[1]"), frame.column("c_pid[2]")).astype(int) - 1
            np.maximum.at(peak, k, frame.column("c_contact[3]"))
    # chunked runs continue the same trajectory (run ... start/stop, pre no): identical within
    # the 12 significant digits written to the dump
    assert result.peak_forces() == pytest.approx(peak, rel=1e-11)
    assert result.energy_closure() < 1e-5
    assert result.dissipated.sum() == pytest.approx(result.thermo["v_dissipated"][-1], rel=1e-9)
    # in 60 us the plastic front has passed 7 contacts (measured) and no more than ~15
    reached = result.reached()
    assert reached[:6].all() and not reached[15:].any()
    # it moves at a few hundred m/s to ~1.3 km/s (brass, 20 kN): finite and positive
    v = result.leading_velocity()[:5]
    assert np.all((v > 100.0) & (v < 3000.0))


def test_unresolved_pulse_warns() -> None:
    """A time step that leaves fewer than 20 steps per pulse is flagged when the scene is made."""
    with pytest.warns(CoarsePulseWarning, match="resolves the pulse T = 1e-05 s with only 10 st"):
        ChainScene(T=10e-6, dt=1e-6)


def test_target_error_picks_the_time_step() -> None:
    """A scene with a target accuracy takes its step from granwave.core.timestep (the study's rule):
    for the paper's 10 us pulse at 1e-3 that is more than 15x the paper's 5 ns (89 ns)."""
    from granwave.core.timestep import suggest_timestep

    scene = ChainScene(target_error=1e-3)
    assert scene.dt == suggest_timestep(scene.impact_load(), 1e-3)
    assert scene.dt >= 15 * 5e-9
    assert ChainScene().dt == 5e-9  # no target: the paper's step
    assert ChainScene.from_dict(scene.to_dict()) == scene
    with pytest.raises(ValueError, match="contradictory time step"):
        ChainScene(target_error=1e-3, dt=5e-9)
    # the rule's step has 9 significant digits, so bits below them cannot move it
    assert float(f"{scene.dt:.9g}") == scene.dt
    # a step stored by a build whose rule gave it unrounded (or a few ulp apart) is read back
    # as stored; one 1e-6 apart is another step
    stored = math.nextafter(math.nextafter(scene.dt * (1 + 5e-9), 1.0), 1.0)
    assert ChainScene(target_error=1e-3, dt=stored).dt == stored
    with pytest.raises(ValueError, match="contradictory time step"):
        ChainScene(target_error=1e-3, dt=scene.dt * (1 + 1e-6))
    with pytest.raises(ValueError, match="target_error must be in"):
        ChainScene(target_error=2.0)


def test_lammps_warnings_reach_python(tmp_path: Path) -> None:
    """A contact too stiff for the step warns in LAMMPS' log; the in-process run passes it on,
    as the category its C++ text names (granwave_warnings.h)."""
    scene = ChainScene(n_beads=10, model="hertz", dt=2e-6, T=60e-6, t_end=200e-6,
                       sample_every=5, thermo_every=10)
    with pytest.warns(OscillationWarning, match="LAMMPS WARNING: Pair gran/ep: the contact"):
        run_scene(scene, tmp_path)


def test_rule_steps_are_not_flagged(tmp_path: Path) -> None:
    """At the step the rule chose for target_error, neither the scene nor LAMMPS' fix halfsine
    warns about a coarsely resolved pulse (the rule accounted for it); at the same step given
    as dt, both do."""
    import warnings as w  # noqa: PLC0415

    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        auto = ChainScene(n_beads=10, P=500e3, T=0.2e-6, target_error=1e-3, t_end=5e-6,
                          sample_every=5)
        run_scene(auto, tmp_path / "auto")
    assert auto.T / auto.dt < 20                                     # few steps per pulse
    flagged = [c for c in caught if issubclass(c.category, (CoarsePulseWarning,
                                                             PulseStepsWarning))]
    assert not flagged
    with pytest.warns(CoarsePulseWarning, match="for a chosen peak-force accuracy give"):
        given = ChainScene(n_beads=10, P=500e3, T=0.2e-6, dt=auto.dt, t_end=5e-6,
                           sample_every=5)
    with pytest.warns(PulseStepsWarning, match="LAMMPS WARNING: Fix halfsine: the pulse lasts"):
        run_scene(given, tmp_path / "given")


def test_lammps_warning_categories() -> None:
    """Each plugin warning Python knows is recognised by the start of its message (the C++
    text), anything else is a plain LammpsWarning."""
    from granwave.core.alerts import LammpsWarning, category_of  # noqa: PLC0415
    from granwave.core.law import WARNING_TEXTS  # noqa: PLC0415

    assert category_of(WARNING_TEXTS["pulse_steps"] + " 10 time steps") is PulseStepsWarning
    assert category_of(WARNING_TEXTS["oscillation"] + " 3 and 4") is OscillationWarning
    assert category_of("Pair gran/ep: overlap alpha/R* = 0.25") is LammpsWarning
