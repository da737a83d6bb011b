"""Shared fixtures: in-process LAMMPS with the granwave plugin, and the command-line tools."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from granwave.core.logs import parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import new_lammps

ROOT = Path(__file__).resolve().parents[1]
# the repository's inputs; tests run the installed copies (INPUTS), which
# tests/test_plugin_loading.py checks to be byte for byte these
REPO_INPUTS = ROOT / "inputs"
# the inputs installed with the package, as its runs and the benchmarks use them
INPUTS = Path(input_path("chain.in")).parent
# the benchmark variants of those inputs (they include an installed input given as -var input)
VARIANTS = ROOT / "benchmarks" / "inputs"
BIN = Path(sys.executable).parent

# the paper's brass beads (Sect. 3.2)
BRASS = {"R": 4.7625e-3, "rho": 8500.0, "E": 115e9, "nu": 0.30, "sigma_y": 550e6}


def random_packing_cli(scene: Any, out: Path, mpi: int = 0) -> subprocess.CompletedProcess[str]:
    """``granwave packing`` of a random PackingScene prepared as ``scene.preparation`` says and
    hit by its bead pulse (under ``mpiexec -n mpi`` if mpi > 0), into ``out``."""
    s = scene
    cmd = [str(BIN / "granwave"), "packing", "--lattice", "random", "--across", str(s.across),
           "--rows", str(s.rows), "--polydispersity", str(s.polydispersity), "--seed",
           str(s.seed), "--preparation", s.preparation, "--load", "bead", "--P", str(s.P),
           "--t-end", str(s.t_end), "--sample-every", str(s.sample_every), "--out", str(out)]
    if mpi:
        mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
        cmd = [mpiexec, "-n", str(mpi), *cmd]
    env = {**os.environ, "TQDM_DISABLE": "1"}
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env,
                          check=False)


def var_args(variables: dict[str, Any]) -> list[str]:
    """``-var name value`` arguments for LAMMPS."""
    args: list[str] = []
    for name, value in variables.items():
        args += ["-var", name, str(value)]
    return args


@pytest.fixture
def lammps_factory() -> Iterator[Callable[..., Any]]:
    """Create in-process LAMMPS instances (closed at teardown).

    Call it as ``lammps_factory(name=value, ...)``: keyword arguments become ``-var`` options.
    """
    made: list[Any] = []

    def make(**variables: Any) -> Any:
        lmp = new_lammps(["-log", "none", "-screen", "none", "-nocite", *var_args(variables)])
        made.append(lmp)
        return lmp

    yield make
    for lmp in made:
        lmp.close()


def run_lmp(
    script: Path | str,
    variables: dict[str, Any] | None = None,
    nprocs: int = 1,
    cwd: Path | str | None = None,
    timeout: float = 600,
) -> subprocess.CompletedProcess[str]:
    """Run the ``lmp`` console script (under ``mpiexec -n nprocs`` if ``nprocs > 1``)."""
    lmp = str(BIN / "lmp")
    cmd = [lmp, "-in", str(script), "-log", "none", "-nocite", *var_args(variables or {})]
    if nprocs > 1:
        mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
        cmd = [mpiexec, "-n", str(nprocs), *cmd]
    env = dict(os.environ)
    return subprocess.run(
        cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )


# parse the last thermo block of LAMMPS output into columns
thermo_table = parse_thermo


@contextmanager
def no_mixing_warning() -> Iterator[None]:
    """Fail if the block warns that gran/ep mixes unlike materials (Hertz's E* mixes exactly,
    so hertz scenes of unlike beads must not)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield
    mixing = [str(w.message) for w in caught if "mixes different materials" in str(w.message)]
    assert not mixing, mixing
