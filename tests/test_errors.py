"""Bad input to pair gran/ep is a LAMMPS error that names the problem, never a crash.

Every case runs in-process: a LAMMPS error arrives as a Python ``Exception`` carrying LAMMPS'
message, which the tests match. Warnings are read from a log file (the in-process instances
have no screen).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR

from tests.conftest import BRASS, run_lmp

Factory = Callable[..., Any]

E, NU, SY = BRASS["E"], BRASS["nu"], BRASS["sigma_y"]
R = BRASS["R"]
D = 2.0 * R
RSTAR = 0.5 * R  # effective radius of two equal beads

COEFFS = {
    "pag": f"pag {E} {NU} {SY}",
    "thornton": f"thornton {E} {NU} {SY}",
    "hertz": f"hertz {E} {NU}",
}


def beads(
    centres: list[float],
    *,
    units: str = "si",
    style: str = "sphere",
    newton: str = "off",
    ntypes: int = 1,
    types: list[int] | None = None,
    pair: str = "pair_style gran/ep",
    coeffs: tuple[str, ...] = (f"pair_coeff 1 1 {COEFFS['pag']}",),
) -> str:
    """Beads of radius ``R`` (brass) with centres at ``(x, 0, 0)`` in a fixed box, as input
    lines up to the pair coefficients. The numbers are read in the unit style's own units."""
    half = 0.05
    lines = [
        f"units {units}",
        f"atom_style {style}",
        "atom_modify map array",
        f"newton {newton}",
        "boundary f f f",
        f"region box block {-half} {half} {-half} {half} {-half} {half}",
        f"create_box {ntypes} box",
    ]
    for k, x in enumerate(centres):
        t = types[k] if types else 1
        lines.append(f"create_atoms {t} single {x} 0 0 units box")
    if style == "sphere":
        lines += [f"set type * diameter {D}", "set type * density 8500"]
    else:
        lines.append("mass * 1.0")
    lines += [pair, *coeffs]
    return "\n".join(lines) + "\n"


def touching_pair(alpha_over_rstar: float = 1e-4, **kwargs: Any) -> str:
    """Two beads along x overlapping by ``alpha_over_rstar * R*``."""
    return beads([0.0, D - alpha_over_rstar * RSTAR], **kwargs)


def fails(lmp: Any, script: str, pattern: str) -> None:
    with pytest.raises(Exception, match=pattern):
        lmp.commands_string(script)


def warnings(log: Path, pattern: str) -> list[str]:
    return [line for line in log.read_text().splitlines() if re.search(pattern, line)]


# --------------------------------------------------------------------- pair_coeff


def test_unknown_model(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair(coeffs=(f"pair_coeff 1 1 plastic {E} {NU} {SY}",)),
        r"Unknown gran/ep model plastic: expected pag, thornton or hertz",
    )


@pytest.mark.parametrize(
    ("model", "values", "expected"),
    [
        ("pag", f"{E} {NU}", 3),
        ("pag", f"{E} {NU} {SY} 1.0", 3),
        ("thornton", f"{E}", 3),
        ("thornton", f"{E} {NU} {SY} {SY}", 3),
        ("hertz", f"{E}", 2),
        ("hertz", f"{E} {NU} {SY}", 2),
        ("pag", "", 3),
    ],
)
def test_wrong_number_of_coefficients(
    lammps_factory: Factory, model: str, values: str, expected: int
) -> None:
    got = len(values.split())
    fails(
        lammps_factory(),
        touching_pair(coeffs=(f"pair_coeff 1 1 {model} {values}",)),
        rf"Pair coeff {model} for gran/ep expects {expected} values after the model "
        rf"\(E nu( sigma_y)?\), got {got}",
    )


def test_no_model(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair(coeffs=("pair_coeff 1 1",)),
        r"Pair coeff for gran/ep expects: I J model E nu \[sigma_y\], got 2 values",
    )


@pytest.mark.parametrize("model", ["pag", "thornton", "hertz"])
@pytest.mark.parametrize("e_mod", ["0", "-1e9", "0.0"])
def test_modulus_must_be_positive(lammps_factory: Factory, model: str, e_mod: str) -> None:
    values = COEFFS[model].split()
    values[1] = e_mod
    fails(
        lammps_factory(),
        touching_pair(coeffs=("pair_coeff 1 1 " + " ".join(values),)),
        r"Young's modulus E must be > 0, got",
    )


