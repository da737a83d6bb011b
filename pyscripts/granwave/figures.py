"""Figures in the manner of the paper's: law curves (Figs. 2, 7) and chain results (Figs. 11-13).

Every function writes one PNG and returns its path. Matplotlib runs headless (Agg).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from granwave.driver import ChainResult  # noqa: E402
from granwave.law import ContactLaw  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def law_curves(path: Path, E: float = 115e9, nu: float = 0.30, sigma_y: float = 550e6,
               rstar: float = 4.7625e-3 / 2, unload_at: Sequence[float] = (100, 300, 500, 700),
               ) -> Path:
    """Loading and unloading curves of pag (both forms), thornton and hertz (cf. Fig. 2)."""
    pag = ContactLaw("pag", E, nu, sigma_y)
    ay, fy = pag.alpha_y(rstar), pag.force_y(rstar)
    a = np.linspace(0.0, 800.0, 4001) * ay
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for model, form, style in [("pag", "printed", "-"), ("pag", "continuous", "--"),
                               ("thornton", "printed", "-."), ("hertz", "printed", ":")]:
        law = ContactLaw(model, E, nu, sigma_y, pag_form=form)
        label = model if model != "pag" else f"pag ({form})"
        ax.plot(a / ay, law.loading_force(rstar, a) / fy, style, label=label)
        if model == "hertz":
            continue
        for am in unload_at:
            b = law.branch(rstar, am * ay)
            u = np.linspace(b.alpha_r, b.alpha_max, 200)
            f, _ = law.force(rstar, u, b.alpha_max)
            ax.plot(u / ay, f / fy, style, color=ax.lines[-1].get_color(), lw=0.8)
    ax.set(xlabel=r"$\alpha/\alpha_y$", ylabel=r"$F/F_y$", ylim=(0, 5000),
           title=f"Contact laws, sigma_y = {sigma_y / 1e6:.0f} MPa (cf. Fig. 2)")
    ax.legend()
    return _save(fig, path)


def residual_curve(path: Path, E: float = 115e9, nu: float = 0.30,
                   sigma_y: float = 550e6, rstar: float = 4.7625e-3 / 2) -> Path:
    """Residual overlap against alpha_max, both PAG forms and Thornton (cf. Fig. 7)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    am = np.linspace(1.0, 800.0, 800)
    for model, form in [("pag", "printed"), ("pag", "continuous"), ("thornton", "printed")]:
        law = ContactLaw(model, E, nu, sigma_y, pag_form=form)
        ay = law.alpha_y(rstar)
        ar = [law.branch(rstar, x * ay).alpha_r / ay for x in am]
        ax.plot(am, ar, label=model if model != "pag" else f"pag ({form})")
    ax.set(xlabel=r"$\alpha_{max}/\alpha_y$", ylabel=r"$\alpha_R/\alpha_y$",
           title="Residual overlap (cf. Fig. 7)")
    ax.legend()
    return _save(fig, path)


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
    return _save(fig, path)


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
    return _save(fig, path)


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
    return _save(fig, path)


def energy_budget(run: ChainResult, path: Path, title: str = "Energy budget") -> Path:
    """Kinetic, elastic and dissipated energy and the pulse's work against time."""
    fig, ax = plt.subplots(figsize=(6, 4))
    t = np.asarray(run.thermo["Time"]) * 1e6
    for key, label in [("c_ke", "kinetic"), ("PotEng", "elastic (pe)"),
                       ("v_dissipated", "dissipated"), ("v_work", "work of the pulse")]:
        ax.plot(t, run.thermo[key], label=label)
    ax.set(xlabel="time (us)", ylabel="energy (J)", title=title)
    ax.legend()
    return _save(fig, path)
