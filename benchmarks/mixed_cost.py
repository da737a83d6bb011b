"""What beads of more than one kind cost: a mixed-material chain against a one-material chain
of the same beads count, measured in one script.

Every case is the installed ``inputs/chain.in`` run by ``lmp`` (1000 beads of 4.7625 mm, pag,
the paper's 20 kN / 10 us pulse, 5 ns, 20000 steps, thermo every 1000 steps, no dumps):

- ``one material``: today's uniform brass chain (``profile uniform``);
- ``one material, data file``: the same chain read from the data file granwave writes
  (``-var profile data -var beads FILE``, one atom type);
- ``mixed``: a dimer chain of brass and chrome steel (52100) beads, alternating, from its data
  file (two atom types; every contact an unlike pair mixed by gran/ep's rule).

Cases run interleaved; each is reported as its loop time (:func:`granwave.core.logs.loop_time`)
over the one-material chain's in the same round, median [min-max] over rounds. Usage::

    python benchmarks/mixed_cost.py --repeats 5 --out /tmp/mixed.md
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from granwave.chain.data import write_chain_data
from granwave.chain.scene import ChainScene
from granwave.core.beads import Bead
from granwave.core.logs import loop_time
from granwave.core.material import DEFAULT_RADIUS, material
from granwave.core.plugin import input_path

BIN = Path(sys.executable).parent
N = 1000
T_END = 100e-6


def scenes() -> dict[str, ChainScene]:
    """The three cases as scenes (per-contact samples off)."""
    brass, steel = material("brass"), material("chrome_steel_52100")
    common = {"t_end": T_END, "sample_every": 0, "thermo_every": 1000}
    return {
        "one material": ChainScene(n_beads=N, **common),
        "one material, data file": ChainScene(
            beads=tuple(Bead(DEFAULT_RADIUS, brass) for _ in range(N)), **common),
        "mixed": ChainScene(beads=tuple(Bead(DEFAULT_RADIUS, brass if i % 2 else steel)
                                        for i in range(N)), **common),
    }


def run_case(scene: ChainScene, workdir: Path) -> float:
    """Loop time (s) of one run of chain.in for ``scene`` in ``workdir``."""
    log = workdir / "log.lammps"
    cmd = [str(BIN / "lmp"), "-in", input_path("chain.in"), "-log", str(log), "-screen", "none"]
    for key, value in scene.variables(str(workdir)).items():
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
    cases = scenes()
    names = list(cases)
    times: dict[str, list[float]] = {n: [] for n in names}
    ratios: dict[str, list[float]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {n: Path(tmp) / f"case{k}" for k, n in enumerate(names)}
        for n, d in dirs.items():
            d.mkdir()
            if cases[n].beads is not None:
                write_chain_data(cases[n], d / "chain.data")
        for r in range(args.repeats):
            order = names[r % len(names):] + names[: r % len(names)]
            this = {n: run_case(cases[n], dirs[n]) for n in order}
            for n in names:
                times[n].append(this[n])
                ratios[n].append(this[n] / this["one material"])
            print(f"round {r + 1}/{args.repeats} done", file=sys.stderr, flush=True)
    lines = [f"{N} beads, pag, 20 kN / 10 us, dt 5 ns, {round(T_END / 5e-9)} steps, "
             f"{args.repeats} interleaved rounds", "",
             "| case | loop time (s, median) | ratio to one material (median [min-max]) |",
             "|---|---|---|"]
    for n in names:
        rs = ratios[n]
        lines.append(f"| {n} | {statistics.median(times[n]):.3f} | "
                     f"{statistics.median(rs):.3f} [{min(rs):.3f}-{max(rs):.3f}] |")
    mixed = [m / o for m, o in zip(times["mixed"], times["one material, data file"],
                                   strict=True)]
    lines += ["", f"mixed over one material, both from data files: "
              f"{statistics.median(mixed):.3f} [{min(mixed):.3f}-{max(mixed):.3f}]"]
    table = "\n".join(lines)
    print(table)
    if args.out:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