@pytest.mark.parametrize("model", ["pag", "thornton", "hertz"])
@pytest.mark.parametrize("nu", ["-1", "-1.5", "0.5", "0.7"])
def test_poisson_ratio_range(lammps_factory: Factory, model: str, nu: str) -> None:
    values = COEFFS[model].split()
    values[2] = nu
    fails(
        lammps_factory(),
        touching_pair(coeffs=("pair_coeff 1 1 " + " ".join(values),)),
        r"Poisson's ratio nu must be in \(-1, 0\.5\), got",
    )


@pytest.mark.parametrize("nu", ["-0.99", "0.0", "0.49"])
def test_poisson_ratio_inside_range_works(lammps_factory: Factory, nu: str) -> None:
    lmp = lammps_factory()
    lmp.commands_string(touching_pair(coeffs=(f"pair_coeff 1 1 pag {E} {nu} {SY}",)) + "run 0")
    assert lmp.extract_pair("nu")[1][1] == float(nu)


@pytest.mark.parametrize("model", ["pag", "thornton"])
@pytest.mark.parametrize("sigma_y", ["0", "-5e8"])
def test_yield_strength_must_be_positive(lammps_factory: Factory, model: str, sigma_y: str) -> None:
    fails(
        lammps_factory(),
        touching_pair(coeffs=(f"pair_coeff 1 1 {model} {E} {NU} {sigma_y}",)),
        r"yield strength sigma_y must be > 0, got",
    )


def test_non_numeric_coefficient(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair(coeffs=(f"pair_coeff 1 1 pag brass {NU} {SY}",)),
        r"Expected floating point parameter instead of 'brass'",
    )


# --------------------------------------------------------------------- pair_style keywords


def test_unknown_keyword(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair(pair="pair_style gran/ep damping 0.1"),
        r"Unknown pair style gran/ep keyword damping: expected pag_form, thornton_pressure, "
        r"loading_work, max_contacts, warn_overlap or max_overlap",
    )


@pytest.mark.parametrize(
    "keywords",
    [
        "pag_form",
        "thornton_pressure",
        "loading_work",
        "max_contacts",
        "warn_overlap",
        "max_overlap",
        "max_contacts 4 warn_overlap",
    ],
)
def test_keyword_without_value(lammps_factory: Factory, keywords: str) -> None:
    last = keywords.split()[-1]
    fails(
        lammps_factory(),
        touching_pair(pair=f"pair_style gran/ep {keywords}"),
        rf"Pair style gran/ep keyword {last} needs a value",
    )


@pytest.mark.parametrize(
    ("keywords", "pattern"),
    [
        ("pag_form smooth", r"pag_form must be printed or continuous, got smooth"),
        ("pag_form PRINTED", r"pag_form must be printed or continuous, got PRINTED"),
        ("thornton_pressure p_max", r"thornton_pressure must be p_y or sigma_y, got p_max"),
        ("max_contacts 0", r"max_contacts must be >= 1, got 0"),
        ("max_contacts -3", r"max_contacts must be >= 1, got -3"),
        ("max_contacts 2.5", r"Expected integer parameter instead of '2\.5'"),
        ("max_contacts many", r"Expected integer parameter instead of 'many'"),
        ("warn_overlap 0", r"warn_overlap must be > 0, got 0"),
        ("warn_overlap -0.1", r"warn_overlap must be > 0, got -0\.1"),
        ("warn_overlap big", r"Expected floating point parameter instead of 'big'"),
        ("max_overlap 0", r"max_overlap must be in \(0, 2\], got 0"),
        ("max_overlap -1", r"max_overlap must be in \(0, 2\], got -1"),
        ("max_overlap 2.5", r"max_overlap must be in \(0, 2\], got 2\.5"),
        ("max_overlap big", r"Expected floating point parameter instead of 'big'"),
        # the default warn_overlap (0.2) is above this max_overlap
        ("max_overlap 0.1", r"warn_overlap 0\.2 must not exceed max_overlap 0\.1"),
        ("warn_overlap 0.5 max_overlap 0.3", r"warn_overlap 0\.5 must not exceed max_overlap"),
    ],
)
def test_bad_keyword_value(lammps_factory: Factory, keywords: str, pattern: str) -> None:
    fails(lammps_factory(), touching_pair(pair=f"pair_style gran/ep {keywords}"), pattern)


