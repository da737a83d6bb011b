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

import tempfile
from pathlib import Path

from loop_cost import interleaved, parser, report, table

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
    args = parser(__doc__, T_END).parse_args(argv)
    cases = scenes(args.t_end)
    with tempfile.TemporaryDirectory() as tmp:
        dirs = dict.fromkeys(cases, Path(tmp))
        values, ratios = interleaved(cases, dirs, "no wall", args.repeats, args.callgrind)
    lines = table(f"{BEADS} pag beads, 20 kN / 10 us, dt 5 ns, {round(args.t_end / 5e-9)} "
                  f"steps, {args.repeats} interleaved rounds", "no wall", values, ratios,
                  args.callgrind)
    report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
