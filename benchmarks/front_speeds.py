"""Front speeds of a hexagonal packing hit on one bead, by direction (docs/packing.md).

A free-sided hexagonal lattice (odd ``across``, so that it is mirror-symmetric about the load
line) is hit on the middle bead of row 0 along +y by the paper's pulse (20 kN, 10 us). For each
direction (0 to 180 degrees every 30, and narrow bins of +-5 degrees) the distance of each
reached contact from the impact is fitted against its arrival time (1 % of its own peak): the
slope over the whole bin, and in bands of 4 diameters. Prints a JSON record::

    .venv/bin/python benchmarks/front_speeds.py --model pag --out /tmp/fronts
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from granwave.packing import PackingScene, run_packing
from granwave.packing.analysis import contact_map, front_speeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--across", type=int, default=61)
    ap.add_argument("--rows", type=int, default=61)
    ap.add_argument("--model", default="pag")
    ap.add_argument("--t-end", type=float, default=250e-6)
    ap.add_argument("--sample-every", type=int, default=100)
    ap.add_argument("--out", type=Path, default=Path("/tmp/front_speeds"))
    args = ap.parse_args()
    scene = PackingScene(lattice="hex", across=args.across, rows=args.rows, load="bead",
                         model=args.model, t_end=args.t_end, sample_every=args.sample_every,
                         thermo_every=1000)
    start = time.perf_counter()
    result = run_packing(scene, args.out / args.model)
    assert result is not None
    cmap = contact_map(result)
    d = cmap.diameter
    record: dict[str, object] = {"scene": {"across": args.across, "rows": args.rows,
                                           "model": args.model, "t_end": args.t_end},
                                 "wall_time_s": time.perf_counter() - start,
                                 "energy_closure": result.energy_closure()}
    for label, half in (("bins_15deg", 15.0), ("bins_5deg", 5.0)):
        record[label] = {
            f"{f.direction:g}": {
                "speed_m_per_s": round(f.speed, 1), "contacts": f.contacts,
                "reach_d": round(f.reach / d, 2),
                "band_middle_d": np.round(f.band_distance / d, 1).tolist(),
                "band_speed_m_per_s": np.round(f.band_speed, 1).tolist()}
            for f in front_speeds(cmap, scene.t_end, half_width=half)}
    print(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
