"""What a wall costs a chain run (issue 13: at most 5 % on a 1e4-bead chain), in one script.

The installed ``inputs/chain.in``, 10 000 pag beads hit by the paper's pulse (20 kN / 10 us),
5 ns, 20 000 steps, thermo every 1000 steps, no dumps; the cases differ only in the wall (none,
rigid, 316 stainless steel) and run interleaved, each reported as its loop time, or with
``--callgrind`` the instructions its loop executes (:mod:`loop_cost`), over the wall-less
run's in the same round (median [min-max]). Usage::

    python benchmarks/wall_cost.py --repeats 5 --out /tmp/wall_cost.md
    python benchmarks/wall_cost.py --callgrind --repeats 1 --t-end 1e-5
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

from loop_cost import run_case

from granwave.chain.scene import ChainScene
from granwave.core.material import MATERIALS

BEADS, T_END = 10_000, 1e-4


def scenes(t_end: float = T_END) -> dict[str, ChainScene]:
    """The cases as scenes (per-contact samples off)."""
    base = ChainScene(n_beads=BEADS, t_end=t_end, sample_every=0, thermo_every=1000)
    return {"no wall": base, "rigid wall": base.with_(wall="rigid"),
            "stainless_316 wall": base.with_(wall=MATERIALS["stainless_316"])}


def main(argv: list[str] | None = None) -> int:
    """Run the cases interleaved; print (and write) the markdown table."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="interleaved rounds")
    ap.add_argument("--t-end", type=float, default=T_END, help="simulated time (s)")
    ap.add_argument("--out", type=Path, help="write the markdown here")
    ap.add_argument("--callgrind", action="store_true",
                    help="count the instructions of the loop (valgrind) instead of timing it; "
                         "one round suffices (the counts do not vary)")
    args = ap.parse_args(argv)
    cases = scenes(args.t_end)
    names = list(cases)
    values: dict[str, list[float]] = {n: [] for n in names}
    ratios: dict[str, list[float]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            order = names[r % len(names):] + names[: r % len(names)]
            this = {n: run_case(cases[n], Path(tmp), args.callgrind) for n in order}
            for n in names:
                values[n].append(this[n])
                ratios[n].append(this[n] / this["no wall"])
            print(f"round {r + 1}/{args.repeats} done", file=sys.stderr, flush=True)
    what = "loop instructions (median)" if args.callgrind else "loop time (s, median)"
    lines = [f"{BEADS} pag beads, 20 kN / 10 us, dt 5 ns, {round(args.t_end / 5e-9)} steps, "
             f"{args.repeats} interleaved rounds", "",
             f"| case | {what} | ratio to no wall (median [min-max]) |", "|---|---|---|"]
    for n in names:
        rs = ratios[n]
        lines.append(f"| {n} | {statistics.median(values[n]):.4g} | "
                     f"{statistics.median(rs):.4f} [{min(rs):.4f}-{max(rs):.4f}] |")
    table = "\n".join(lines)
    print(table)
    if args.out:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
