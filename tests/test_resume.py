"""Runs survive being killed: ``granwave chain|packing --checkpoint-every S`` killed with SIGKILL
after a checkpoint and resumed with ``--resume DIR`` give the outputs of an uninterrupted run.

Each test starts the command in a subprocess, polls until the first checkpoint manifest is
there, kills it with SIGKILL (asserting that it was still running), resumes it and compares
with an uninterrupted run without checkpoints: summary.json equal except the wall time (exact
equality: the resumed run repeats the same floating-point operations, so no tolerance is
needed) and, for a packing, contacts.csv byte for byte. A checkpoint of another run, a
directory without one and a bad interval are refused with a message naming the problem.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from granwave.chain import ChainScene, run_scene
from granwave.core.checkpoint import Checkpointing
from granwave.packing import PackingScene, run_packing
from tests.conftest import BIN

GRANWAVE = str(BIN / "granwave")
MANIFEST = Path("lammps") / "checkpoint.json"
SPOOL = "contacts.r0.samples"           # rank 0's per-contact samples (granwave.core.samples)
WALL = ("wall_time_s", "wall_time")


def granwave(*args: str | Path, timeout: float = 300, prefix: tuple[str, ...] = (),
             ) -> subprocess.CompletedProcess[str]:
    """Run the granwave command to its end (under ``prefix``, e.g. mpiexec -n 2)."""
    return subprocess.run([*prefix, GRANWAVE, *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, check=False)


def killed_after_checkpoint(args: list[str], out: Path, prefix: tuple[str, ...] = (),
                            after: int = 0) -> dict[str, Any]:
    """Start ``prefix granwave *args --out out``, SIGKILL it (its whole process group: every
    rank under mpiexec) once a checkpoint past step ``after`` exists; the manifest."""
    proc = subprocess.Popen([*prefix, GRANWAVE, *args, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)

    def checkpointed() -> bool:
        # a checkpoint, and the run's samples already written past it (a kill mid-interval)
        try:
            manifest = json.loads((out / MANIFEST).read_text())
        except (OSError, ValueError):
            return False
        spool = out / "lammps" / SPOOL
        return (manifest["step"] > after and spool.is_file()
                and spool.stat().st_size > manifest["sizes"][SPOOL])

    try:
        deadline = time.monotonic() + 120
        while not checkpointed():
            assert proc.poll() is None, f"the run ended before a checkpoint: {proc.stderr}"
            assert time.monotonic() < deadline, "no checkpoint within 120 s"
            time.sleep(0.02)
        # still running when killed: a kill after the end would test nothing
        assert proc.poll() is None, "the run ended before the kill: make it longer"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
        if proc.stderr is not None:
            proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "summary.json").exists()
    return json.loads((out / MANIFEST).read_text())


def summary(out: Path) -> dict[str, Any]:
    """summary.json without its wall times."""
    data = json.loads((out / "summary.json").read_text())
    return {k: v for k, v in data.items() if k not in WALL}


def check_resumed(args: list[str], tmp_path: Path, every: str, checkpointed: bool = False,
                  prefix: tuple[str, ...] = ()) -> tuple[Path, Path]:
    """An uninterrupted run (with the same checkpoints if ``checkpointed``, else none) and a
    killed and resumed one of ``args`` (each run under ``prefix``); their directories."""
    plain, killed = tmp_path / "plain", tmp_path / "killed"
    done = granwave(*args, *(["--checkpoint-every", every] if checkpointed else []),
                    "--out", plain, prefix=prefix)
    assert done.returncode == 0, done.stderr
    manifest = killed_after_checkpoint([*args, "--checkpoint-every", every], killed, prefix)
    assert manifest["step"] > 0
    # as a kill during write_restart leaves one: half a restart file, not in the manifest
    (killed / "lammps" / f"checkpoint-{manifest['step'] + 1}.restart").write_bytes(b"\0" * 10)
    # and as a kill while a sample or a thermo line is written leaves them: half written
    with open(killed / "lammps" / SPOOL, "ab") as fh:
        fh.write(np.array([999999999.0, 1.0, 3.0, 1.0]).tobytes())
    with open(killed / "lammps" / "log.lammps", "a") as fh:
        fh.write("999999999 1.0 2.")
    # the command as it was, with --resume (granwave packing needs its --out, the same)
    resumed = granwave(*args, "--out", killed, "--resume", killed, prefix=prefix)
    assert resumed.returncode == 0, resumed.stderr
    # once the run is complete its restart files are gone and the manifest says so
    assert not list((killed / "lammps").glob("*.restart"))
    assert "finished" in json.loads((killed / MANIFEST).read_text())
    assert summary(killed) == summary(plain)
    return plain, killed


# a chain of 30 beads for 1 ms at 5 ns: 200000 steps, about 2 s, checkpoints every 50 us
CHAIN = ["chain", "--beads", "30", "--t-end", "1e-3", "--P", "20e3"]


def test_chain_killed_and_resumed(tmp_path: Path) -> None:
    plain, killed = check_resumed(CHAIN, tmp_path, "50e-6")
    for name in ("contacts.csv", "atoms.csv"):
        assert (killed / name).read_bytes() == (plain / name).read_bytes(), name


def test_chain_killed_twice(tmp_path: Path) -> None:
    # killed, resumed and killed again after a later checkpoint (the log and the dump cut
    # back and appended to twice), then resumed to the end
    plain, out = tmp_path / "plain", tmp_path / "killed"
    assert granwave(*CHAIN, "--out", plain).returncode == 0
    args = [*CHAIN, "--checkpoint-every", "50e-6"]
    first = killed_after_checkpoint(args, out)
    second = killed_after_checkpoint([*args, "--resume", str(out)], out, after=first["step"])
    assert second["step"] > first["step"]
    assert granwave(*CHAIN, "--resume", out).returncode == 0
    assert summary(out) == summary(plain)


def test_resume_refuses_another_run(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    killed_after_checkpoint([*CHAIN, "--checkpoint-every", "50e-6"], out)
    sizes = {p.name: p.stat().st_size for p in (out / "lammps").iterdir()}
    other = [a if a != "30" else "31" for a in CHAIN]
    result = granwave(*other, "--resume", out)
    assert result.returncode != 0
    assert "is of another run: N = 30 there, 31 here" in result.stderr
    result = granwave(*CHAIN, "--resume", out, "--checkpoint-every", "20e-6")
    assert "written every 5e-05 s of simulated time, not 2e-05 s" in result.stderr
    # nothing was cut or overwritten: the run can still be resumed
    assert {p.name: p.stat().st_size for p in (out / "lammps").iterdir()} == sizes


@pytest.mark.parametrize(("args", "message"), [
    (["--checkpoint-every=-1e-6"], "expected a number > 0, got -1e-6"),
    (["--checkpoint-every", "0"], "expected a number > 0, got 0"),
    (["--resume", "{tmp}/none"], "no run there"),
    (["--resume", "{tmp}", "--out", "{tmp}/elsewhere"], "goes on in that directory, but --out"),
])
def test_bad_checkpoint_arguments(tmp_path: Path, args: list[str], message: str) -> None:
    result = granwave(*CHAIN, *(a.format(tmp=tmp_path) for a in args), timeout=60)
    assert result.returncode == 2
    assert message in result.stderr


def test_resume_after_the_run_ended(tmp_path: Path) -> None:
    # killed after LAMMPS ended, while the results were analysed and written: a resume reads
    # the files again and runs nothing (the log is not written to)
    args = ["chain", "--beads", "5", "--t-end", "20e-6", "--checkpoint-every", "5e-6"]
    done = granwave(*args, "--out", tmp_path)
    assert done.returncode == 0, done.stderr
    first = summary(tmp_path)
    (tmp_path / "summary.json").unlink()
    log = (tmp_path / "lammps" / "log.lammps").read_bytes()
    again = granwave(*args, "--resume", tmp_path)
    assert again.returncode == 0, again.stderr
    assert summary(tmp_path) == first
    assert (tmp_path / "lammps" / "log.lammps").read_bytes() == log


def test_resume_without_checkpoint(tmp_path: Path) -> None:
    done = granwave("chain", "--beads", "5", "--t-end", "20e-6", "--out", tmp_path)
    assert done.returncode == 0, done.stderr
    result = granwave("chain", "--beads", "5", "--t-end", "20e-6", "--resume", tmp_path)
    assert result.returncode == 1
    assert "no checkpoint in" in result.stderr and "checkpoint.json is missing" in result.stderr


def test_adaptive_chain_killed_and_resumed(tmp_path: Path) -> None:
    # 200 beads for 4 ms at the adaptive step: about 54000 steps, 2-3 s. Compared with the
    # uninterrupted run with the same checkpoints: at an adaptive step each piece's end makes
    # LAMMPS rebase its time on the step, so times after it can differ in the last bit from a
    # run never checkpointed (see test_adaptive_checkpoints_against_plain)
    check_resumed(ADAPTIVE, tmp_path, "60e-6", checkpointed=True)


# 200 beads for 4 ms at the adaptive step
ADAPTIVE = ["chain", "--beads", "200", "--t-end", "4e-3", "--adaptive"]


def test_adaptive_checkpoints_against_plain(tmp_path: Path) -> None:
    runs = {}
    for name, extra in (("plain", []), ("checkpointed", ["--checkpoint-every", "60e-6"])):
        done = granwave(*ADAPTIVE, *extra, "--out", tmp_path / name)
        assert done.returncode == 0, done.stderr
        runs[name] = summary(tmp_path / name)
    plain, checkpointed = runs["plain"], runs["checkpointed"]
    # the same steps: everything equal but the arrival times, which are interpolated in the
    # dump's times; a rebase moves a time by an ulp or two (2.2e-16 relative each), so 1e-15
    arrivals = [(p, c) for p, c in zip(plain.pop("arrival_time_s"),
                                       checkpointed.pop("arrival_time_s"), strict=True)]
    assert checkpointed == plain
    assert all((p is None and c is None) or abs(p - c) <= 1e-15 * abs(p) for p, c in arrivals)


def test_adaptive_restart_in_the_growth_of_dt(tmp_path: Path) -> None:
    """A checkpoint while fix dt/gran_ep is growing dt (by its limit, 1.1 per check): the
    resumed run must not check again on the checkpoint's step. The run's directory is copied
    as it stands when the first checkpoint is written (what a kill then leaves), and the copy
    is resumed; deterministic, where a real kill would need a long run to land there."""
    scene = ChainScene(n_beads=100, P=20e3, t_end=200e-6, adaptive=True, thermo_every=200)
    whole = run_scene(scene, tmp_path / "whole", checkpoint=Checkpointing(53e-6))
    work, copy = tmp_path / "killed", tmp_path / "copy"
    copied: list[dict[str, Any]] = []

    def snapshot(_done: int, _total: int) -> None:
        if not copied and (work / "checkpoint.json").is_file():
            shutil.copytree(work, copy)
            copied.append(json.loads((copy / "checkpoint.json").read_text()))

    run_scene(scene, work, progress=snapshot, checkpoint=Checkpointing(53e-6))
    # the checkpoint falls where dt grows: the thermo lines before and after it differ in dt
    thermo = whole.thermo
    k = thermo["Step"].index(copied[0]["step"])
    assert thermo["Dt"][k - 1] < thermo["Dt"][k] < thermo["Dt"][k + 1] < 1.1 ** 30 * thermo["Dt"][k]
    resumed = run_scene(scene, copy, checkpoint=Checkpointing(resume=True))
    assert resumed.thermo == whole.thermo
    assert np.array_equal(resumed.peak_forces(), whole.peak_forces())


# a 9 x 9 hex packing hit on one bead for 150 us: 30000 steps, about 4 s of LAMMPS
PACKING = ["packing", "--lattice", "hex", "--across", "9", "--rows", "9", "--load", "bead",
           "--t-end", "150e-6"]


def test_packing_killed_and_resumed(tmp_path: Path) -> None:
    plain, killed = check_resumed(PACKING, tmp_path, "10e-6")
    assert (killed / "contacts.csv").read_bytes() == (plain / "contacts.csv").read_bytes()
    assert (killed / "atoms.csv").read_bytes() == (plain / "atoms.csv").read_bytes()


@pytest.mark.mpi
@pytest.mark.slow
def test_packing_on_two_ranks_killed_and_resumed(tmp_path: Path) -> None:
    # every rank killed at once; rank 0 cuts the files back, both read the restart file
    mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
    plain, killed = check_resumed(PACKING, tmp_path, "10e-6", prefix=(mpiexec, "-n", "2"))
    assert (killed / "contacts.csv").read_bytes() == (plain / "contacts.csv").read_bytes()


def test_adaptive_packing_resumed(tmp_path: Path) -> None:
    """A 7 x 7 hex packing at the adaptive step (bead load, the default): its output
    directory copied as it stands at the first checkpoint (what a kill then leaves) and
    resumed gives the files of the uninterrupted run with the same checkpoints."""
    scene = PackingScene(across=7, rows=7, target_error=1e-3, t_end=60e-6, thermo_every=10,
                         adaptive=True)
    every = Checkpointing(10e-6)
    whole = run_packing(scene, tmp_path / "whole", checkpoint=every)
    out, copy = tmp_path / "killed", tmp_path / "copy"
    steps: list[int] = []

    def snapshot(_done: int, _total: int) -> None:
        manifest = out / MANIFEST
        if not steps and manifest.is_file():
            shutil.copytree(out, copy)
            steps.append(json.loads(manifest.read_text())["step"])

    run_packing(scene, out, progress=snapshot, checkpoint=every)
    assert whole is not None and steps and 0 < steps[0] < whole.thermo["Step"][-1]
    resumed = run_packing(scene, copy, checkpoint=Checkpointing(resume=True))
    assert resumed is not None
    for name in ("contacts.csv", "atoms.csv", "packing.data"):
        assert (copy / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name
    assert summary(copy) == summary(tmp_path / "whole")
