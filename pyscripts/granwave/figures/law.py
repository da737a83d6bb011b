"""Curves of the contact laws themselves (cf. the paper's Figs. 2 and 7)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granwave.core.material import BRASS, Material
from granwave.figures.common import save


def law_curves(path: Path, material: Material = BRASS, rstar: float = 4.7625e-3 / 2,
               unload_at: Sequence[float] = (100, 300, 500, 700)) -> Path:
    """Loading and unloading curves of pag (both forms), thornton and hertz (cf. Fig. 2)."""
    pag = material.law("pag")
    ay, fy = pag.alpha_y(rstar), pag.force_y(rstar)
    a = np.linspace(0.0, 800.0, 4001) * ay
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for model, form, style in [("pag", "printed", "-"), ("pag", "continuous", "--"),
                               ("thornton", "printed", "-."), ("hertz", "printed", ":")]:
        law = material.law(model, form)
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
           title=f"Contact laws, sigma_y = {material.sigma_y / 1e6:.0f} MPa (cf. Fig. 2)")
    ax.legend()
    return save(fig, path)


def residual_curve(path: Path, material: Material = BRASS, rstar: float = 4.7625e-3 / 2,
                   ) -> Path:
    """Residual overlap against alpha_max, both PAG forms and Thornton (cf. Fig. 7)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    am = np.linspace(1.0, 800.0, 800)
    for model, form in [("pag", "printed"), ("pag", "continuous"), ("thornton", "printed")]:
        law = material.law(model, form)
        ay = law.alpha_y(rstar)
        ar = [law.branch(rstar, x * ay).alpha_r / ay for x in am]
        ax.plot(am, ar, label=model if model != "pag" else f"pag ({form})")
    ax.set(xlabel=r"$\alpha_{max}/\alpha_y$", ylabel=r"$\alpha_R/\alpha_y$",
           title="Residual overlap (cf. Fig. 7)")
    ax.legend()
    return save(fig, path)
