"""Energy drift of an elastic ring of beads over 1e7 time steps.

A periodic 1-D ring of N Hertz beads (the paper's brass, just touching), bead 1 launched at
v0: waves circulate for ever, so contacts keep closing and opening. The total energy should
only fluctuate (velocity Verlet is symplectic); this reports its fluctuation and its drift (the
slope of a linear fit) over the run. Usage::

    python benchmarks/energy_drift.py --steps 10000000 --out /tmp/drift.md
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from granwave.core.logs import parse_thermo
from granwave.core.runtime import new_lammps

R, RHO, E, NU = 4.7625e-3, 8500.0, 115e9, 0.30


def ring(n: int, v0: float, dt: float, steps: int, every: int, log: Path) -> dict[str, list]:
    """Run the ring; return its thermo columns (Step, KinEng-like c_ke, PotEng)."""
    lmp = new_lammps(["-log", str(log), "-screen", "none", "-nocite"])
    d = 2 * R
    try:
        lmp.commands_string(f"""
units si
atom_style sphere
newton off
boundary p f f
lattice custom {d} a1 1 0 0 a2 0 1 0 a3 0 0 1 basis 0 0 0
region box block 0 {n} -1 1 -1 1 units lattice
create_box 1 box
region line block 0 {n} -0.5 0.5 -0.5 0.5 units lattice
create_atoms 1 region line
set type 1 diameter {d}
set type 1 density {RHO}
velocity all set 0 0 0
group first id 1
velocity first set {v0} 0 0
pair_style gran/ep
pair_coeff 1 1 hertz {E} {NU}
neighbor {0.1 * R} bin
fix move all nve
timestep {dt}
compute ke all ke
thermo_style custom step c_ke pe
thermo_modify format float %.15g
thermo {every}
run {steps}
""")
    finally:
        lmp.close()
    return parse_thermo(log.read_text())


def main(argv: list[str] | None = None) -> int:
    """Run the drift study and print a markdown summary."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--beads", type=int, default=20)
    ap.add_argument("--v0", type=float, default=1.0, help="launch speed of bead 1 (m/s)")
    ap.add_argument("--dt", type=float, default=5e-9)
    ap.add_argument("--steps", type=int, default=10_000_000)
    ap.add_argument("--every", type=int, default=10_000, help="steps between energy samples")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    start = time.perf_counter()
    cols = ring(args.beads, args.v0, args.dt, args.steps, args.every, Path("/tmp/drift.log"))
    wall = time.perf_counter() - start
    total = np.array(cols["c_ke"]) + np.array(cols["PotEng"])
    e0 = total[0]
    rel = (total - e0) / e0
    t = np.array(cols["Step"]) * args.dt
    slope = np.polyfit(t, rel, 1)[0]
    lines = [
        f"- ring of {args.beads} Hertz beads, v0 = {args.v0} m/s, dt = {args.dt} s, "
        f"{args.steps} steps ({args.steps * args.dt * 1e3:.3g} ms), wall time {wall:.0f} s",
        f"- total energy: max |E - E0|/E0 = {np.max(np.abs(rel)):.3e}, "
        f"rms {np.sqrt(np.mean(rel**2)):.3e}",
        f"- drift (linear fit): {slope:.3e} per second of simulated time, i.e. "
        f"{slope * t[-1]:.3e} over the run; final (E - E0)/E0 = {rel[-1]:.3e}",
    ]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
