"""Time-step study of the brass chain (issue 4): LAMMPS' error and cost against a reference.

For the 100-bead pag chain of ``inputs/chain.in`` hit by a long (20 kN, 10 us) and a short
(500 kN, 0.2 us) half-sine pulse, runs LAMMPS through :func:`granwave.chain.run_scene` for time
steps from 1 ns up a geometric sequence (factor sqrt 2, plus the paper's 5 ns and the issue's
100 ns) until the run fails (a LAMMPS error: NaN, lost atoms, the gran/ep max_overlap error) or
gives garbage (see :data:`GARBAGE`), and compares with the reference solution of
:mod:`granwave.chain.reference` (DOP853 at rtol 1e-13, independent of LAMMPS' integrator):

- relative error of the peak force at contacts 5, 20 and 50. LAMMPS' peak is taken from the
  largest overlap it recorded (``alpha_max``, column p2 of the per-contact dump) through the law,
  the same function that gives the reference peak, so it is the peak force over every time step
  with no sampling loss (the sampled maximum, :meth:`ChainResult.peak_forces`, undershoots by
  up to ~(pi dt_s / w)^2 / 2 for a sampling interval dt_s and pulse width w);
- error of the leading-front arrival at contact 50 (first time the force exceeds 1 % of the
  contact's peak, the definition of :meth:`ChainResult.arrival_times`), from the sampled force
  by cubic interpolation of the four samples around the crossing (the driver's linear
  interpolation is off by ~1 ns at 250 ns sampling, more than LAMMPS' own error at small dt);
- the energy balance: ``ChainResult.energy_closure()`` (max |ke + pe + dissipated - work| over
  the run, relative to the final work; the reference's own closure is ~1e-11), and the errors
  of the final dissipated energy and of the work done by the pulse;
- cost: LAMMPS loop time per simulated microsecond, from a separate run with no per-contact
  output (best of two), and the wall time of the accuracy run.

Writes ``timestep_study.csv``, ``timestep_study.md`` and ``timestep_study.png`` (error against
cost, with the Pareto front) into ``--out`` (default ``docs/figures``), plus the printed versus
continuous PAG law at a few steps and the reference's convergence under tighter tolerances.

When the study was run (docs/accuracy.md), ``fix halfsine`` applied ``f(t_n)`` at each step, so
velocity Verlet delivered the trapezoidal sum of the pulse, and the study had an "exact
impulse" ablation (the pulse applied as its mean over each step) to separate that quadrature
error from the contact dynamics error. ``fix halfsine`` now applies the pulse's mean over each
Verlet window, i.e. the exact impulse, so the ablation is what the fix does and was removed;
the rule's ``A`` term (fitted to the old pulse) is conservative, and issue 9 will refit it.
Run from the repository root::

    /tmp/venv/bin/python benchmarks/timestep_study.py            # ~6 minutes on 2 cores
    /tmp/venv/bin/python benchmarks/timestep_study.py --quick    # a few steps, ~1 minute
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from granwave.chain import ChainResult, run_scene
from granwave.chain.reference import (
    ChainModel,
    ReferenceResult,
    alpha_max_from_dump,
    chain_gap_rel,
    crossing_time,
    peak_force,
    solve_scene,
)
from granwave.chain.scene import ChainScene
from granwave.core.logs import loop_time
from granwave.core.timestep import A as RULE_A
from granwave.core.timestep import B as RULE_B
from granwave.core.timestep import C as RULE_C
from granwave.core.timestep import contact_time, expected_peak_force, suggest_timestep

FloatArray = NDArray[np.float64]

CONTACTS = (5, 20, 50)          # 1-based contacts whose peak force is compared
ARRIVAL_CONTACT = 50
T_END = 1000e-6                 # contact 50 peaks at ~940 us (20 kN) and ~920 us (500 kN)
SAMPLE_DT = 250e-9              # per-contact sampling interval (s) of the accuracy runs
THERMO_DT = 0.5e-6              # energy sampling interval (s)
REF_RTOL = 1e-13                # the reference; 2e-13 (halved accuracy) gives its uncertainty
PULSES = {"long": (20e3, 10e-6), "short": (500e3, 0.2e-6)}
# a run is garbage when an error exceeds these (relative; arrival relative to its time)
GARBAGE = {"peak": 0.10, "arrival": 0.05, "energy": 0.25}


@dataclass
class Row:
    """One LAMMPS run against the reference."""

    pulse: str
    form: str
    dt: float
    status: str = "ok"
    peak_err: dict[int, float] = field(default_factory=dict)
    sampled_err: dict[int, float] = field(default_factory=dict)
    arrival_err: float = math.nan          # s
    closure: float = math.nan
    dissipated_err: float = math.nan
    work_err: float = math.nan
    loop_per_us: float = math.nan          # s of LAMMPS loop per simulated us, no output
    wall_per_us: float = math.nan          # s of the accuracy run (with output) per us
    all_peak_err: float = math.nan         # largest |error| over every contact with a final peak

    @property
    def max_peak_err(self) -> float:
        """Largest |relative peak-force error| over the compared contacts."""
        return max((abs(v) for v in self.peak_err.values()), default=math.nan)


@dataclass
class Reference:
    """The reference quantities of one scene and their uncertainty."""

    peaks: FloatArray
    arrival: float
    dissipated: float
    work: float
    closure: float
    uncertainty: dict[str, float]
    wall: float
    final: NDArray[np.bool_]               # contacts whose peak came before 0.8 t_end


def scene_for(pulse: str, form: str = "printed", **changes: object) -> ChainScene:
    """The 100-bead brass pag chain with one of the two pulses."""
    p, t = PULSES[pulse]
    return ChainScene(P=p, T=t, t_end=T_END, pag_form=form).with_(**changes)


def reference(scene: ChainScene, cache: Path) -> Reference:
    """Reference at REF_RTOL, with the change when the tolerance is doubled (cached)."""
    key = (f"ref_{scene.amplitude:g}_{scene.T:g}_{scene.pag_form}_{scene.t_end:g}_"
           f"{chain_gap_rel():g}.npz")
    path = cache / key
    if path.exists():
        d = np.load(path)
        unc = {k[4:]: float(d[k]) for k in d.files if k.startswith("unc_")}
        return Reference(d["peaks"], float(d["arrival"]), float(d["dissipated"]),
                         float(d["work"]), float(d["closure"]), unc, float(d["wall"]),
                         d["final"])
    fine = solve_scene(scene, rtol=REF_RTOL, atol=REF_RTOL)
    coarse = solve_scene(scene, rtol=2 * REF_RTOL, atol=2 * REF_RTOL)
    q_fine, q_coarse = _quantities(fine), _quantities(coarse)
    unc = {k: abs(q_coarse[k] - q_fine[k]) / abs(q_fine[k]) for k in q_fine if k != "closure"}
    peaked_at = fine.t[np.argmax(fine.alpha, axis=0)]
    final = fine.reached() & (peaked_at < 0.8 * scene.t_end)
    ref = Reference(fine.peak_forces(), q_fine["arrival"], q_fine["dissipated"],
                    q_fine["work"], q_fine["closure"], unc, fine.wall, final)
    np.savez(path, peaks=ref.peaks, arrival=ref.arrival, dissipated=ref.dissipated,
             work=ref.work, closure=ref.closure, wall=ref.wall, final=final,
             **{f"unc_{k}": v for k, v in unc.items()})
    return ref


def _quantities(r: ReferenceResult) -> dict[str, float]:
    peaks = r.peak_forces()
    out = {f"peak{c}": float(peaks[c - 1]) for c in CONTACTS}
    out["arrival"] = float(r.arrival_times()[ARRIVAL_CONTACT - 1])
    out["dissipated"] = float(r.dissipated().sum())
    out["work"] = float(r.work[-1])
    out["closure"] = r.energy_closure(every=20)
    return out


def convergence(scene: ChainScene, rtols: tuple[float, ...]) -> list[dict[str, float]]:
    """The reference's quantities at a sequence of tolerances (last = most accurate)."""
    rows = []
    for rtol in rtols:
        r = solve_scene(scene, rtol=rtol, atol=rtol)
        q = _quantities(r)
        q.update(rtol=rtol, steps=float(r.t.size), events=float(r.events), wall=r.wall)
        rows.append(q)
    return rows


