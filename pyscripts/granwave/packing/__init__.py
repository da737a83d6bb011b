"""Planar packings of spheres: lattices and disordered packings hit by a pulse or a striker.

>>> from granwave.packing import PackingScene, run_packing   # doctest: +SKIP
"""

from granwave.packing.results import PackingResult
from granwave.packing.run import run_packing
from granwave.packing.scene import PackingScene

__all__ = ["PackingResult", "PackingScene", "run_packing"]