@pytest.mark.parametrize(
    "keywords",
    [
        "pag_form continuous thornton_pressure sigma_y",
        "max_contacts 1 warn_overlap 0.01 max_overlap 2",
        "max_overlap 0.1 warn_overlap 0.05",
    ],
)
def test_good_keywords_work(lammps_factory: Factory, keywords: str) -> None:
    lmp = lammps_factory()
    lmp.commands_string(touching_pair(pair=f"pair_style gran/ep {keywords}") + "run 0")
    assert lmp.get_thermo("pe") > 0.0


# --------------------------------------------------------------------- system settings


def test_atom_style_without_radius(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair(style="atomic") + "run 0",
        r"Pair gran/ep requires atom attribute radius \(use atom_style sphere\)",
    )


@pytest.mark.parametrize("units", ["metal", "real", "electron"])
def test_unsupported_units(lammps_factory: Factory, units: str) -> None:
    fails(
        lammps_factory(),
        touching_pair(units=units) + "run 0",
        rf"Pair gran/ep does not support units {units}: E and sigma_y must be force/area",
    )


@pytest.mark.parametrize("units", ["si", "cgs", "micro", "nano", "lj"])
def test_supported_units(lammps_factory: Factory, units: str) -> None:
    """Run a few steps of a compressed pair in each consistent unit system (same numbers, so
    the physics differs, but the contact must give a finite repulsion)."""
    lmp = lammps_factory()
    lmp.commands_string(touching_pair(0.01, units=units) + "fix 1 all nve\ntimestep 1e-12\nrun 10")
    assert math.isfinite(lmp.get_thermo("pe")) and lmp.get_thermo("pe") > 0.0
    v = np.array(lmp.numpy.extract_atom("v")[:2], copy=True)
    assert np.all(np.isfinite(v))
    assert v[0, 0] < 0.0 < v[1, 0], "beads are not pushed apart"


@pytest.mark.parametrize("newton", ["on", "on off", "on on"])
def test_newton_pair_on(lammps_factory: Factory, newton: str) -> None:
    fails(
        lammps_factory(),
        touching_pair(newton=newton) + "run 0",
        r"Pair gran/ep requires newton pair off \('newton off'\)",
    )


@pytest.mark.parametrize("newton", ["off", "off on", "off off"])
def test_newton_pair_off(lammps_factory: Factory, newton: str) -> None:
    """Only the pair setting matters: ``newton off on`` (bond on) is fine."""
    lmp = lammps_factory()
    lmp.commands_string(touching_pair(0.01, newton=newton) + "run 0")
    assert lmp.get_thermo("pe") > 0.0


# --------------------------------------------------------------------- type pairs


def test_missing_coefficients_for_a_type(lammps_factory: Factory) -> None:
    """Only 1 1 given for 2 types: LAMMPS' own check stops the run."""
    fails(
        lammps_factory(),
        beads([0.0, D], ntypes=2, types=[1, 2]) + "run 0",
        r"All pair coeffs are not set",
    )


def test_cannot_mix_models(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        beads(
            [0.0, D],
            ntypes=2,
            types=[1, 2],
            coeffs=(f"pair_coeff 1 1 {COEFFS['pag']}", f"pair_coeff 2 2 {COEFFS['hertz']}"),
        )
        + "run 0",
        r"Pair gran/ep cannot mix models pag \(type 1\) and hertz \(type 2\); "
        r"give pair_coeff 1 2 explicitly",
    )


def test_explicit_cross_coefficients_need_no_mixing(lammps_factory: Factory) -> None:
    lmp = lammps_factory()
    lmp.commands_string(
        beads(
            [0.0, D - 0.01 * RSTAR],
            ntypes=2,
            types=[1, 2],
            coeffs=(
                f"pair_coeff 1 1 {COEFFS['pag']}",
                f"pair_coeff 2 2 {COEFFS['hertz']}",
                f"pair_coeff 1 2 {COEFFS['thornton']}",
            ),
        )
        + "run 0"
    )
    assert lmp.get_thermo("pe") > 0.0


