"""Figures of the paper's laws from many runs: normalised decay, collapse, wave velocity,
dissipation (cf. the paper's Figs. 13-16 and Eq. 27)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granwave.figures.common import save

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
    return save(fig, path)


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
    return save(fig, path)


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
    return save(fig, path)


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
    return save(fig, path)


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
    return save(fig, path)
