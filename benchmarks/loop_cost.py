"""One run of the installed ``inputs/chain.in`` for a cost benchmark: its loop time, or the
instructions its loop executes (valgrind's callgrind, free of the timing noise of a shared
machine). ``mixed_cost.py`` and ``wall_cost.py`` measure with it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import lammps

from granwave.chain.scene import ChainScene
from granwave.core.logs import loop_time
from granwave.core.plugin import input_path, mpi_library, plugin_dir

BIN = Path(sys.executable).parent


def run_case(scene: ChainScene, workdir: Path, callgrind: bool = False) -> float:
    """Loop time (s) of one run of chain.in for ``scene`` in ``workdir``; with ``callgrind``,
    the instructions executed inside ``Verlet::run`` instead (valgrind, free of timing noise)."""
    log = workdir / "log.lammps"
    cmd = [str(BIN / "lmp"), "-in", input_path("chain.in"), "-log", str(log), "-screen", "none"]
    for key, value in scene.variables(str(workdir)).items():
        cmd += ["-var", key, value]
    env = None
    if callgrind:
        # the wheel's own binary (its lmp script starts it as a child), told where libmpi and
        # the plugin are, as docs/performance.md's profile runs it
        out = workdir / "callgrind.out"
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
               "--toggle-collect=LAMMPS_NS::Verlet::run*",
               str(Path(lammps.__file__).parent / "lmp"), *cmd[1:]]
        env = {**os.environ, "LD_LIBRARY_PATH": os.path.dirname(mpi_library()),
               "LAMMPS_PLUGIN_PATH": plugin_dir()}
    subprocess.run(cmd, check=True, cwd=workdir, capture_output=True, text=True, env=env)
    if callgrind:
        summary = [line for line in out.read_text().splitlines()
                   if line.startswith(("summary:", "totals:"))]
        return float(summary[-1].split()[1])
    return loop_time(log.read_text())