def two_materials(log: Path, e2: float = 200e9, nu2: float = 0.29, sy2: float = 800e6,
                  model: str = "pag") -> str:
    second = f"{e2} {nu2}" if model == "hertz" else f"{e2} {nu2} {sy2}"
    return (
        f"log {log}\n"
        + beads(
            [0.0, D - 0.01 * RSTAR],
            ntypes=2,
            types=[1, 2],
            coeffs=(f"pair_coeff 1 1 {COEFFS[model]}", f"pair_coeff 2 2 {model} {second}"),
        )
        + "fix 1 all nve\ntimestep 1e-9\nrun 10\nrun 10\nrun 0\n"
    )


@pytest.mark.parametrize(("model", "why"), [("pag", "the PAG law was fitted"),
                                             ("thornton", "Thornton's model is derived")])
def test_mixing_different_materials_warns_once(lammps_factory: Factory, tmp_path: Path,
                                               model: str, why: str) -> None:
    """The plastic laws extrapolate a like pair's: one warning, naming the law and sigma_y."""
    log = tmp_path / "log.lammps"
    lmp = lammps_factory()
    lmp.commands_string(two_materials(log, model=model))
    found = warnings(log, r"WARNING: Pair gran/ep mixes different materials for types 1 2")
    assert len(found) == 1, found
    assert f"{why} for spheres of one material (sigma_y = the smaller value 550000000)" \
        in found[0]


def test_mixing_hertz_does_not_warn(lammps_factory: Factory, tmp_path: Path) -> None:
    """Hertz's E* mixes exactly and has no sigma_y: unlike materials give no warning."""
    log = tmp_path / "log.lammps"
    lmp = lammps_factory()
    lmp.commands_string(two_materials(log, model="hertz"))
    assert warnings(log, r"WARNING: Pair gran/ep") == []


def test_mixing_one_material_does_not_warn(lammps_factory: Factory, tmp_path: Path) -> None:
    log = tmp_path / "log.lammps"
    lmp = lammps_factory()
    lmp.commands_string(two_materials(log, E, NU, SY))
    assert warnings(log, r"WARNING: Pair gran/ep") == []


def test_extract_coefficients(lammps_factory: Factory) -> None:
    """``extract_pair`` gives E, nu, sigma_y as given and, after init, the mixed E* and
    sigma_y of every type pair (symmetric); an unknown name gives None."""
    e2, nu2, sy2 = 200e9, 0.29, 800e6
    lmp = lammps_factory()
    lmp.commands_string(
        beads(
            [0.0, D],
            ntypes=2,
            types=[1, 2],
            coeffs=(f"pair_coeff 1 1 {COEFFS['pag']}", f"pair_coeff 2 2 pag {e2} {nu2} {sy2}"),
        )
    )
    assert lmp.extract_pair_dimension("E") == 2
    assert lmp.extract_pair("E")[1][1] == E and lmp.extract_pair("E")[2][2] == e2
    assert lmp.extract_pair("nu")[1][1] == NU and lmp.extract_pair("nu")[2][2] == nu2
    assert lmp.extract_pair("sigma_y")[1][1] == SY and lmp.extract_pair("sigma_y")[2][2] == sy2
    assert lmp.extract_pair("damping") is None

    lmp.command("run 0")
    estar = lmp.extract_pair("Estar")
    sigma_y = lmp.extract_pair("sigma_y")
    # E* of two spheres: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2; the same formula with one
    # material for 1 1 and 2 2. Computed here in the same order of operations, so the 1e-15
    # only allows for a compiler contracting the sums into fused multiply-adds.
    expected = {
        (1, 1): 1.0 / (2.0 * (1.0 - NU * NU) / E),
        (2, 2): 1.0 / (2.0 * (1.0 - nu2 * nu2) / e2),
        (1, 2): 1.0 / ((1.0 - NU * NU) / E + (1.0 - nu2 * nu2) / e2),
    }
    for (i, j), value in expected.items():
        assert math.isclose(estar[i][j], value, rel_tol=1e-15), (i, j, estar[i][j], value)
        assert estar[j][i] == estar[i][j]
    assert sigma_y[1][2] == sigma_y[2][1] == min(SY, sy2)


# --------------------------------------------------------------------- overlaps and capacity


def test_overlap_beyond_max_overlap(lammps_factory: Factory) -> None:
    """A bead placed inside another stops the run with an error naming both atoms."""
    fails(
        lammps_factory(),
        beads(
            [-0.03, 0.0, D - 0.15 * RSTAR],
            pair="pair_style gran/ep warn_overlap 0.05 max_overlap 0.1",
        )
        + "run 0",
        r"overlap alpha/R\* = 0\.15 between atoms (2 and 3|3 and 2) exceeds max_overlap 0\.1",
    )


