"""Cost of the chain against its length, and 2 MPI ranks against 1 on the longest chain.

Runs the installed ``inputs/chain.in`` (pag, the paper's 20 kN / 10 us pulse, 5 ns step) with
the ``lmp`` console script for N = 1e2 ... 1e5 beads and a fixed number of steps, interleaving
repeats, and reports the loop time per atom-step with LAMMPS' timer breakdown. Linear cost
means a constant time per atom-step. Usage::

    python benchmarks/chain_scaling.py --steps 2000 --repeats 3 --out /tmp/scaling.md
"""

from __future__ import annotations

import argparse
import math
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from granwave.core.logs import run_timings
from granwave.core.plugin import input_path

BIN = Path(sys.executable).parent
SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")


def run(n: int, steps: int, nprocs: int, workdir: Path) -> dict[str, float]:
    """One run; return loop time (s) and the %total of each timer section."""
    dt = 5e-9
    log = workdir / f"log.{n}.{nprocs}"
    cmd = [str(BIN / "lmp"), "-in", input_path("chain.in"), "-log", str(log),
           "-screen", "none", "-var", "N", str(n), "-var", "t_end", repr(steps * dt),
           "-var", "thermo_every", str(steps)]
    if nprocs > 1:
        cmd = [shutil.which("mpiexec", path=str(BIN)) or "mpiexec", "-n", str(nprocs), *cmd]
    subprocess.run(cmd, check=True, cwd=workdir, capture_output=True, text=True)
    timing = run_timings(log.read_text())[-1]
    out = {"loop": timing.seconds}
    for name in SECTIONS:
        out[name] = timing.sections.get(name, (math.nan, math.nan))[1]
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the scaling study and print (or write) a markdown table."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000, 100000])
    ap.add_argument("--steps", type=int, default=2000, help="time steps per run")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved rounds")
    ap.add_argument("--out", type=Path, help="write the markdown here")
    args = ap.parse_args(argv)

    cases = [(n, 1) for n in args.sizes] + [(max(args.sizes), 2)]
    results: dict[tuple[int, int], list[dict[str, float]]] = {c: [] for c in cases}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for n, p in cases[r % len(cases):] + cases[: r % len(cases)]:
                results[(n, p)].append(run(n, args.steps, p, Path(tmp)))
                print(f"round {r + 1}: N={n} ranks={p} loop {results[(n, p)][-1]['loop']:.3f} s",
                      file=sys.stderr, flush=True)

    lines = ["| N | ranks | loop ns/atom-step (median [min-max]) | "
             + " | ".join(f"{s} %" for s in SECTIONS) + " |",
             "|---|---|---|" + "---|" * len(SECTIONS)]
    base = None
    for n, p in cases:
        per = [1e9 * x["loop"] / (n * args.steps) for x in results[(n, p)]]
        med = statistics.median(per)
        if p == 1 and n == max(args.sizes):
            base = med
        parts = [f"{statistics.median(x[s] for x in results[(n, p)]):.1f}" for s in SECTIONS]
        lines.append(f"| {n} | {p} | {med:.2f} [{min(per):.2f}-{max(per):.2f}] | "
                     + " | ".join(parts) + " |")
    if base:
        two = statistics.median(1e9 * x["loop"] / (max(args.sizes) * args.steps)
                                for x in results[(max(args.sizes), 2)])
        lines.append("")
        lines.append(f"2 ranks / 1 rank on N = {max(args.sizes)}: speed-up {base / two:.2f}x")
    table = "\n".join(lines)
    print(table)
    if args.out:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
