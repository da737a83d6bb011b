"""Preparing disordered packings: wall time against N, with the packing's statistics.

Each case prepares (``granwave.packing.prepare``) a square-ish random packing (across = rows =
sqrt(N), polydispersity 0.2, free sides, the paper's brass) on one rank, compressed,
deposited or jammed (``--preparations``), and reports:

- the wall time of the preparation and the FIRE iterations of its minimisations (from the
  LAMMPS log);
- the packing fraction of the stored packing's bulk: sum(pi r^2) of the centres in the band
  4 rmax above the lowest and below the highest centre, over the band's area (the same measure
  for every preparation: a deposit has no jammed height); for a compressed or jammed packing
  also the fraction when jammed, sum(pi r^2) / (width x jammed height) (its walls acted on the
  centres);
- the mean coordination of the stored packing: pairs closer than GAP_REL R count as contacts;
  z all = 2 contacts / grains; z = 2 contacts / grains left once the rattlers (fewer than 3
  contacts) are removed until none is left (0 if none is left);
- the largest overlap over alpha_y (of the smallest pair) when stored (and when jammed);
- the kinetic energy at rest: the stored packing left alone (inputs/packing.in, no load, open
  boundaries) for ``--rest`` seconds, its largest kinetic energy per grain against its stored
  elastic energy per grain.

``--figure PATH`` draws the packings of the first size and seed, one panel per preparation,
each sphere coloured by its contacts (docs/figures/random_packings.png).

Usage::

    python benchmarks/packing_prepare_scale.py --grains 1600 6400 100000 --seeds 1 \
        --preparations deposit compress jam --out /tmp/p.md
    python benchmarks/packing_prepare_scale.py --grains 400 --preparations compress deposit jam \
        --rest 0 --figure docs/figures/random_packings.png
"""

from __future__ import annotations

import argparse
import math
import re
import tempfile
import time
from pathlib import Path

import numpy as np

from granwave.core.logs import parse_thermo
from granwave.core.plugin import input_path
from granwave.core.runtime import run_input
from granwave.packing import PackingScene
from granwave.packing.jam import Jamming
from granwave.packing.prepare import Preparation, prepare
from granwave.packing.random_packing import box_width, smallest_alpha_y
from granwave.packing.stored import StoredPacking, contact_overlaps, coordination, read_packing

# contact: a gap below 1e-4 R (the stored overlaps are < 0.01 alpha_y ~ 2e-6 R; the tests'
# criterion of a bead in contact, tests/test_packing_random.py)
GAP_REL = 1e-4
POLY = 0.2


def scene_for(grains: int, seed: int, preparation: str) -> PackingScene:
    side = max(2, round(math.sqrt(grains)))
    return PackingScene(lattice="random", across=side, rows=side, polydispersity=POLY,
                        seed=seed, preparation=preparation, load="bead")


def contacts(p: StoredPacking, radius: float) -> np.ndarray:
    """The pairs of a stored packing closer than GAP_REL R."""
    pairs, _ = contact_overlaps(p.x, p.y, p.radius, None, gap=GAP_REL * radius)
    return pairs


