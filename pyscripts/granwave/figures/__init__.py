"""Figures: shared helpers (:mod:`~granwave.figures.common`), contact-law curves
(:mod:`~granwave.figures.law`), chain runs (:mod:`~granwave.figures.chain`) and the paper's
reproduction (:mod:`~granwave.figures.paper2013`). Matplotlib runs headless (Agg)."""

import matplotlib

matplotlib.use("Agg")
