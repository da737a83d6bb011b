"""What beads of more than one kind cost: a mixed-material chain against a one-material chain
of the same beads count, measured in one script.

Every case is the installed ``inputs/chain.in`` run by ``lmp`` (1000 beads of 4.7625 mm, pag,
the paper's 20 kN / 10 us pulse, 5 ns, 20000 steps, thermo every 1000 steps, no dumps):

- ``one material``: today's uniform brass chain (``profile uniform``);
- ``one material, data file``: the same chain read from the data file granwave writes
  (``-var profile data -var beads FILE``, one atom type);
- ``mixed, twin materials``: brass beads alternating with beads of a brass whose E is larger by
  1e-9 (two atom types, every contact an unlike pair mixed by gran/ep's rule, with the one
  material's dynamics to 1e-9): the cost of the types and the mixing alone;
- ``mixed``: a dimer chain of brass and chrome steel (52100) beads, alternating, from its data
  file (two atom types, every contact unlike; its wave differs from brass's, and so may the
  work per step).

Cases run interleaved; each is reported as its loop time (:func:`granwave.core.logs.loop_time`)
over the one-material chain's in the same round, median [min-max] over rounds. Usage::

    python benchmarks/mixed_cost.py --repeats 5 --out /tmp/mixed.md
"""

from __future__ import annotations

import dataclasses
import statistics
import tempfile
from pathlib import Path

from loop_cost import interleaved, parser, report, table

from granwave.chain.data import write_chain_data
from granwave.chain.scene import ChainScene
from granwave.core.beads import Bead
from granwave.core.material import DEFAULT_RADIUS, material

N = 1000
T_END = 100e-6


def scenes(t_end: float = T_END) -> dict[str, ChainScene]:
    """The cases as scenes (per-contact samples off)."""
    brass, steel = material("brass"), material("chrome_steel_52100")
    twin = dataclasses.replace(brass, E=brass.E * (1.0 + 1e-9))
    common = {"t_end": t_end, "sample_every": 0, "thermo_every": 1000}
    return {
        "one material": ChainScene(n_beads=N, **common),
        "one material, data file": ChainScene(
            beads=tuple(Bead(DEFAULT_RADIUS, brass) for _ in range(N)), **common),
        "mixed, twin materials": ChainScene(
            beads=tuple(Bead(DEFAULT_RADIUS, brass if i % 2 else twin) for i in range(N)),
            **common),
        "mixed": ChainScene(beads=tuple(Bead(DEFAULT_RADIUS, brass if i % 2 else steel)
                                        for i in range(N)), **common),
    }


def main(argv: list[str] | None = None) -> int:
    """Run the cases interleaved; print (and write) the markdown table."""
    args = parser(__doc__, T_END).parse_args(argv)
    cases = scenes(args.t_end)
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {n: Path(tmp) / f"case{k}" for k, n in enumerate(cases)}
        for n, d in dirs.items():
            d.mkdir()
            if cases[n].beads is not None:
                write_chain_data(cases[n], d / "chain.data")
        times, ratios = interleaved(cases, dirs, "one material", args.repeats, args.callgrind)
    lines = table(f"{N} beads, pag, 20 kN / 10 us, dt 5 ns, {round(args.t_end / 5e-9)} steps, "
                  f"{args.repeats} interleaved rounds", "one material", times, ratios,
                  args.callgrind)
    lines.append("")
    for n in ("mixed, twin materials", "mixed"):
        per = [m / o for m, o in zip(times[n], times["one material, data file"], strict=True)]
        lines.append(f"- {n} over one material, both from data files: median "
                     f"{statistics.median(per):.3f} [{min(per):.3f}-{max(per):.3f}]; fastest "
                     f"over fastest {min(times[n]) / min(times['one material, data file']):.3f}")
    report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
