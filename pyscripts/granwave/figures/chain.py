"""Figures of chain runs: force histories, x-t force maps, peak decay, energy budget
(cf. the paper's Figs. 11-13)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

from granwave.chain.results import ChainResult
from granwave.core.wall import wall_energy
from granwave.figures.common import save


def force_history(results: dict[str, ChainResult], contacts: Sequence[int], path: Path) -> Path:
    """Force against time at chosen contacts (1-based), one line style per run (cf. Fig. 11)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    styles = ["-", ":", "--", "-."]
    for style, (name, run) in zip(styles * 4, results.items(), strict=False):
        for c in contacts:
            ax.plot(run.times * 1e6, run.forces[:, c - 1] / 1e3, style,
                    label=f"{name}, contact {c}")
    ax.set(xlabel="time (us)", ylabel="contact force (kN)", title="Force history (cf. Fig. 11)")
    ax.legend(fontsize=8)
    return save(fig, path)


def force_map(results: dict[str, ChainResult], path: Path) -> Path:
    """x-t maps of the contact force, log colour scale (cf. Fig. 12)."""
    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, (name, run) in zip(axes, results.items(), strict=True):
        top = run.forces.max() / 1e3
        mesh = ax.pcolormesh(np.arange(1, run.forces.shape[1] + 1), run.times * 1e6,
                             np.maximum(run.forces / 1e3, 1e-4 * top), shading="auto",
                             cmap="viridis", norm=LogNorm(vmin=1e-3 * top, vmax=top))
        fig.colorbar(mesh, ax=ax, label="force (kN)")
        ax.set(xlabel="contact", title=f"{name}: x-t force map (cf. Fig. 12)")
    axes[0].set_ylabel("time (us)")
    return save(fig, path)


def peak_decay(results: dict[str, ChainResult], path: Path, loglog: bool = False) -> Path:
    """Peak force along the chain, semilog (cf. Fig. 13) or log-log (cf. Fig. 14)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, run in results.items():
        peak = np.where(run.reached(), run.peak_forces(), np.nan)
        plot = ax.loglog if loglog else ax.semilogy
        plot(np.arange(1, peak.size + 1), peak, "o", ms=3, label=name)
    ax.set(xlabel="contact", ylabel="peak force (N)",
           title="Peak force along the chain" + (" (log-log)" if loglog else ""))
    ax.legend()
    return save(fig, path)


def energy_budget(run: ChainResult, path: Path, title: str = "Energy budget") -> Path:
    """Kinetic, elastic and dissipated energy, the load's work and, with a wall, what its
    contact stores and dissipated, against time."""
    fig, ax = plt.subplots(figsize=(6, 4))
    t = np.asarray(run.thermo["Time"]) * 1e6
    work = "striker's initial kinetic energy" if run.scene.striker else "work of the pulse"
    for key, label in [("c_ke", "kinetic"), ("PotEng", "elastic (pe)"),
                       ("v_dissipated", "dissipated"), ("v_work", work)]:
        ax.plot(t, run.thermo[key], label=label)
    if run.wall is not None:
        ax.plot(t, wall_energy(run.thermo), label="at the wall (stored + dissipated)")
    ax.set(xlabel="time (us)", ylabel="energy (J)", title=title)
    ax.legend()
    return save(fig, path)