def test_overlap_beyond_warn_overlap_warns_once(lammps_factory: Factory, tmp_path: Path) -> None:
    """Two beads colliding at 1 m/s reach alpha/R* ~ 0.006; with warn_overlap 0.002 the
    threshold is exceeded for thousands of steps, over two runs, yet warned about once."""
    log = tmp_path / "log.lammps"
    threshold = 0.002
    lmp = lammps_factory()
    lmp.commands_string(
        f"log {log}\n"
        + beads([0.0, D], pair=f"pair_style gran/ep warn_overlap {threshold}")
        + "velocity all set 0 0 0 units box\n"
        "set atom 1 vx 1.0\n"
        "compute overlap all pair/local p1 cutoff radius\n"
        "compute deepest all reduce max c_overlap inputs local\n"
        f"variable above equal c_deepest/{RSTAR}>{threshold}\n"
        # fraction of the steps of each run spent beyond the threshold
        "fix above all ave/time 1 20000 20000 v_above\n"
        "fix 1 all nve\n"
        "timestep 1e-9\n"
        "thermo 1000\n"
        "run 20000\n"
        "run 20000\n"
    )
    fraction = lmp.extract_fix("above", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
    assert fraction * 20000 > 1000, f"second run beyond the threshold for {fraction:.3g}"
    found = warnings(log, r"WARNING: Pair gran/ep: overlap alpha/R\*")
    assert len(found) == 1, found
    # ... and the first run was too: its warning comes before the second run
    text = log.read_text()
    assert text.index(found[0]) < text.rindex("\nrun 20000")
    assert re.search(r"between atoms (1 and 2|2 and 1) is beyond warn_overlap 0\.002", found[0])
    x = np.array(lmp.numpy.extract_atom("x")[:2], copy=True)
    v = np.array(lmp.numpy.extract_atom("v")[:2], copy=True)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(v))
    assert math.isfinite(lmp.get_thermo("pe"))
    assert "nan" not in log.read_text().lower()


IMPACTS = "velocity all set 0 0 0 units box\nset atom 1 vx 1.0\nset atom 3 vx -1.0\n"


def three_in_a_row(max_contacts: int, impacts: str = IMPACTS, steps: int = 20000) -> str:
    """Beads 1 and 3 hit bead 2 from both sides at 1 m/s (plastic impacts)."""
    return (
        beads([-D, 0.0, D], pair=f"pair_style gran/ep max_contacts {max_contacts}")
        + impacts
        + "compute pair all pair gran/ep\n"
        "thermo_style custom step pe c_pair[1]\n"
        "fix 1 all nve\n"
        "timestep 1e-9\n"
        f"run {steps}\n"
    )


def test_max_contacts_overflow(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        three_in_a_row(1),
        r"atom 2 would remember more than 1 contacts; raise the pair_style gran/ep keyword "
        r"max_contacts",
    )


def test_max_contacts_enough(lammps_factory: Factory) -> None:
    """Control: with room for two contacts the same impacts run, and they are plastic."""
    lmp = lammps_factory()
    lmp.commands_string(three_in_a_row(2))
    dissipated = lmp.extract_compute("pair", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)[0]
    assert dissipated > 0.0


def test_changing_max_contacts_between_runs(lammps_factory: Factory) -> None:
    """``pair_style gran/ep max_contacts 1`` after a first run must either take effect (then
    bead 2, hit from both sides, overflows) or be refused; it must not be ignored silently.
    It is refused: init_style() checks the capacity of an existing fix GRAN_EP_HISTORY too
    (it once skipped the check, so the history kept its 12 slots without a word).
    """
    lmp = lammps_factory()
    lmp.commands_string(three_in_a_row(12, impacts="", steps=0))
    with pytest.raises(Exception, match=r"max_contacts"):
        lmp.commands_string("pair_style gran/ep max_contacts 1\n" + IMPACTS + "run 20000\n")


