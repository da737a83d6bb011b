"""A 1e6-grain hexagonal packing end to end (issue 15, item 5): ``granwave packing`` on 2 MPI
ranks, 400 us at ``--target-error 1e-3``, with its per-contact outputs; the wall time, the
LAMMPS loop time and the largest resident set of any of its processes. Usage::

    python benchmarks/million_grains.py --out /tmp/million
"""

from __future__ import annotations

import argparse
import json
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

from granwave.core.logs import run_timings

BIN = Path(sys.executable).parent


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, required=True, help="the run's output directory")
    ap.add_argument("--across", type=int, default=1000, help="beads across (and rows)")
    ap.add_argument("--ranks", type=int, default=2)
    args = ap.parse_args(argv)
    mpiexec = shutil.which("mpiexec", path=str(BIN)) or "mpiexec"
    cmd = [mpiexec, "-n", str(args.ranks), str(BIN / "granwave"), "packing", "--lattice",
           "hex", "--across", str(args.across), "--rows", str(args.across), "--load", "bead",
           "--t-end", "400e-6", "--target-error", "1e-3", "--out", str(args.out)]
    start = time.perf_counter()
    subprocess.run(cmd, check=True)
    wall = time.perf_counter() - start
    # the largest resident set of any one process the command started (kB on Linux)
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024**2
    summary = json.loads((args.out / "summary.json").read_text())
    loop = sum(t.seconds for t in run_timings((args.out / "lammps" / "log.lammps").read_text()))
    print(f"{summary['grains']} grains, {summary['steps']} steps of {summary['dt']:.4g} s on "
          f"{summary['ranks']} ranks: {wall:.1f} s in all, LAMMPS loop {loop:.1f} s, largest "
          f"process {rss:.2f} GB; {summary['contacts']} contacts carried force, energy closure "
          f"{summary['energy_closure']:.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
