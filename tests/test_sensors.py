"""Sensor beads (issue 13, item 5): ``--sensors`` and ``sensors.csv``.

Chains: a piezo disc in a bead reads the mean of its two contact forces; checked against the
chain's own per-contact samples and, independently, against the net forces fx of a per-atom
dump (the bead's net force F_left - F_right is m a, not the sensor's mean). Packings: an
accelerometer reads m a = fx, fy; checked against an independent all-atom dump of the same run
and, through Newton's third law, against the pulse."""

from __future__ import annotations

import csv
import json
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.chain.scene import ChainScene
from granwave.cli import main
from granwave.core.checkpoint import Checkpointing
from granwave.core.contacts import ContactIndex
from granwave.core.dumps import contact_values, read_atoms, read_local
from granwave.packing import PackingScene, run_packing
from tests.conftest import INPUTS

EVERY = 20


def read_sensors(path: Path) -> tuple[list[str], np.ndarray]:
    """sensors.csv -> (header, rows as floats)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.asarray(rows[1:], dtype=np.float64)


def atom_frames(path: Path, columns: tuple[str, ...]) -> dict[int, np.ndarray]:
    """{step: rows [id, columns...] sorted by id} of a per-atom dump."""
    out = {}
    for frame in read_atoms(path):
        data = np.column_stack([frame.column(c) for c in ("id", *columns)])
        out[frame.step] = data[np.argsort(data[:, 0])]
    return out


@pytest.fixture(scope="module")
def chain_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, ChainScene]:
    """``granwave chain --sensors 2,4,8`` on an 8-bead pag chain for 30 us (6000 steps)."""
    out = tmp_path_factory.mktemp("chain")
    assert main(["chain", "--beads", "8", "--t-end", "30e-6", "--sample-every", str(EVERY),
                 "--sensors", "2,4,8", "--out", str(out)]) == 0
    scene = ChainScene.from_dict(json.loads((out / "summary.json").read_text())["scene"])
    return out, scene


def test_chain_sensors_are_the_mean_of_the_contact_forces(
        chain_run: tuple[Path, ChainScene], lammps_factory: Callable[..., Any],
        tmp_path: Path) -> None:
    """sensors.csv's bead_k is (F_(k-1,k) + F_(k,k+1)) / 2 (bead N: F_(N-1,N) / 2, its free
    face carrying nothing), at every sample.

    The same scene is run again in-process with a per-atom dump of fx at the same steps
    (LAMMPS is deterministic: the same trajectory). Against its per-contact dump, the values
    are the same %.12g numbers, halved and summed: 1e-15 of the peak force. Against fx alone
    (an independent route): on a chain the contact forces follow from the net forces,
    F_(k,k+1) = sum_(j>k) fx_j, so the sensor is sum_(j>k) fx_j + fx_k / 2; fx is written to 12
    digits and at most 8 are summed: 1e-10 of the peak force."""
    out, scene = chain_run
    header, rows = read_sensors(out / "sensors.csv")
    assert header == ["time_s", "bead_2", "bead_4", "bead_8"]
    n = scene.n_beads
    assert len(rows) == scene.steps // EVERY + 1
    np.testing.assert_allclose(rows[:, 0], np.arange(len(rows)) * EVERY * scene.dt, rtol=1e-12)

    work = tmp_path / "again"
    work.mkdir()
    lmp = lammps_factory(**scene.variables(str(work)), atoms_every=EVERY)
    lmp.file(str(INPUTS / "chain.in"))
    index = ContactIndex.chain(n)
    forces = {}
    for frame in read_local(work / "contacts.dump"):
        f = np.zeros(n - 1)
        cols, values = contact_values(frame, index, "force")
        f[cols] = values
        forces[frame.step] = f
    fx = atom_frames(work / "atoms.dump", ("fx",))
    steps = sorted(forces)
    assert steps == sorted(fx) and len(steps) == len(rows)
    peak = np.max(np.abs(rows[:, 1:]))
    assert peak > 100.0                        # the pulse reached the sensors
    for k, col in ((2, 1), (4, 2), (8, 3)):
        contact = np.array([forces[s][k - 2] + (forces[s][k - 1] if k < n else 0.0)
                            for s in steps]) / 2
        np.testing.assert_allclose(rows[:, col], contact, rtol=0, atol=1e-15 * peak)
        net = np.array([fx[s][:, 1] for s in steps])          # (samples, beads), by id
        from_fx = net[:, k:].sum(axis=1) + net[:, k - 1] / 2
        np.testing.assert_allclose(rows[:, col], from_fx, rtol=0, atol=1e-10 * peak)
    # the sensor is not the net force: bead 2's fx is F_12 - F_23, its sensor their mean
    net2 = np.array([fx[s][1, 1] for s in steps])
    assert np.max(np.abs(rows[:, 1] - net2)) > 0.1 * peak


@pytest.mark.parametrize(("sensors", "message"), [
    ("1", "no sensor bead 1 (bead 1 is loaded by the pulse"),
    ("3,9", "no sensor bead 9 (the chain has beads 1..8); sensor beads are 2..8"),
])
def test_chain_sensor_ids_are_checked(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      sensors: str, message: str) -> None:
    """An ID no chain bead can read is refused by name, with the range, before any run."""
    with pytest.raises(SystemExit):
        main(["chain", "--beads", "8", "--sensors", sensors, "--out", str(tmp_path / "o")])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_striker_chain_refuses_the_striker_as_a_sensor(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["chain", "--beads", "8", "--load", "striker", "--v", "0.1", "--sensors", "9",
              "--out", str(tmp_path / "o")])
    assert "no sensor bead 9 (atom 9 is the striker, not a bead)" in capsys.readouterr().err


@pytest.mark.parametrize("text", ["", "2,,3", "2,x", "0", "-1", "2.5", "3,3"])
def test_malformed_sensor_lists_are_refused(capsys: pytest.CaptureFixture[str],
                                            text: str) -> None:
    """Not a list of distinct positive integers: refused by argparse, the list quoted."""
    with pytest.raises(SystemExit):
        main(["chain", "--sensors", text, "--out", "/nonexistent/never"])
    err = capsys.readouterr().err
    assert "--sensors" in err and repr(text) in err


def test_packing_sensors_are_the_net_force(lammps_factory: Callable[..., Any],
                                           tmp_path: Path) -> None:
    """A 5 x 5 hex packing hit on its bottom bead (+y): sensors.csv's fx_ID, fy_ID are the fx,
    fy LAMMPS holds for that atom, pulse included.

    The run is repeated in-process with an all-atom dump of fx fy at the same steps (17
    digits, as sensors.dump): equal to 1e-15 of the peak. Newton's third law: the pair forces
    cancel in the sum over all atoms, which is then the pulse fix halfsine adds, the mean of
    P sin(pi t / T) over [t - dt/2, t + dt/2] (from 0 at step 0; the pulse 0 after T)
    (docs/fix_halfsine.md); the rounding of ~100
    pair forces of up to ~P leaves ~1e-12 of P. The sum being the pulse shows the dump sees
    fix halfsine's force."""
    scene = PackingScene(lattice="hex", across=5, rows=5, load="bead", P=2e3, T=10e-6,
                         t_end=20e-6, sample_every=EVERY)
    # the loaded bead (the middle of row 0: atom 7, the IDs run up the columns) and one inside
    load_id = 7
    result = run_packing(scene, tmp_path / "run", sensors=(load_id, 12))
    assert result is not None
    (load0,) = list(read_atoms(tmp_path / "run" / "lammps" / "load0.dump"))
    assert load0.column("id")[load0.column("v_isloaded") == 1].tolist() == [load_id]
    header, rows = read_sensors(tmp_path / "run" / "sensors.csv")
    assert header == ["time_s", f"fx_{load_id}", f"fy_{load_id}", "fx_12", "fy_12"]
    assert len(rows) == scene.steps // EVERY + 1
    # the result carries what the file holds (the figure is drawn from it), bit for bit
    assert result.sensors is not None and result.sensors[0] == header[1:]
    assert result.sensors[1].tobytes() == rows[:, 1:].tobytes()

    again = tmp_path / "again"
    again.mkdir()
    lmp = lammps_factory(**scene.variables(str(again)), run="no")
    lmp.file(str(INPUTS / "packing.in"))
    lmp.command(f"dump every all custom {EVERY} {again}/every.dump id fx fy")
    lmp.command("dump_modify every sort id format float %.17g")
    lmp.command(f"run {scene.steps}")
    frames = atom_frames(again / "every.dump", ("fx", "fy"))
    steps = sorted(frames)
    assert len(steps) == len(rows)
    peak = np.max(np.abs(rows[:, 1:]))
    assert peak > 100.0
    ids = frames[steps[0]][:, 0].astype(int).tolist()
    for col, (atom, axis) in enumerate([(load_id, 1), (load_id, 2), (12, 1), (12, 2)], 1):
        lammps = np.array([frames[s][ids.index(atom), axis] for s in steps])
        np.testing.assert_allclose(rows[:, col], lammps, rtol=0, atol=1e-15 * peak)

    dt, T, P = scene.dt, scene.T, scene.P
    for s in steps:
        start, end = max(s * dt - dt / 2, 0.0), s * dt + dt / 2
        a, b = start, min(end, T)
        pulse = (P * T / math.pi * (math.cos(math.pi * a / T) - math.cos(math.pi * b / T))
                 / (end - start) if b > a else 0.0)
        total = frames[s][:, 1:].sum(axis=0)
        assert abs(total[0]) < 1e-12 * P
        assert abs(total[1] - pulse) < 1e-12 * P, (s, total[1], pulse)