def test_pair_style_again_starts_from_defaults(lammps_factory: Factory, tmp_path: Path) -> None:
    """Re-issuing ``pair_style gran/ep`` re-specifies the global settings (LAMMPS keeps only the
    coefficients): keywords not given take their documented defaults again, so
    ``max_overlap 0.3`` alone is valid (default warn_overlap 0.2) and both are what the pair
    style then applies: an overlap alpha/R* = 0.25 warns, naming warn_overlap 0.2 (the first
    command's 0.5 would not warn), and one of 0.35 is beyond max_overlap 0.3 (an error).
    """
    log = tmp_path / "log.lammps"
    lmp = lammps_factory()
    lmp.commands_string(
        f"log {log}\n"
        + touching_pair(pair="pair_style gran/ep warn_overlap 0.5 max_overlap 1.0") + "run 0"
    )
    assert warnings(log, r"WARNING: Pair gran/ep: overlap") == []    # alpha/R* = 1e-4
    lmp.commands_string(f"pair_style gran/ep max_overlap 0.3\nset atom 2 x {D - 0.25 * RSTAR}\n"
                        "run 0\n")
    found = warnings(log, r"WARNING: Pair gran/ep: overlap alpha/R\*")
    assert len(found) == 1, found
    assert re.search(r"= 0\.25 between atoms (1 and 2|2 and 1) is beyond warn_overlap 0\.2:",
                     found[0]), found[0]
    fails(lmp, f"set atom 2 x {D - 0.35 * RSTAR}\nrun 0",
          r"overlap alpha/R\* = 0\.35 between atoms (1 and 2|2 and 1) exceeds max_overlap 0\.3")


def test_radius_must_be_positive(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        beads([-0.02, 0.0, D]) + "set atom 3 diameter 0.0\nrun 0",
        r"Pair gran/ep: atom 3 has radius 0; radii must be > 0",
    )


def test_wildcards_and_reversed_types(lammps_factory: Factory) -> None:
    """``pair_coeff * *`` sets every type pair; ``pair_coeff 2 1`` is the 1 2 pair."""
    lmp = lammps_factory()
    lmp.commands_string(
        beads(
            [0.0, D - 0.01 * RSTAR],
            ntypes=2,
            types=[1, 2],
            coeffs=(f"pair_coeff * * {COEFFS['pag']}", f"pair_coeff 2 1 thornton 150e9 {NU} {SY}"),
        )
        + "run 0"
    )
    e_mod = lmp.extract_pair("E")
    assert e_mod[1][1] == e_mod[2][2] == E
    assert e_mod[1][2] == 150e9
    assert lmp.get_thermo("pe") > 0.0


def test_pair_local_has_five_fields(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair() + "compute c all pair/local p6 cutoff radius\nrun 0",
        r"Pair style does not have extra field requested by compute pair/local",
    )


def test_pair_compute_has_one_extra_value(lammps_factory: Factory) -> None:
    fails(
        lammps_factory(),
        touching_pair()
        + "compute c all pair gran/ep\nvariable x equal c_c[2]\nthermo_style custom step v_x\n"
        "run 0",
        r"compute vector is accessed out-of-range",
    )


@pytest.mark.parametrize(
    ("fix", "pattern"),
    [
        ("nve", r"Pair gran/ep: fix (ID )?GRAN_EP_HISTORY .*(another style|is a fix nve)"),
        ("GRAN_EP_HISTORY 5", r"Pair gran/ep: .*max_contacts"),
    ],
)
def test_history_fix_id_taken(lammps_factory: Factory, fix: str, pattern: str) -> None:
    """A user fix with the internal ID but another style or capacity is refused."""
    fails(lammps_factory(), touching_pair() + f"fix GRAN_EP_HISTORY all {fix}\nrun 0", pattern)


def test_deleting_the_history_fix_is_not_a_crash(tmp_path: Path) -> None:
    """``unfix GRAN_EP_HISTORY`` (the ID is documented) and another run must end in a LAMMPS
    error naming the fix, or carry on; the process must not die without a message.

    init_style() looks the fix up at every init (it once kept its pointer to the deleted fix,
    and the next run used freed memory and died in its setup). Run in a subprocess so that a
    crash cannot take pytest down.
    """
    script = tmp_path / "unfix.in"
    script.write_text(three_in_a_row(12, steps=10000) + "unfix GRAN_EP_HISTORY\nrun 10000\n")
    proc = run_lmp(script, cwd=tmp_path, timeout=120)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        assert re.search(r"ERROR.*GRAN_EP_HISTORY", out), (
            f"exit status {proc.returncode} without a LAMMPS error; output ends:\n{out[-800:]}"
        )
