"""The include file of a packing's materials (``inputs/packing.in -var materials FILE``).

``inputs/packing.in`` builds the packing (or reads it) with every bead of ``--material`` (atom
type 1, or a stored packing's own types) and, with ``-var materials FILE -var mtypes M``, then
includes FILE, which gives the beads a materials file names their materials: per other
material one atom type (after the packing's own), its beads' IDs, their density (so their
masses) and its ``pair_coeff I I`` (gran/ep, for the scene's model); unlike types are mixed by
gran/ep's rule. An ``lmp -in`` user runs the same packing with the same two variables.
"""

from __future__ import annotations

from pathlib import Path

from granwave.core.beads import pair_coeff_args
from granwave.packing.scene import PackingScene


def write_materials(scene: PackingScene, path: str | Path, base: int = 1) -> Path:
    """Write the include file of ``scene``'s materials (it must have some of another material
    than ``scene.material``) to ``path``; ``base`` is the packing's own atom types (1 for a
    lattice, a stored packing's ``types``)."""
    types = scene.atom_types()
    if not types:
        raise ValueError("write_materials needs a scene with materials other than its beads'")
    assert scene.materials is not None
    lines = [f"# granwave packing --materials: {len(types)} material(s) beyond the beads' "
             f"(types {base + 1}..{base + len(types)}), {scene.model} law; read by "
             f"inputs/packing.in -var materials FILE -var mtypes {len(types)}"]
    for k, m in enumerate(types, start=base + 1):
        ids = [i for i, mi in scene.materials if mi == m]
        lines += [f"group          gw_material id {' '.join(map(str, ids))}",
                  f"set            group gw_material type {k}",
                  f"set            group gw_material density {m.rho!r}",
                  "group          gw_material delete",
                  f"pair_coeff     {k} {k} {pair_coeff_args(m, scene.model)}"]
    p = Path(path)
    p.write_text("\n".join(lines) + "\n")
    return p
