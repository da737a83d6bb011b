"""Chains in the sweep store: the :class:`~granwave.core.store.SceneKind` of chain runs."""

from __future__ import annotations

from granwave.chain.results import ChainResult
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core.store import SceneKind

# the code between a scene and its stored numbers besides the plugin and chain.in: the scene's
# -var settings, bead radii and beads data file (and the beads file reader), the run in chunks
# (and its checkpoints), the in-process samples, the log reader, the streaming analysis, a
# wall's record (and the samples' file format it shares with sensors) and the result's arrays
# (tests/test_sweep.py checks that chain.run imports no other module that could change them)
ANALYSIS = ("granwave.chain.scene", "granwave.chain.run", "granwave.chain.results",
            "granwave.chain.data", "granwave.core.beads",
            "granwave.core.runtime", "granwave.core.checkpoint", "granwave.core.samples",
            "granwave.core.logs", "granwave.core.contacts", "granwave.core.streaming",
            "granwave.core.wall", "granwave.core.sensors")

CHAIN = SceneKind(name="chain", scene_type=ChainScene, result_type=ChainResult, run=run_scene,
                  input_name="chain.in", analysis=ANALYSIS)
