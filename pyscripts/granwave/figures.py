"""Figures in the manner of the paper's: law curves (Figs. 2, 7) and chain results (Figs. 11-16).

Every function writes one PNG and returns its path. Matplotlib runs headless (Agg). ``DPI`` is
the resolution of every figure written (change it before calling, e.g. for small PNGs in docs).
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

DPI = 130


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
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


# (x/R*, value) of one run or one group of runs
Curve = tuple[np.ndarray, np.ndarray]


def _decay_law_curve(x: np.ndarray, a: float, b: float, c: float, xt: float) -> np.ndarray:
    return np.where(x < xt, a * np.exp(-b * x), c / x)


def normalised_decay(curves: dict[str, Curve], path: Path,
                     laws: dict[str, tuple[float, float, float, float]] | None = None,
                     loglog: bool = False, title: str = "Peak force decay") -> Path:
    """F_max/(E* R*^2 I~) against x/R*, with the laws of Eqs. 25-26 (cf. Figs. 13, 14).

    Parameters
    ----------
    curves : dict of str to (x, y)
        Label and points of each run (or group of runs).
    path : Path
        PNG to write.
    laws : dict of str to (a, b, C, x_t), optional
        Eq. 25 up to x_t and Eq. 26 beyond, drawn as lines.
    loglog : bool
        Log-log axes (Fig. 13 inset, Fig. 14) instead of semilog (Fig. 13).
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    xmax = max(float(np.max(x)) for x, _ in curves.values())
    ymin = min(float(np.min(y)) for _, y in curves.values())
    for name, (x, y) in curves.items():
        ax.plot(x, y, "o", ms=2.5, label=name)
    xs = np.geomspace(2.0, xmax, 400) if loglog else np.linspace(2.0, xmax, 400)
    for (name, (a, b, c, xt)), style in zip((laws or {}).items(), ["-", "--", "-.", ":"] * 2,
                                            strict=False):
        ax.plot(xs, _decay_law_curve(xs, a, b, c, xt), style, color="k", lw=1, label=name)
    ax.set_yscale("log")
    if loglog:
        ax.set_xscale("log")
    ax.set_ylim(bottom=0.3 * ymin)
    ax.set(xlabel=r"$x/R^*$", ylabel=r"$F_{max}/(E^* R^{*2} \tilde I)$", title=title)
    ax.legend(fontsize=7)
    return _save(fig, path)


def amplitude_collapse(forces: dict[str, Curve], velocities: dict[str, Curve], path: Path,
                       title: str = "One impulse, several amplitudes (cf. Fig. 14)") -> Path:
    """Peak force (top) and leading-wave velocity (bottom) of runs of one impulse (cf. Fig. 14).

    ``forces`` holds F_max/(E* R*^2 I~) and ``velocities`` v tau/R*, both against x/R*.
    """
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.5, 6.5), sharex=True)
    for name, (x, y) in forces.items():
        top.loglog(x, y, "-", lw=1, label=name)
    for name, (x, v) in velocities.items():
        bottom.loglog(x, v, "-", lw=1, label=name)
    top.set(ylabel=r"$F_{max}/(E^* R^{*2} \tilde I)$", title=title)
    bottom.set(xlabel=r"$x/R^*$", ylabel=r"$\tilde v = v\tau/R^*$")
    top.legend(fontsize=7)
    return _save(fig, path)


def wave_velocity(curves: dict[str, Curve], path: Path, impulse_exponent: float,
                  law: tuple[float, float, float, float] | None = None) -> Path:
    """Leading-wave velocity scaled by I~^q against x/R*, linear and log-log (cf. Fig. 15).

    Parameters
    ----------
    curves : dict of str to (x, v)
        v tau/R* / I~^q of each run against x/R*, already scaled.
    path : Path
        PNG to write.
    impulse_exponent : float
        q, for the axis label.
    law : (k, p, x_from, x_to), optional
        The power law k x^p fitted over [x_from, x_to], drawn on both panels.
    """
    fig, (lin, log) = plt.subplots(1, 2, figsize=(11, 4))
    for name, (x, v) in curves.items():
        lin.plot(x, v, "-", lw=0.8, label=name)
        log.loglog(x, v, "-", lw=0.8, label=name)
    if law is not None:
        k, p, lo, hi = law
        xs = np.geomspace(lo, hi, 200)
        for ax in (lin, log):
            ax.plot(xs, k * xs**p, "k--", lw=1.2, label=f"{k:.3g} x^{p:.3f}")
    label = rf"$\tilde v / \tilde I^{{{impulse_exponent:.3g}}}$"
    lin.set(xlabel=r"$x/R^*$", ylabel=label, title="Leading-wave velocity (cf. Fig. 15)")
    log.set(xlabel=r"$x/R^*$", ylabel=label, title="log-log (cf. Fig. 15 inset)")
    lin.legend(fontsize=7)
    return _save(fig, path)


def dissipation_per_contact(f_tilde: np.ndarray, e_tilde: np.ndarray, path: Path,
                            law: Curve | None = None,
                            quadratics: dict[str, tuple[float, float, float]] | None = None,
                            ) -> Path:
    """Dissipation per contact against peak force, normalised (cf. Eq. 27).

    Parameters
    ----------
    f_tilde, e_tilde : ndarray
        F_max/F_y and E_dis/(F_y alpha_y) of the chain's contacts.
    path : Path
        PNG to write.
    law : (f_tilde, e_tilde), optional
        The contact law's exact cycle dissipation.
    quadratics : dict of str to (d0, d1, d2), optional
        Quadratics d0 + d1 F~ + d2 F~^2 (normalised) to draw.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.loglog(f_tilde, e_tilde, "o", ms=2, alpha=0.5, label="chain contacts")
    if law is not None:
        ax.loglog(*law, "k-", lw=1, label="law, exact cycle")
    fs = np.geomspace(float(np.min(f_tilde)), float(np.max(f_tilde)), 300)
    for (name, (d0, d1, d2)), style in zip((quadratics or {}).items(), ["--", "-.", ":"] * 2,
                                           strict=False):
        e = d0 + d1 * fs + d2 * fs**2
        ax.loglog(fs[e > 0], e[e > 0], style, lw=1.2, label=name)
    ax.set(xlabel=r"$F_{max}/F_y$", ylabel=r"$E_{dis}/(F_y \alpha_y)$",
           title="Dissipation per contact (cf. Eq. 27)")
    ax.legend(fontsize=7)
    return _save(fig, path)


def total_dissipation(profiles: dict[str, tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]],
                      path: Path) -> Path:
    """Cumulative dissipation along the chain, simulated and predicted (cf. Fig. 16).

    Parameters
    ----------
    profiles : dict of str to (x, simulated, predictions)
        For each run: x/R* of the contacts, the cumulative dissipation (J) and named
        predictions (J) at the same contacts.
    path : Path
        PNG to write.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    styles = ["--", "-.", ":", (0, (5, 1, 1, 1))]
    for name, (x, sim, preds) in profiles.items():
        line, = ax.semilogy(x, sim, "-", lw=1.8, label=f"{name}: simulation")
        for (pname, p), style in zip(preds.items(), styles * 2, strict=False):
            shown = p > 0       # an integral from the first contact is 0 there
            ax.semilogy(x[shown], p[shown], linestyle=style, color=line.get_color(), lw=1,
                        label=f"{name}: {pname}")
    ax.set(xlabel=r"$x/R^*$", ylabel="total dissipation up to x (J)",
           title="Total dissipation along the chain (cf. Fig. 16)")
    ax.legend(fontsize=6)
    return _save(fig, path)
