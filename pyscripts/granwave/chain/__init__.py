"""The 1-D bead chain: its scene, runs through ``inputs/chain.in``, results and reference solver.

>>> from granwave.chain import ChainScene, run_scene   # doctest: +SKIP
"""

from granwave.chain.calibrate import calibrated_scene
from granwave.chain.results import ChainResult
from granwave.chain.run import run_scene, run_with_progress
from granwave.chain.scene import ChainScene

__all__ = ["ChainResult", "ChainScene", "calibrated_scene", "run_scene", "run_with_progress"]