def timing(scene: ChainScene, work: Path, repeats: int = 2) -> float:
    """LAMMPS loop seconds per simulated microsecond, without per-contact output (best of)."""
    quiet = scene.with_(sample_every=scene.steps, thermo_every=scene.steps)
    best = math.inf
    for k in range(repeats):
        run_scene(quiet, work / f"timing{k}")
        # the driver runs in chunks, each with its own loop line: their sum is the run's
        best = min(best, loop_time((work / f"timing{k}" / "log.lammps").read_text(), "sum"))
    return best / (scene.t_end * 1e6)


def compare(row: Row, scene: ChainScene, ref: Reference, am: FloatArray,
            times: FloatArray, forces: FloatArray, thermo: dict[str, list[float]] | None,
            sampled: FloatArray | None) -> None:
    """Fill the errors of ``row`` from one LAMMPS run."""
    model = ChainModel.from_scene(scene)
    peaks = np.array([peak_force(model.law, float(model.rstar[k]), float(am[k]))
                      for k in range(am.size)])
    row.all_peak_err = float(np.max(np.abs(peaks[ref.final] / ref.peaks[ref.final] - 1.0)))
    for c in CONTACTS:
        row.peak_err[c] = float(peaks[c - 1] / ref.peaks[c - 1] - 1.0)
        if sampled is not None:
            row.sampled_err[c] = float(sampled[c - 1] / ref.peaks[c - 1] - 1.0)
    k = ARRIVAL_CONTACT - 1
    row.arrival_err = crossing_time(times, forces[:, k], 0.01 * peaks[k]) - ref.arrival
    if thermo is not None:
        work = np.asarray(thermo["v_work"])
        row.closure = (float(np.max(np.abs(thermo["v_balance"])) / work[-1])
                       if work[-1] > 0 else math.inf)
        row.work_err = float(work[-1] / ref.work - 1.0)
        row.dissipated_err = float(thermo["v_dissipated"][-1] / ref.dissipated - 1.0)
    values = [*row.peak_err.values(), row.arrival_err / ref.arrival]
    if not all(np.isfinite(values)):
        row.status = "garbage (non-finite)"
    elif row.max_peak_err > GARBAGE["peak"]:
        row.status = f"garbage (peak error {row.max_peak_err:.2g})"
    elif abs(row.arrival_err / ref.arrival) > GARBAGE["arrival"]:
        row.status = f"garbage (arrival error {row.arrival_err / ref.arrival:.2g})"
    elif thermo is not None and not (abs(row.work_err) <= GARBAGE["energy"]
                                     and abs(row.dissipated_err) <= GARBAGE["energy"]
                                     and row.closure <= GARBAGE["energy"]):
        row.status = "garbage (energy)"