def test_packing_cli_draws_the_sensors(tmp_path: Path) -> None:
    """``granwave packing --sensors``: sensors.csv and its figure, drawn from the run's result
    (the readings the file holds)."""
    out = tmp_path / "o"
    assert main(["packing", "--lattice", "hex", "--across", "5", "--rows", "5", "--load",
                 "bead", "--t-end", "4e-6", "--sensors", "7,12", "--out", str(out)]) == 0
    header, rows = read_sensors(out / "sensors.csv")
    assert header == ["time_s", "fx_7", "fy_7", "fx_12", "fy_12"] and len(rows) > 2
    assert (out / "sensors.png").stat().st_size > 10_000


def test_packing_sensor_ids_are_checked(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    """A packing sensor that is not a bead is refused by name, with the range, before work."""
    with pytest.raises(SystemExit):
        main(["packing", "--lattice", "hex", "--across", "5", "--rows", "5", "--load", "bead",
              "--t-end", "1e-6", "--sensors", "4,24", "--out", str(tmp_path / "o")])
    assert "no bead 24 in the packing: its beads are 1..23" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_packing_sensors_resumed(tmp_path: Path) -> None:
    """A packing with sensors, its directory copied at the first checkpoint (what a kill
    leaves) and resumed: sensors.csv byte for byte that of the uninterrupted run (the
    checkpoint cuts sensors.dump back with the other dumps; the resumed dump appends)."""
    scene = PackingScene(lattice="hex", across=5, rows=5, load="bead", P=2e3, T=10e-6,
                         t_end=20e-6, sample_every=EVERY)
    every = Checkpointing(5e-6)
    assert run_packing(scene, tmp_path / "whole", checkpoint=every, sensors=(7, 12))
    out, copy = tmp_path / "killed", tmp_path / "copy"
    copied: list[bool] = []

    def snapshot(_done: int, _total: int) -> None:
        if not copied and (out / "lammps" / "checkpoint.json").is_file():
            shutil.copytree(out, copy)
            copied.append(True)

    run_packing(scene, out, progress=snapshot, checkpoint=every, sensors=(7, 12))
    assert copied and not (copy / "sensors.csv").exists()
    assert run_packing(scene, copy, checkpoint=Checkpointing(resume=True), sensors=(7, 12))
    whole = (tmp_path / "whole" / "sensors.csv").read_bytes()
    assert (copy / "sensors.csv").read_bytes() == whole
    assert len(whole.splitlines()) == scene.steps // EVERY + 2


def test_chain_end_sensor_against_a_wall(tmp_path: Path, lammps_factory: Callable[..., Any]
                                         ) -> None:
    """Against a wall, bead N's second face carries the wall's force: its sensor reads
    (F_(N-1,N) + F_wall) / 2. Independently of the contact samples: bead N's net force is
    fx_N = F_(N-1,N) - F_wall, so the sensor is fx_N / 2 + F_wall; fx from a per-atom dump of
    the same run in-process (12 digits), F_wall from its wall samples: 1e-10 of the peak."""
    out = tmp_path / "cli"
    assert main(["chain", "--beads", "6", "--t-end", "150e-6", "--sample-every", str(EVERY),
                 "--wall", "rigid", "--sensors", "6", "--out", str(out)]) == 0
    scene = ChainScene.from_dict(json.loads((out / "summary.json").read_text())["scene"])
    _, rows = read_sensors(out / "sensors.csv")
    work = tmp_path / "again"
    work.mkdir()
    lmp = lammps_factory(**scene.variables(str(work)), atoms_every=EVERY)
    lmp.file(str(INPUTS / "chain.in"))
    fx = atom_frames(work / "atoms.dump", ("fx",))
    wall = np.loadtxt(work / "wall.dat", comments="#", ndmin=2)
    assert [int(s) for s in wall[:, 0]] == sorted(fx)
    net = np.array([fx[s][5, 1] for s in sorted(fx)])
    peak = rows[:, 1].max()
    assert wall[:, 2].max() > 0.5 * peak            # the wall carried the end bead's load
    np.testing.assert_allclose(rows[:, 1], net / 2 + wall[:, 2], rtol=0, atol=1e-10 * peak)
