"""The adaptive step (fix dt/gran_ep) against the fixed automatic step, on Table 1 runs.

For each run (800 brass beads, impulse 0.4/pi N s, the paper's Table 1 amplitudes), three
chains: the fixed automatic step for ``target_error`` (``ChainScene(target_error=e)``), the
adaptive step for the same target (``adaptive=True``, starting from that step) and a reference
at a tenth of the fixed step. Reported: the peak-force error against the reference over the
contacts whose peak is final by ``t_end`` (largest, 90th percentile and median), the energy balance
(largest |ke + pe + dissipated - work| / work), steps, wall time and the cost ratio adaptive /
fixed, measured in this one script. Per-contact samples are taken every step of the fixed and
adaptive runs and every 10th of the reference's (the same sampling times), so that the peaks
measure the integration, not the sampling. Usage::

    python benchmarks/adaptive_step.py --t-end 4e-3 --out docs/figures/adaptive_step.md
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from granwave.chain import ChainScene, run_scene
from granwave.chain.results import ChainResult

IMPULSE = 0.4 / np.pi
AMPLITUDES = (2e4, 2e3)


def timed(scene: ChainScene, work: Path) -> tuple[ChainResult, float]:
    start = time.perf_counter()
    result = run_scene(scene, work, window_contacts=0)
    return result, time.perf_counter() - start


def final_contacts(ref: ChainResult, t_end: float) -> np.ndarray:
    """Contacts whose peak is final: the reference's leading front (1 % of the peak) reached
    them before 0.7 t_end (as the time-step study's peaks before 0.8 t_end)."""
    with np.errstate(invalid="ignore"):
        return np.flatnonzero(ref.reached() & (ref.arrival_times() < 0.7 * t_end))


def compare(p: float, n_beads: int, t_end: float, target: float, work: Path,
            adaptive_targets: tuple[float, ...] = ()) -> dict:
    pulse = np.pi * IMPULSE / (2.0 * p)
    base = ChainScene(n_beads=n_beads, P=p, T=pulse, t_end=t_end, sample_every=1,
                      thermo_every=10, target_error=target)
    fixed, t_fixed = timed(base, work / "fixed")
    adaptive, t_adaptive = timed(base.with_(adaptive=True), work / "adaptive")
    ref_scene = ChainScene(n_beads=n_beads, P=p, T=pulse, t_end=t_end,
                           dt=base.dt / 10, sample_every=10, thermo_every=100)
    ref, _ = timed(ref_scene, work / "reference")
    keep = final_contacts(ref, t_end)
    row = {"P_N": p, "T_s": base.T, "t_end_s": t_end, "target_error": target,
           "fixed_dt_s": base.dt, "contacts_compared": int(keep.size)}
    runs = [("fixed", fixed, t_fixed), ("adaptive", adaptive, t_adaptive)]
    for e in adaptive_targets:
        # the adaptive step for another target, as ChainScene(target_error=e, adaptive=True)
        # gives it (its first step the rule's for e)
        res, wall = timed(base.with_(adaptive=True, target_error=e, dt=None),
                          work / f"adaptive_{e:g}")
        runs.append((f"adaptive e={e:g}", res, wall))
    row["runs"] = [name for name, _, _ in runs]
    for name, res, wall in runs:
        err = np.abs(res.peak_forces()[keep] / ref.peak_forces()[keep] - 1.0)
        dts = np.asarray(res.thermo.get("Dt", [base.dt]))
        row[name] = {"max_peak_error": float(err.max()),
                     "p90_peak_error": float(np.quantile(err, 0.9)),
                     "median_peak_error": float(np.median(err)),
                     "energy_closure": res.energy_closure(),
                     "steps": int(res.thermo["Step"][-1]), "wall_s": wall,
                     "dt_min_s": float(dts.min()), "dt_max_s": float(dts.max()),
                     "dt_final_s": float(dts[-1])}
    for name in row["runs"][1:]:
        row[name]["step_ratio"] = row[name]["steps"] / row["fixed"]["steps"]
        row[name]["cost_ratio"] = row[name]["wall_s"] / t_fixed
    # dt over time of the adaptive run, for the record (about 20 points)
    th = adaptive.thermo
    idx = np.unique(np.linspace(0, len(th["Time"]) - 1, 21).round().astype(int))
    row["adaptive_dt_over_time"] = [[th["Time"][k], th["Dt"][k]] for k in idx]
    return row


def markdown(rows: list[dict]) -> str:
    out = ["| P (N) | T (us) | t_end (ms) | run | steps | wall (s) | steps, wall / fixed | "
           "peak error max / 90 % / median | energy closure | dt min-max (ns) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for name in r["runs"]:
            m = r[name]
            ratio = (f"{m['step_ratio']:.3f}, {m['cost_ratio']:.3f}" if "step_ratio" in m
                     else "1, 1")
            out.append(f"| {r['P_N']:g} | {r['T_s'] * 1e6:.3g} | {r['t_end_s'] * 1e3:.3g} | "
                       f"{name} | {m['steps']} | {m['wall_s']:.2f} | {ratio} | "
                       f"{m['max_peak_error']:.2g} / {m['p90_peak_error']:.2g} / "
                       f"{m['median_peak_error']:.2g} | "
                       f"{m['energy_closure']:.2g} | {m['dt_min_s'] * 1e9:.3g}-"
                       f"{m['dt_max_s'] * 1e9:.3g} |")
    return "\n".join(out) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--beads", type=int, default=800)
    ap.add_argument("--t-end", type=float, default=4e-3)
    ap.add_argument("--target-error", type=float, default=1e-3)
    ap.add_argument("--P", type=float, nargs="+", default=list(AMPLITUDES))
    ap.add_argument("--adaptive-targets", type=float, nargs="*", default=[3e-4],
                    help="further targets for the adaptive step alone")
    ap.add_argument("--out", type=Path, default=None, help="markdown table (and .json beside)")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for p in args.P:
            rows.append(compare(p, args.beads, args.t_end, args.target_error,
                                Path(tmp) / f"P{p:g}", tuple(args.adaptive_targets)))
            print(markdown(rows[-1:]), flush=True)
    text = markdown(rows)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        args.out.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    print(text)


if __name__ == "__main__":
    main()