def run_halfsine(scene: ChainScene, ref: Reference, work: Path, pulse: str,
                 time_it: bool = True) -> Row:
    """One accuracy run (and a timing run) of chain.in as it is."""
    row = Row(pulse, scene.pag_form, scene.dt)
    accurate = scene.with_(sample_every=max(1, round(SAMPLE_DT / scene.dt)),
                           thermo_every=max(1, round(THERMO_DT / scene.dt)))
    start = time.perf_counter()
    try:
        result: ChainResult = run_scene(accurate, work / "accuracy")
    except Exception as exc:                      # LAMMPS errors: lost atoms, max_overlap
        row.status = "failed: " + " ".join(str(exc).split())[:160]
        return row
    row.wall_per_us = (time.perf_counter() - start) / (scene.t_end * 1e6)
    thermo = result.thermo
    if not np.all(np.isfinite(np.asarray(thermo["v_balance"], dtype=float))):
        row.status = "failed: NaN in thermo"
        return row
    am = alpha_max_from_dump(work / "accuracy" / "contacts.dump", scene.n_beads - 1)
    compare(row, scene, ref, am, result.times, result.forces, thermo, result.peak_forces())
    if time_it:
        row.loop_per_us = timing(scene, work)
    return row


def dt_sequence(start: float, factor: float, stop: float, extra: tuple[float, ...]) -> list[float]:
    """Geometric time steps from ``start`` (factor ``factor``) up to ``stop``, plus ``extra``."""
    k_max = int(math.floor(math.log(stop / start) / math.log(factor) + 1e-9))
    seq = {round(start * factor**k, 15) for k in range(k_max + 1)} | set(extra)
    return sorted(seq)