def draw_packings(packings: list[tuple[str, Path]], radius: float, path: Path) -> None:
    """One panel per stored packing: its spheres, coloured by their contacts."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from matplotlib.collections import PatchCollection  # noqa: PLC0415
    from matplotlib.patches import Circle  # noqa: PLC0415

    fig, axes = plt.subplots(1, len(packings), figsize=(4.6 * len(packings), 4.4),
                             squeeze=False)
    for ax, (name, data) in zip(axes[0], packings, strict=True):
        p = read_packing(data)
        pairs, grains = contacts(p, radius), p.grains
        z = np.bincount(pairs.ravel(), minlength=grains)
        d = 2.0 * radius
        discs = PatchCollection([Circle((x / d, y / d), r / d)
                                 for x, y, r in zip(p.x, p.y, p.radius, strict=True)],
                                cmap="viridis", edgecolor="k", linewidth=0.3)
        discs.set_array(np.minimum(z, 6))
        discs.set_clim(0, 6)
        ax.add_collection(discs)
        for i, j in pairs:
            ax.plot(p.x[[i, j]] / d, p.y[[i, j]] / d, color="w", linewidth=0.6)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x / d")
        ax.set_ylabel("y / d")
        ax.set_title(f"{name}: {grains} grains, z all {2.0 * len(pairs) / grains:.2f}")
    fig.colorbar(discs, ax=axes[0].tolist(), label="contacts (gap < 1e-4 R)", shrink=0.8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def bulk_fraction(p: StoredPacking, width: float) -> float:
    """Area fraction of the centres more than 4 rmax inside the lowest and highest centre."""
    low, high = p.y.min() + 4.0 * p.rmax, p.y.max() - 4.0 * p.rmax
    band = (p.y >= low) & (p.y < high)
    return float(np.sum(np.pi * p.radius[band] ** 2) / (width * (high - low)))


def rest_energy(path: Path, scene: PackingScene, t_rest: float, work: Path) -> tuple[float, float]:
    """Largest kinetic energy per grain in a free run of t_rest, and the stored elastic energy
    per grain (J)."""
    s = PackingScene(packing=str(path), polydispersity=scene.polydispersity, load="bead",
                     t_end=t_rest)
    work.mkdir(parents=True, exist_ok=True)
    variables = {**s.variables(str(work)), "load": "none", "dump_every": "0"}
    run_input(input_path("packing.in"), variables, s.steps, work / "log.lammps")
    thermo = parse_thermo((work / "log.lammps").read_text())
    return max(thermo["c_ke"]) / s.grains, thermo["PotEng"][0] / s.grains


def fire_iterations(log: Path) -> int:
    return sum(int(m) for m in re.findall(r"Iterations, force evaluations = (\d+)",
                                          log.read_text()))


HEADER = ["| grains | seed | preparation | time (s) | FIRE iterations | phi bulk | phi jammed | "
          "z all | z | rattlers | overlap jammed / alpha_y | overlap stored / alpha_y | "
          "KE at rest (J/grain) | elastic energy (J/grain) |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]


def case(grains: int, seed: int, preparation: str, t_rest: float,
         work: Path) -> tuple[str, Path]:
    scene = scene_for(grains, seed, preparation)
    out = work / f"n{grains}s{seed}{preparation}"
    out.mkdir(parents=True, exist_ok=True)
    data = out / "p.data"
    start = time.perf_counter()
    r = prepare(scene, data)
    wall = time.perf_counter() - start
    assert r is not None
    width = box_width(scene)
    alpha_y = smallest_alpha_y(scene)
    p = read_packing(data)
    jam = ""
    iterations = fire_iterations(data.with_suffix(".log"))
    height = None
    if isinstance(r, Preparation):
        height = r.height_jammed
        jam = f"{r.overlap_jammed / alpha_y:.3f}"
    elif isinstance(r, Jamming):    # its own FIRE, then the store's minimisation
        height = r.height
        iterations += sum(r.iterations)
    phi_jammed = "" if height is None else f"{np.sum(np.pi * p.radius**2) / (width * height):.4f}"
    z_all, z, rattlers = coordination(p.x, p.y, p.radius, None, GAP_REL * scene.radius)
    ke, pe = (rest_energy(data, scene, t_rest, out / "rest") if t_rest > 0
              else (math.nan, math.nan))
    return (f"| {scene.grains} | {seed} | {preparation} | {wall:.1f} | "
            f"{iterations} | {bulk_fraction(p, width):.4f} | "
            f"{phi_jammed} | {z_all:.3f} | {z:.3f} | {rattlers:.3f} | {jam} | "
            f"{r.overlap_rest / alpha_y:.2e} | {ke:.2e} | {pe:.2e} |"), data


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grains", type=int, nargs="+", default=[1600, 6400, 25600, 100000])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--preparations", nargs="+", choices=("deposit", "compress", "jam"),
                    default=["deposit"])
    ap.add_argument("--rest", type=float, default=20e-6, help="free run after (s); 0: none")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--figure", type=Path, default=None,
                    help="draw the packings of the first size and seed to this PNG")
    args = ap.parse_args()
    lines = list(HEADER)
    print("\n".join(lines), flush=True)
    drawn: list[tuple[str, Path]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.grains:
            for seed in args.seeds:
                for preparation in args.preparations:
                    line, data = case(n, seed, preparation, args.rest, Path(tmp))
                    lines.append(line)
                    print(line, flush=True)
                    if n == args.grains[0] and seed == args.seeds[0]:
                        drawn.append((preparation, data))
        if args.figure:
            draw_packings(drawn, scene_for(args.grains[0], 1, "compress").radius, args.figure)
    if args.out:
        args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
