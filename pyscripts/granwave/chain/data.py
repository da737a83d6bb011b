"""The LAMMPS data file of a chain of beads of more than one kind (``inputs/chain.in -var
profile data -var beads FILE``).

It holds the beads (atoms 1..N from the loaded end, just touching: :func:`bead_centres`
without the gap, which ``chain.in`` adds as for its own profiles), one atom type per material
(:meth:`ChainScene.atom_types`: the beads' distinct materials, then the striker's if it is
another) and each type's ``Pair Coeffs`` (``pair_coeff I I`` of gran/ep for the scene's model);
unlike types are mixed by gran/ep's rule. An ``lmp -in`` user runs the same chain with
``lmp -in inputs/chain.in -var profile data -var beads FILE`` and the settings the file's
first line lists (the model; a striker's ``load``, ``v``, ``Rs``, ``rho_s`` and ``stype``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from granwave.chain.results import bead_centres
from granwave.chain.scene import ChainScene
from granwave.core.beads import pair_coeff_args


def write_chain_data(scene: ChainScene, path: str | Path) -> Path:
    """Write the data file of ``scene`` (which must have ``beads``) to ``path``.

    Numbers are written as ``repr`` (they read back exactly), so the masses LAMMPS computes,
    4/3 pi (d/2)^3 rho, are those of the beads' radii and densities.
    """
    if scene.beads is None:
        raise ValueError("write_chain_data needs a scene with beads (a beads file)")
    types = scene.atom_types()
    n = scene.n_beads
    r = np.asarray(scene.radii(), dtype=float)
    # just touching: chain.in adds the gap, (id - 1) gap_rel 2 R, as for its own profiles
    x = bead_centres(list(r))
    rbig = float(max(r.max(), scene.striker_r if scene.striker else 0.0))
    # room around the beads (chain.in makes room for a striker before bead 1)
    xlo = float(x[0] - r[0]) - 2.0 * rbig
    xhi = float(x[-1] + r[-1]) + 2.0 * rbig
    lines = [
        f"granwave chain: {n} beads of {len(types)} material(s); inputs/chain.in -var profile data "
        f"-var beads FILE -var model {scene.model} -var pag_form {scene.pag_form}"
        + (f" -var load striker -var v {scene.v!r} -var Rs {scene.striker_r!r} -var rho_s "
           f"{scene.striker_mat.rho!r} -var stype {types.index(scene.striker_mat) + 1}"
           if scene.striker else ""),
        "",
        f"{n} atoms",
        f"{len(types)} atom types",
        "",
        f"{xlo!r} {xhi!r} xlo xhi",
        f"{-2.0 * rbig!r} {2.0 * rbig!r} ylo yhi",
        f"{-2.0 * rbig!r} {2.0 * rbig!r} zlo zhi",
        "",
        f"Pair Coeffs # gran/ep {scene.model}",
        "",
        *(f"{k} {pair_coeff_args(m, scene.model)}" for k, m in enumerate(types, start=1)),
        "",
        "Atoms # sphere",
        "",
    ]
    mats = scene.bead_materials()
    for i in range(n):
        m = mats[i]
        lines.append(f"{i + 1} {types.index(m) + 1} {2.0 * float(r[i])!r} {m.rho!r} "
                     f"{float(x[i])!r} 0.0 0.0")
    p = Path(path)
    p.write_text("\n".join(lines) + "\n")
    return p