def study(pulse: str, form: str, dts: list[float], ref: Reference, work: Path,
          stop_on_failure: bool = True, time_it: bool = True) -> list[Row]:
    """Accuracy (and timing) runs for increasing dt, up to the first failure."""
    rows = []
    for dt in dts:
        scene = scene_for(pulse, form, dt=dt)
        with tempfile.TemporaryDirectory(dir=work) as tmp:
            row = run_halfsine(scene, ref, Path(tmp), pulse, time_it=time_it)
        rows.append(row)
        print(format_row(row, ref), flush=True)
        if stop_on_failure and row.status != "ok":
            break
    return rows


def format_row(row: Row, ref: Reference) -> str:
    """One line of progress output."""
    peaks = " ".join(f"{row.peak_err.get(c, math.nan):+.2e}" for c in CONTACTS)
    return (f"{row.pulse:5s} {row.form:10s} dt={row.dt * 1e9:9.3f} ns "
            f"peak[5,20,50]={peaks} all={row.all_peak_err:.2e} "
            f"arr50={row.arrival_err * 1e9:+.3g} ns "
            f"closure={row.closure:.2e} diss={row.dissipated_err:+.2e} "
            f"work={row.work_err:+.2e} loop={row.loop_per_us:.3g} s/us  {row.status}")


HEADER = ["pulse", "form", "dt_ns", "status", "err_peak5", "err_peak20",
          "err_peak50", "err_peak_max", "err_peak_all_contacts", "sampled_err_peak5",
          "sampled_err_peak20", "sampled_err_peak50", "err_arrival50_ns", "err_arrival50_rel",
          "energy_closure", "err_dissipated", "err_work", "loop_s_per_us", "wall_s_per_us",
          "steps_per_pulse", "dt_over_tc", "model_bound"]


def csv_rows(rows: list[Row], refs: dict[str, Reference]) -> list[list[object]]:
    """Rows of the CSV table."""
    out: list[list[object]] = []
    for r in rows:
        ref = refs[f"{r.pulse}/{r.form}"]
        scene = scene_for(r.pulse, r.form, dt=r.dt)
        tc = contact_time(scene.impact_load())
        out.append([
            r.pulse, r.form, f"{r.dt * 1e9:.6g}", r.status,
            *[f"{r.peak_err.get(c, math.nan):.4e}" for c in CONTACTS],
            f"{r.max_peak_err:.4e}", f"{r.all_peak_err:.4e}",
            *[f"{r.sampled_err.get(c, math.nan):.4e}" for c in CONTACTS],
            f"{r.arrival_err * 1e9:.4g}", f"{r.arrival_err / ref.arrival:.4e}",
            f"{r.closure:.4e}", f"{r.dissipated_err:.4e}", f"{r.work_err:.4e}",
            f"{r.loop_per_us:.4g}", f"{r.wall_per_us:.4g}", f"{scene.T / r.dt:.4g}",
            f"{r.dt / tc:.4g}", f"{bound(r, (RULE_A, RULE_B, RULE_C)):.4e}",
        ])
    return out


