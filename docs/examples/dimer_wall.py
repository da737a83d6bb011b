"""The worked example of docs/experiments.md: a titanium striker hits a brass-steel dimer chain
that ends at a stainless-steel wall, with two sensor beads.

Writes the beads file, runs ``granwave chain`` (its command line, exactly as printed) into
``OUT`` and copies the two figures the page shows into docs/figures. Usage::

    python docs/examples/dimer_wall.py --out out/dimer_wall
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from granwave.cli import main as granwave

FIGURES = Path(__file__).resolve().parents[1] / "figures"
BEADS = 20
BRASS_R, STEEL_R = 4.7625e-3, 3.175e-3        # 3/8 inch brass, 1/4 inch 52100 balls


def beads_csv() -> str:
    """Bead 1 (struck) brass, then steel and brass alternately: radius,material rows."""
    rows = [f"{BRASS_R if i % 2 == 0 else STEEL_R!r},"
            f"{'brass' if i % 2 == 0 else 'chrome_steel_52100'}" for i in range(BEADS)]
    return "radius,material\n" + "\n".join(rows) + "\n"


def command(out: Path) -> list[str]:
    """The granwave chain command line of the example."""
    return ["chain", "--beads-file", str(out / "dimer.csv"), "--load", "striker", "--v", "2",
            "--striker-material", "ti6al4v", "--striker-radius", "4e-3",
            "--wall", "stainless_316", "--sensors", f"2,{BEADS}", "--t-end", "800e-6",
            "--sample-every", "10", "--figures", "--out", str(out)]


def run(out: Path) -> dict[str, float]:
    """Run the example into ``out``; its summary.json."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "dimer.csv").write_text(beads_csv())
    args = command(out)
    print("granwave " + " ".join(args))
    if granwave(args) != 0:
        raise SystemExit("granwave chain failed")
    return json.loads((out / "summary.json").read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/dimer_wall"))
    args = ap.parse_args(argv)
    summary = run(args.out)
    for name in ("wall_force", "sensors"):
        shutil.copyfile(args.out / f"{name}.png", FIGURES / f"experiment_{name}.png")
    for key in ("wall_peak_force_N", "wall_impulse_Ns", "wall_dissipated_J",
                "striker_rebound_velocity_m_s", "work_J", "total_dissipated_J",
                "energy_closure_error_over_work", "contacts_reached"):
        print(f"{key}: {summary[key]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
