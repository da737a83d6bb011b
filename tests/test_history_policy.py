"""What the contact history keeps, and for how long (docs/pair_gran_ep.md, "Separation
policy"): yielded contacts are kept however far their beads drift; contacts that never yielded
are Hertz and get no record at all."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from tests.conftest import BRASS

Factory = Callable[..., Any]
D = 2 * BRASS["R"]
GAP = 2e-7  # m: closed in 10 us at the elastic speed below


def three_beads(max_contacts: int, v: float) -> str:
    """Beads 1-2-3 along x with small gaps; bead 1 moves at v toward the others."""
    return (
        "units si\natom_style sphere\natom_modify map array\nnewton off\nboundary f f f\n"
        "region box block -0.1 0.2 -0.05 0.05 -0.05 0.05\ncreate_box 1 box\n"
        f"create_atoms 1 single 0 0 0\ncreate_atoms 1 single {D + GAP} 0 0\n"
        f"create_atoms 1 single {2 * (D + GAP)} 0 0\n"
        f"set type 1 diameter {D}\nset type 1 density {BRASS['rho']}\n"
        f"velocity all set 0 0 0\nset atom 1 vx {v}\n"
        f"pair_style gran/ep max_contacts {max_contacts}\n"
        f"pair_coeff 1 1 pag {BRASS['E']} {BRASS['nu']} {BRASS['sigma_y']}\n"
        "neighbor 1e-3 bin\nfix move all nve\ntimestep 2e-9\n"
        "compute pair all pair gran/ep\nvariable v3 equal vx[3]\nvariable dis equal c_pair[1]\n"
    )


def run_to_end(lmp: Any, v: float) -> None:
    # long enough for bead 1 to cross the gaps and for two contacts of up to ~90 us each
    # (Hertz duration at 0.02 m/s) to pass down the row
    lmp.command(f"run {round((2 * GAP / v + 250e-6) / 2e-9)}")


def test_elastic_contacts_need_no_record(lammps_factory: Factory) -> None:
    """max_contacts 1 suffices for a bead with two elastic contacts: neither is recorded (both
    are Hertz), and the motion is the same as with room for 12."""
    v = 0.02  # Hertz overlap 0.56 um < alpha_y = 1.14 um: elastic
    runs = {}
    for cap in (1, 12):
        lmp = lammps_factory()
        lmp.commands_string(three_beads(cap, v))
        run_to_end(lmp, v)
        runs[cap] = (lmp.extract_variable("v3"), lmp.extract_variable("dis"))
    assert runs[1][0] > 0.5 * v  # the momentum went down the chain
    assert runs[1] == runs[12]   # bit for bit
    assert runs[1][1] == 0.0


def test_yielded_records_do_not_give_way(lammps_factory: Factory) -> None:
    """The same with a plastic impact: bead 2 would need two yielded records: an error."""
    lmp = lammps_factory()
    lmp.commands_string(three_beads(1, 1.0))
    with pytest.raises(Exception, match=r"atom 2 would remember more than 1 contacts"):
        run_to_end(lmp, 1.0)


def test_yielded_contact_kept_far_apart(lammps_factory: Factory) -> None:
    """Two beads collide plastically, are moved 100 radii apart (out of each other's
    neighbour lists, several list rebuilds), brought back and collide gently: the reload is
    elastic along the remembered branch (e = 1, no new dissipation)."""
    lmp = lammps_factory()
    lmp.commands_string(
        "units si\natom_style sphere\natom_modify map array\nnewton off\nboundary f f f\n"
        "region box block -1 1 -1 1 -1 1\ncreate_box 1 box\n"
        f"create_atoms 1 single 0 0 0\ncreate_atoms 1 single {D} 0 0\n"
        f"set type 1 diameter {D}\nset type 1 density {BRASS['rho']}\n"
        "velocity all set 0 0 0\nset atom 1 vx 1.0\n"
        f"pair_style gran/ep\npair_coeff 1 1 pag {BRASS['E']} {BRASS['nu']} {BRASS['sigma_y']}\n"
        "neighbor 1e-4 bin\nfix move all nve\ntimestep 1e-9\n"
        "compute pair all pair gran/ep\nvariable dis equal c_pair[1]\n"
        "variable v1 equal vx[1]\nvariable v2 equal vx[2]\nvariable gap equal x[2]-x[1]\n"
        "run 60000\n"
    )
    dissipated = lmp.extract_variable("dis")
    assert dissipated > 0.0
    far = 100 * BRASS["R"]
    lmp.commands_string(f"displace_atoms all move 0 0 0\ngroup two id 2\n"
                        f"displace_atoms two move {far} 0 0\nrun 100\n"
                        f"displace_atoms two move {-far} 0 0\n")
    gap = lmp.extract_variable("gap") - D
    u = 0.05  # well below the first rebound speed: stays on the stored elastic branch
    # the flattened beads touch again only after closing the gap and the residual overlap
    # (alpha_R = 7.9 um after the first impact, alpha_max 14 um); then ~100 us of contact
    lmp.commands_string(f"velocity all set 0 0 0\nset atom 1 vx {u}\n"
                        f"run {round(((gap + 20e-6) / u + 100e-6) / 1e-9)}\n")
    restitution = (lmp.extract_variable("v2") - lmp.extract_variable("v1")) / u
    # elastic reload and unload on one branch: 1 up to the Verlet error O((dt/t_c)^2)
    assert restitution == pytest.approx(1.0, abs=1e-6)
    assert lmp.extract_variable("dis") == pytest.approx(dissipated, rel=1e-12)