def markdown(rows: list[Row], refs: dict[str, Reference]) -> str:
    """The results as markdown tables (one per pulse and form)."""
    lines: list[str] = []
    groups: dict[tuple[str, str], list[Row]] = {}
    for r in rows:
        groups.setdefault((r.pulse, r.form), []).append(r)
    for (pulse, form), group in groups.items():
        p, t = PULSES[pulse]
        ref = refs[f"{pulse}/{form}"]
        lines += [f"### {p / 1e3:g} kN / {t * 1e6:g} us pulse, pag {form}", "",
                  "| dt (ns) | peak 5 | peak 20 | peak 50 | all contacts | arrival 50 (ns) "
                  "| closure | dissipated | work | loop s/us | rule bound | status |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in group:
            cells = [f"{r.dt * 1e9:.4g}",
                     *[f"{r.peak_err[c]:+.2e}" if c in r.peak_err else "" for c in CONTACTS],
                     f"{r.all_peak_err:.2e}" if np.isfinite(r.all_peak_err) else "",
                     f"{r.arrival_err * 1e9:+.3g}" if np.isfinite(r.arrival_err) else "",
                     f"{r.closure:.1e}" if np.isfinite(r.closure) else "",
                     f"{r.dissipated_err:+.1e}" if np.isfinite(r.dissipated_err) else "",
                     f"{r.work_err:+.1e}" if np.isfinite(r.work_err) else "",
                     f"{r.loop_per_us:.3g}" if np.isfinite(r.loop_per_us) else "",
                     f"{bound(r, (RULE_A, RULE_B, RULE_C)):.1e}", r.status]
            lines.append("| " + " | ".join(cells) + " |")
        unc = ", ".join(f"{k} {v:.1e}" for k, v in ref.uncertainty.items())
        lines += ["", f"'all contacts': the largest |peak error| over the {int(ref.final.sum())} "
                  "contacts whose peak came before 0.8 t_end."]
        lines += ["", f"Reference (rtol {REF_RTOL:g}): peaks "
                  + ", ".join(f"{ref.peaks[c - 1]:.6f} N" for c in CONTACTS)
                  + f"; arrival at 50 {ref.arrival * 1e6:.6f} us; closure {ref.closure:.1e}; "
                  f"change at twice the tolerance: {unc}.", ""]
    return "\n".join(lines)


def figure(rows: list[Row], path: Path) -> None:
    """Error against cost with the Pareto front, and error against dt."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5))
    styles = {("long", "printed"): ("C0", "o"), ("short", "printed"): ("C3", "s"),
              ("long", "continuous"): ("C2", "^"), ("short", "continuous"): ("C1", "v")}
    for (pulse, form), (color, marker) in styles.items():
        sel = [r for r in rows if r.pulse == pulse and r.form == form
               and np.isfinite(r.max_peak_err)]
        if not sel:
            continue
        p, t = PULSES[pulse]
        label = f"{p / 1e3:g} kN / {t * 1e6:g} us, {form}"
        dt = np.array([r.dt for r in sel])
        err = np.array([r.max_peak_err for r in sel])
        bx.loglog(dt * 1e9, err, marker=marker, color=color, label=label)
        timed = [r for r in sel if np.isfinite(r.loop_per_us)]
        if timed:
            cost = np.array([r.loop_per_us for r in timed])
            e = np.array([r.max_peak_err for r in timed])
            ax.loglog(cost, e, marker, color=color, label=label, alpha=0.6)
            order = np.argsort(cost)
            front, best = [], math.inf
            for i in order:
                if e[i] < best:
                    best = e[i]
                    front.append(i)
            ax.loglog(cost[front], e[front], "-", color=color)
            for i in front:
                ax.annotate(f"{timed[i].dt * 1e9:.3g}", (cost[i], e[i]), fontsize=7,
                            textcoords="offset points", xytext=(3, 3), color=color)
    for a in (ax, bx):
        a.axhline(1e-3, color="k", lw=0.6, ls=":")
        a.grid(True, which="both", alpha=0.3)
        a.set_ylabel("max |peak-force error| at contacts 5, 20, 50")
    bx.axvline(100, color="k", lw=0.6, ls=":")
    ax.set_xlabel("LAMMPS loop time per simulated microsecond (s), 100 beads, 1 core")
    ax.set_title("Error vs cost (lines: Pareto front, labels: dt in ns)")
    bx.set_xlabel("time step dt (ns)")
    bx.set_title("Error vs time step (dotted: 1e-3 and 100 ns)")
    ax.legend(fontsize=8)
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def fit_rule(rows: list[Row]) -> dict[str, float]:
    """Fit the bound e <= a (dt/T)^2 + b (dt/t_c)^2 + c (dt/t_c) to the measured peak errors.

    - ``a`` (pulse quadrature) from the printed runs of the short pulse. When the study was run,
      ``fix halfsine`` applied ``f(t_n)``, the impulse was short by the trapezoidal deficit and
      these runs' error dropped 1000-fold with the exact impulse (docs/accuracy.md); the fix
      now applies exact impulses, so a refit (issue 9) measures only what remains of the pulse
      term and the current ``A`` is conservative;
    - ``b`` (contact dynamics, O(dt^2)) from the printed runs of both pulses with
      dt >= 0.02 t_c (when the study was run, from the exact-impulse ablation at those steps,
      which is what ``fix halfsine`` now does);
    - ``c`` (the printed law's force jumps, O(dt): a jump crossed at a random point of a step
      puts an impulse error ~ jump x dt into the wave) from the long-pulse printed runs with
      dt < 0.02 t_c (the short pulse never drives a contact past the 1.6 % jump at a0), less
      their pulse term.

    The error is the largest over every contact whose peak came before 0.8 t_end (about 55 of
    the 99), not only contacts 5, 20 and 50: the sensitivity of a peak to the impulse differs
    from contact to contact (up to ~2). Each constant is the largest ratio over runs with an
    error between 1e-6 (above the reference's uncertainty, < 2e-8) and 1e-2 (the asymptotic
    range), so the model bounds the measured errors it was fitted to.
    """
    out: dict[str, float] = {}

    def usable(r: Row) -> bool:
        return 1e-6 < r.all_peak_err < 1e-2 and r.status == "ok"

    short = [r for r in rows if r.pulse == "short" and r.form == "printed" and usable(r)]
    if short:
        out["a"] = max(r.all_peak_err / (r.dt / PULSES["short"][1]) ** 2 for r in short)
    tc = {p: contact_time(scene_for(p).impact_load()) for p in PULSES}
    contact = [r for r in rows if r.form == "printed" and usable(r)
               and r.dt >= 0.02 * tc[r.pulse]]
    if contact:
        out["b"] = max(r.all_peak_err / (r.dt / tc[r.pulse]) ** 2 for r in contact)
    jumps = [r for r in rows if r.pulse == "long" and r.form == "printed" and usable(r)
             and r.dt < 0.02 * tc[r.pulse]]
    if jumps:
        a = out.get("a", 0.0)
        out["c"] = max((r.all_peak_err - a * (r.dt / PULSES["long"][1]) ** 2)
                       / (r.dt / tc[r.pulse]) for r in jumps)
    return out


def bound(row: Row, constants: tuple[float, float, float]) -> float:
    """The fitted error model at this run's dt (the jump term for the printed law only)."""
    a, b, c = constants
    scene = scene_for(row.pulse, row.form, dt=row.dt)
    x, y = row.dt / scene.T, row.dt / contact_time(scene.impact_load())
    return a * x**2 + b * y**2 + (c * y if row.form == "printed" else 0.0)


def convergence_markdown(scene: ChainScene, label: str) -> str:
    """The reference's quantities at decreasing tolerances, relative to the tightest."""
    rtols = (1e-10, 1e-11, 1e-12, 2 * REF_RTOL, REF_RTOL)
    rows = convergence(scene, rtols)
    best = rows[-1]
    keys = [f"peak{c}" for c in CONTACTS] + ["arrival", "dissipated", "work"]
    lines = [f"### Reference convergence, {label}", "",
             "| rtol = atol | steps | turning points | wall (s) | "
             + " | ".join(f"{k} rel. change" for k in keys) + " | closure |",
             "|---" * (len(keys) + 5) + "|"]
    for q in rows:
        cells = [f"{q['rtol']:.0e}", f"{q['steps']:.0f}", f"{q['events']:.0f}",
                 f"{q['wall']:.1f}"]
        cells += ["(reference)" if q is best else f"{abs(q[k] / best[k] - 1):.1e}"
                  for k in keys]
        cells.append(f"{q['closure']:.1e}")
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Reference values: " + ", ".join(
        f"{k} = {best[k]:.10g}" for k in keys) + " (N, s, J).", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures"))
    parser.add_argument("--workdir", type=Path, default=None,
                        help="scratch directory (references are cached there)")
    parser.add_argument("--quick", action="store_true", help="a few time steps only")
    parser.add_argument("--no-timing", action="store_true")
    args = parser.parse_args(argv)
    # the scenes' warning that dt resolves the pulse badly: measuring that is the point here
    warnings.filterwarnings("ignore", message="the time step dt")
    args.out.mkdir(parents=True, exist_ok=True)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="timestep_study_"))
    work.mkdir(parents=True, exist_ok=True)
    time_it = not args.no_timing
    rows: list[Row] = []
    refs: dict[str, Reference] = {}
    for form in ("printed", "continuous"):
        for pulse in PULSES:
            t0 = time.perf_counter()
            refs[f"{pulse}/{form}"] = reference(scene_for(pulse, form), work)
            print(f"reference {pulse}/{form}: {time.perf_counter() - t0:.1f} s", flush=True)

    if args.quick:
        seqs = {"long": [5e-9, 100e-9, 800e-9], "short": [1e-9, 5e-9, 20e-9]}
    else:
        seqs = {p: dt_sequence(1e-9, math.sqrt(2.0), 1e-4, (5e-9, 100e-9)) for p in PULSES}
    for pulse in PULSES:
        rows += study(pulse, "printed", seqs[pulse], refs[f"{pulse}/printed"], work,
                      time_it=time_it)
    # printed vs continuous at a few steps
    few = {"long": [1e-9, 2e-9, 5e-9, 20e-9, 100e-9, 400e-9, 1600e-9],
           "short": [1e-9, 2e-9, 5e-9, 20e-9]}
    if args.quick:
        few = {"long": [5e-9, 100e-9], "short": [5e-9]}
    for pulse in PULSES:
        rows += study(pulse, "continuous", few[pulse], refs[f"{pulse}/continuous"], work,
                      stop_on_failure=False, time_it=False)

    rule = fit_rule(rows)
    print("fitted error model e = a (dt/T)^2 + b (dt/t_c)^2 + c dt/t_c:", rule,
          f"(granwave.core.timestep uses A = {RULE_A}, B = {RULE_B}, C = {RULE_C})")
    with open(args.out / "timestep_study.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(HEADER)
        writer.writerows(csv_rows(rows, refs))
    text = markdown(rows, refs)
    if not args.quick:
        for pulse in PULSES:
            p, t = PULSES[pulse]
            text += "\n" + convergence_markdown(scene_for(pulse),
                                                 f"{p / 1e3:g} kN / {t * 1e6:g} us, printed")
    for pulse in PULSES:
        s = scene_for(pulse)
        text += (f"\nsuggest_timestep for the {pulse} pulse at 1e-3: "
                 f"{suggest_timestep(s.impact_load(), 1e-3) * 1e9:.4g} ns "
                 f"(expected peak {expected_peak_force(s.impact_load()):.4g} N, "
                 f"t_c {contact_time(s.impact_load()) * 1e6:.4g} us)\n")
    text += ("\nfitted error model e <= a (dt/T)^2 + b (dt/t_c)^2 + c dt/t_c (c: printed only): "
             + ", ".join(f"{k} = {v:.3g}" for k, v in rule.items())
             + f"; granwave.core.timestep uses A = {RULE_A}, B = {RULE_B}, C = {RULE_C}\n")
    ok = [r for r in rows if r.status == "ok" and np.isfinite(r.max_peak_err)]
    above = [r for r in ok if r.all_peak_err > bound(r, (RULE_A, RULE_B, RULE_C))]
    text += (f"\nruns above the rule's bound: {len(above)} of {len(ok)}"
             + "".join(f"; {r.pulse}/{r.form} at {r.dt * 1e9:.3g} ns "
                       f"({r.all_peak_err:.2e} > {bound(r, (RULE_A, RULE_B, RULE_C)):.2e})"
                       for r in above) + "\n")
    (args.out / "timestep_study.md").write_text(text)
    figure(rows, args.out / "timestep_study.png")
    print(f"wrote {args.out}/timestep_study.{{csv,md,png}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
