"""The chain demo: an elastic and an elasto-plastic brass chain hit by the same pulse.

Runs ``inputs/chain.in`` twice in-process (``hertz`` and ``pag``), then writes figures in the
manner of the paper's Figs. 11-13 and a ``summary.json``::

    python -m granwave.demo --out out/demo
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.dumps import read_local
from granwave.logs import parse_thermo
from granwave.plugin import input_path
from granwave.runtime import new_lammps


@dataclass
class ChainRun:
    """Per-contact force histories and energies of one chain run."""

    model: str
    times: NDArray[np.float64]         # dump times (s)
    forces: NDArray[np.float64]        # [dump, contact] normal force (N); contact k joins k, k+1
    thermo: dict[str, list[float]]

    def peak_forces(self) -> NDArray[np.float64]:
        """Largest force seen at each contact."""
        return self.forces.max(axis=0)


def run_chain(model: str, out: Path, n: int, p: float, t: float, dt: float, t_end: float,
              dump_every: int) -> ChainRun:
    """Run inputs/chain.in for one model; return its contact forces and thermo output."""
    out.mkdir(parents=True, exist_ok=True)
    variables = {"model": model, "N": n, "P": p, "T": t, "dt": dt, "t_end": t_end,
                 "dump_every": dump_every, "thermo_every": max(1, round(t_end / dt / 200)),
                 "out": str(out)}
    args = ["-log", str(out / "log.lammps"), "-screen", "none", "-nocite"]
    for key, value in variables.items():
        args += ["-var", key, str(value)]
    lmp = new_lammps(args)
    try:
        lmp.file(input_path("chain.in"))
    finally:
        lmp.close()
    frames = list(read_local(out / "contacts.dump"))
    forces = np.zeros((len(frames), n - 1))
    for row, frame in enumerate(frames):
        if frame.data.size:
            k = np.minimum(frame.column("c_pid[1]"), frame.column("c_pid[2]")).astype(int) - 1
            forces[row, k] = frame.column("c_contact[3]")
    times = np.array([f.step for f in frames]) * dt
    thermo = parse_thermo((out / "log.lammps").read_text())
    return ChainRun(model, times, forces, thermo)


def plot(runs: dict[str, ChainRun], out: Path, contacts: list[int]) -> list[Path]:
    """Write the demo figures; return their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    written: list[Path] = []
    style = {"hertz": ":", "pag": "-"}

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, run in runs.items():
        for c in contacts:
            ax.plot(run.times * 1e6, run.forces[:, c - 1] / 1e3, style.get(name, "-"),
                    label=f"{name}, contact {c}")
    ax.set(xlabel="time (us)", ylabel="contact force (kN)", title="Force history (cf. Fig. 11)")
    ax.legend(fontsize=8)
    written.append(out / "force_history.png")
    fig.savefig(written[-1], dpi=130, bbox_inches="tight")
    plt.close(fig)

    fig, axes = plt.subplots(1, len(runs), figsize=(11, 4), sharey=True)
    for ax, (name, run) in zip(np.atleast_1d(axes), runs.items(), strict=True):
        top = run.forces.max() / 1e3
        mesh = ax.pcolormesh(np.arange(1, run.forces.shape[1] + 1), run.times * 1e6,
                             np.maximum(run.forces / 1e3, 1e-4 * top), shading="auto",
                             cmap="viridis", norm=LogNorm(vmin=1e-3 * top, vmax=top))
        fig.colorbar(mesh, ax=ax, label="force (kN)")
        ax.set(xlabel="contact", title=f"{name}: x-t force map (cf. Fig. 12)")
    np.atleast_1d(axes)[0].set_ylabel("time (us)")
    written.append(out / "force_map.png")
    fig.savefig(written[-1], dpi=130, bbox_inches="tight")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, run in runs.items():
        peak = run.peak_forces()
        peak = np.where(peak > 1e-3 * peak.max(), peak, np.nan)    # contacts the wave reached
        ax.semilogy(np.arange(1, peak.size + 1), peak, "o" if name == "pag" else "d",
                    ms=3, label=name)
    ax.set(xlabel="contact", ylabel="peak force (N)", title="Peak force along the chain")
    ax.legend()
    written.append(out / "peak_force.png")
    fig.savefig(written[-1], dpi=130, bbox_inches="tight")
    plt.close(fig)

    run = runs["pag"]
    fig, ax = plt.subplots(figsize=(6, 4))
    t = np.array(run.thermo["Time"]) * 1e6
    for key, label in [("c_ke", "kinetic"), ("PotEng", "elastic (pe)"),
                       ("v_dissipated", "dissipated"), ("v_work", "work of the pulse")]:
        ax.plot(t, run.thermo[key], label=label)
    ax.set(xlabel="time (us)", ylabel="energy (J)", title="Energy budget, pag chain")
    ax.legend()
    written.append(out / "energy.png")
    fig.savefig(written[-1], dpi=130, bbox_inches="tight")
    plt.close(fig)
    return written


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point of the demo."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/demo"), help="output directory")
    ap.add_argument("--beads", type=int, default=100, help="beads in the chain (default 100)")
    ap.add_argument("--P", type=float, default=20e3, help="pulse amplitude in N (default 20e3)")
    ap.add_argument("--T", type=float, default=10e-6, help="pulse duration in s (default 1e-5)")
    ap.add_argument("--dt", type=float, default=5e-9, help="time step in s (default 5e-9)")
    ap.add_argument("--t-end", type=float, default=800e-6, help="simulated time in s")
    ap.add_argument("--dump-every", type=int, default=50, help="steps between force samples")
    args = ap.parse_args(argv)
    if args.beads < 2:
        ap.error(f"--beads must be at least 2, got {args.beads}")
    for name in ("P", "T", "dt", "t_end"):
        if not getattr(args, name) > 0:
            ap.error(f"--{name.replace('_', '-')} must be > 0, got {getattr(args, name)}")
    if args.dump_every < 1:
        ap.error(f"--dump-every must be >= 1, got {args.dump_every}")

    runs: dict[str, ChainRun] = {}
    for model in ("hertz", "pag"):
        start = time.perf_counter()
        print(f"granwave demo: running the {model} chain ({args.beads} beads, "
              f"{round(args.t_end / args.dt)} steps) ...", flush=True)
        runs[model] = run_chain(model, args.out / model, args.beads, args.P, args.T, args.dt,
                                args.t_end, args.dump_every)
        print(f"  done in {time.perf_counter() - start:.1f} s", flush=True)
    figures = plot(runs, args.out, contacts=[c for c in (5, 10, 20) if c < args.beads])

    pag = runs["pag"].thermo
    work = np.array(pag["v_work"])
    closure = np.abs(np.array(pag["v_balance"])) / work[-1]
    summary = {
        "beads": args.beads, "P": args.P, "T": args.T, "dt": args.dt, "t_end": args.t_end,
        "peak_force_hertz": runs["hertz"].peak_forces().tolist(),
        "peak_force_pag": runs["pag"].peak_forces().tolist(),
        "work_J": float(work[-1]),
        "dissipated_J": float(pag["v_dissipated"][-1]),
        "max_energy_closure_error_over_work": float(closure.max()),
        "figures": [str(f) for f in figures],
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"granwave demo: work {summary['work_J']:.4f} J, dissipated "
          f"{summary['dissipated_J']:.4f} J, energy closure error "
          f"{summary['max_energy_closure_error_over_work']:.2e} of the work")
    for f in figures:
        print(f"  wrote {f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
