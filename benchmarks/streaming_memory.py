"""Peak memory of analysing a long chain: the streaming analysis against a whole-history matrix.

Runs ``inputs/chain.in`` once (in-process, through :func:`granwave.core.runtime.run_input`) for
a chain of ``--beads`` beads with ``--samples`` per-contact samples, then analyses its dump in
fresh processes, each measured alone (peak of Python/numpy allocations by ``tracemalloc`` and
the process's peak resident set):

- ``streaming``: what ``granwave.chain.run_scene`` does, the per-contact results of every
  contact found frame by frame plus the default 200-contact window of histories;
- ``dense``: the baseline, what the analysis did before it streamed: the dump's snapshots
  read, then the whole samples x contacts force matrix filled from them, with its column
  maxima;
- ``import``: only importing granwave and numpy (the floor of the resident set).

Usage::

    python benchmarks/streaming_memory.py --beads 100000 --samples 2000 --out /tmp/memory.md
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np


def scene_for(beads: int, samples: int):  # noqa: ANN201 (a ChainScene)
    from granwave.chain import ChainScene

    every = 25      # 2000 samples: 250 us, the front 20 kN / 10 us pulse crosses ~60 contacts
    return ChainScene(n_beads=beads, t_end=samples * every * 5e-9, sample_every=every,
                      thermo_every=samples * every)


def simulate(beads: int, samples: int, work: Path) -> float:
    """Run the chain (writing work/contacts.dump and work/log.lammps); its wall time (s)."""
    from granwave.core.plugin import input_path
    from granwave.core.runtime import run_input

    scene = scene_for(beads, samples)
    start = time.perf_counter()
    run_input(input_path("chain.in"), scene.variables(str(work)), scene.steps,
              work / "log.lammps")
    return time.perf_counter() - start


def measure(kind: str, beads: int, samples: int, work: Path) -> dict[str, float]:
    """Analyse the dump one way, in this (fresh) process; peak memory and wall time."""
    from granwave.chain.run import _collect
    from granwave.core.contacts import ContactIndex
    from granwave.core.dumps import contact_values, read_local

    scene = scene_for(beads, samples)
    tracemalloc.start()
    start = time.perf_counter()
    if kind == "streaming":
        result = _collect(scene, work, 0, 200)
        frames, peak_force = result.times.size, float(result.peak_forces().max())
    elif kind == "dense":
        index = ContactIndex.chain(scene.n_beads)
        snaps = []
        for snap in read_local(work / "contacts.dump"):
            if not snaps or snap.step > snaps[-1].step:
                snaps.append(snap)
        forces = np.zeros((len(snaps), len(index)))
        for row, snap in enumerate(snaps):
            if snap.data.size:
                k, f = contact_values(snap, index, "force")
                forces[row, k] = f
        frames, peak_force = forces.shape[0], float(forces.max(axis=0).max())
    else:
        frames, peak_force = 0, 0.0
    wall = time.perf_counter() - start
    _, traced = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0
    return {"traced_peak_bytes": float(traced), "max_rss_bytes": rss, "wall_s": wall,
            "frames": float(frames), "peak_force": peak_force}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--beads", type=int, default=100_000)
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--out", type=Path, default=None, help="markdown table to write")
    ap.add_argument("--measure", choices=("streaming", "dense", "import"), default=None,
                    help=argparse.SUPPRESS)
    ap.add_argument("--workdir", type=Path, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure, args.beads, args.samples, args.workdir)))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        print(f"running a {args.beads}-bead chain for {args.samples} samples ...", flush=True)
        sim = simulate(args.beads, args.samples, work)
        size = (work / "contacts.dump").stat().st_size
        out = {}
        for kind in ("import", "streaming", "dense"):
            proc = subprocess.run(
                [sys.executable, __file__, "--measure", kind, "--beads", str(args.beads),
                 "--samples", str(args.samples), "--workdir", str(work)],
                check=True, capture_output=True, text=True)
            out[kind] = json.loads(proc.stdout.strip().splitlines()[-1])
            print(kind, out[kind], flush=True)
    s, d, i = out["streaming"], out["dense"], out["import"]
    assert s["frames"] == d["frames"] and s["peak_force"] == d["peak_force"]
    mib = 2.0**20
    lines = [
        f"Chain of {args.beads} beads ({args.beads - 1} contacts), {int(s['frames'])} samples "
        f"of its per-contact dump ({size / mib:.1f} MiB; LAMMPS run {sim:.1f} s).",
        "",
        "| analysis | traced peak (MiB) | peak RSS (MiB) | RSS above import (MiB) | wall (s) |",
        "|---|---|---|---|---|",
    ]
    for kind in ("streaming", "dense", "import"):
        r = out[kind]
        lines.append(f"| {kind} | {r['traced_peak_bytes'] / mib:.1f} | "
                     f"{r['max_rss_bytes'] / mib:.1f} | "
                     f"{(r['max_rss_bytes'] - i['max_rss_bytes']) / mib:.1f} | "
                     f"{r['wall_s']:.1f} |")
    lines += ["", f"dense / streaming, traced peak: "
              f"{d['traced_peak_bytes'] / s['traced_peak_bytes']:.1f}x; the whole-history "
              f"matrix alone is {d['frames'] * (args.beads - 1) * 8 / mib:.0f} MiB"]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
