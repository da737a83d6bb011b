"""What a wall costs a chain run (issue 13: at most 5 % on a 1e4-bead chain), in one script.

The installed ``inputs/chain.in``, 10 000 pag beads hit by the paper's pulse (20 kN / 10 us),
5 ns, 20 000 steps, no dumps; the cases differ only in ``-var wall`` and run interleaved, each
reported as its loop time over the wall-less run's in the same round (median [min-max]).
Usage::

    python benchmarks/wall_cost.py --repeats 5 --out /tmp/wall_cost.md
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from granwave.core.logs import loop_time
from granwave.core.material import MATERIALS
from granwave.core.plugin import input_path
from granwave.core.wall import wall_variables

BIN = Path(sys.executable).parent
BEADS, T_END = 10_000, 1e-4

# name -> -var settings of chain.in
CASES: dict[str, dict[str, str]] = {
    "no wall": {},
    "rigid wall": wall_variables("rigid"),
    "stainless_316 wall": wall_variables(MATERIALS["stainless_316"]),
}


def run_case(variables: dict[str, str], workdir: Path) -> float:
    """Loop time (s) of one run of chain.in with these settings."""
    log = workdir / "log.lammps"
    cmd = [str(BIN / "lmp"), "-in", input_path("chain.in"), "-log", str(log), "-screen",
           "none", "-var", "N", str(BEADS), "-var", "t_end", repr(T_END), "-var", "out",
           str(workdir)]
    for key, value in variables.items():
        cmd += ["-var", key, value]
    subprocess.run(cmd, check=True, cwd=workdir, capture_output=True, text=True)
    return loop_time(log.read_text())


def main(argv: list[str] | None = None) -> int:
    """Run the cases interleaved; print (and write) the markdown table."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="interleaved rounds")
    ap.add_argument("--out", type=Path, help="write the markdown here")
    args = ap.parse_args(argv)
    names = list(CASES)
    times: dict[str, list[float]] = {n: [] for n in names}
    ratios: dict[str, list[float]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            order = names[r % len(names):] + names[: r % len(names)]
            this = {n: run_case(CASES[n], Path(tmp)) for n in order}
            for n in names:
                times[n].append(this[n])
                ratios[n].append(this[n] / this["no wall"])
            print(f"round {r + 1}/{args.repeats} done", file=sys.stderr, flush=True)
    lines = [f"{BEADS} pag beads, {round(T_END / 5e-9)} steps, {args.repeats} interleaved rounds",
             "", "| case | loop time (s, median) | ratio to no wall (median [min-max]) |",
             "|---|---|---|"]
    for n in names:
        rs = ratios[n]
        lines.append(f"| {n} | {statistics.median(times[n]):.3f} | "
                     f"{statistics.median(rs):.3f} [{min(rs):.3f}-{max(rs):.3f}] |")
    table = "\n".join(lines)
    print(table)
    if args.out:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
