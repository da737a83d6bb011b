"""Chains in the sweep store: the :class:`~granwave.core.store.SceneKind` of chain runs."""

from __future__ import annotations

from granwave.chain.results import ChainResult
from granwave.chain.run import run_scene
from granwave.chain.scene import ChainScene
from granwave.core.store import SceneKind

CHAIN = SceneKind(name="chain", scene_type=ChainScene, result_type=ChainResult, run=run_scene,
                  input_name="chain.in")
