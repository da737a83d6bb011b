/* ----------------------------------------------------------------------
   granwave: fix halfsine (see docs/fix_halfsine.md)
------------------------------------------------------------------------- */

#include "fix_halfsine.h"

#include "granwave_warnings.h"
#include "halfsine_pulse.h"
#include "simulation_time.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

using GranWave::MIN_PULSE_STEPS;

/* ----------------------------------------------------------------------
   args: ID group halfsine P T [dir x|y|z]
------------------------------------------------------------------------- */

FixHalfSine::FixHalfSine(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), amplitude(0.0), duration(0.0), dim(0), force_now(0.0),
    v_before(0.0), v_mid(0.0), dt_step(0.0), work_here(0.0), force_step(-1), window_lo(0.0), delivered(0.0),
    dt_window(0.0)
{
  if (narg != 5 && narg != 7)
    error->all(FLERR, "Fix halfsine expects: ID group halfsine P T [dir x|y|z], got {} values",
               narg - 3);
  amplitude = utils::numeric(FLERR, arg[3], false, lmp);
  duration = utils::numeric(FLERR, arg[4], false, lmp);
  if (!std::isfinite(amplitude))
    error->all(FLERR, "Fix halfsine: amplitude P must be finite, got {}", arg[3]);
  if (!(duration > 0.0))
    error->all(FLERR, "Fix halfsine: duration T must be > 0, got {}", duration);
  if (narg == 7) {
    const std::string key = arg[5], val = arg[6];
    if (key != "dir") error->all(FLERR, "Unknown fix halfsine keyword {}: expected dir", key);
    if (val == "x") dim = 0;
    else if (val == "y") dim = 1;
    else if (val == "z") dim = 2;
    else error->all(FLERR, "Fix halfsine dir must be x, y or z, got {}", val);
  }
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 1;
  restart_global = 1;
  nevery = 1;
}

/* ---------------------------------------------------------------------- */

int FixHalfSine::setmask()
{
  return FixConst::POST_INTEGRATE | FixConst::POST_FORCE | FixConst::END_OF_STEP;
}

/* ----------------------------------------------------------------------
   warn when the time step cannot resolve the pulse's shape (its impulse is
   exact whatever the step)
------------------------------------------------------------------------- */

void FixHalfSine::init()
{
  const double steps = duration / update->dt;
  if (steps < MIN_PULSE_STEPS && comm->me == 0)
    error->warning(FLERR,
                   "{} {:.3g} time steps (T = {}, dt = {}): its impulse 2PT/pi is applied "
                   "exactly, but its shape only as {} step averages; use at least {} steps "
                   "per pulse to resolve it",
                   GranWave::warning_text(GranWave::Warning::PULSE_STEPS), steps, duration, update->dt, static_cast<int>(std::ceil(steps)) + 1,
                   MIN_PULSE_STEPS);
}

/* ----------------------------------------------------------------------
   apply the force of the current time; the velocities the next kick starts from
------------------------------------------------------------------------- */

void FixHalfSine::setup(int vflag)
{
  post_force(vflag);
  v_before = local_velocity();
}

/* ---------------------------------------------------------------------- */

void FixHalfSine::post_force(int /*vflag*/)
{
  const double dt = update->dt;
  const double t = GranWave::simulation_time(update, dt);
  if (update->setupflag && t > 0.0 && force_step == update->ntimestep && dt != dt_window) {
    // a new run at the step where dt changed: the rest of the window begun with the old dt
    force_now = rest_of_window(t);
  } else {
    // velocity Verlet applies the force of step n for dt (half before, half after t_n), the
    // force of t = 0 only for dt/2: the pulse's mean over that window makes the impulse exact
    force_now = (t > 0.0) ? pulse_mean(t - 0.5 * dt, t + 0.5 * dt) : pulse_mean(0.0, 0.5 * dt);
    window_lo = (t > 0.0) ? t - 0.5 * dt : 0.0;
    delivered = (t > 0.0) ? 0.5 * dt * force_now : 0.0;
    dt_window = dt;
    force_step = update->ntimestep;
  }
  if (force_now == 0.0) return;
  double **f = atom->f;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) f[i][dim] += force_now;
}

/* ----------------------------------------------------------------------
   force for the second half kick of the window begun at window_lo, when
   that kick takes dt/2 with the new dt: the impulse of the window up to
   t + dt/2, less what the first half kick delivered, over dt/2
------------------------------------------------------------------------- */

double FixHalfSine::rest_of_window(double t) const
{
  const double half = 0.5 * update->dt;
  const double hi = t + half;
  return (pulse_mean(window_lo, hi) * (hi - window_lo) - delivered) / half;
}

/* ----------------------------------------------------------------------
   dt changed after this step (fix dt/gran_ep, defined after this fix): the
   force already in f is used next for the new dt/2, so it becomes the rest
   of its window; the work integral restarts from the new f.v
------------------------------------------------------------------------- */

void FixHalfSine::reset_dt()
{
  if (force_step != update->ntimestep || update->dt == dt_window) return;
  const double t = GranWave::simulation_time(update);
  const double force_new = rest_of_window(t);
  const double change = force_new - force_now;
  force_now = force_new;
  if (change != 0.0) {
    double **f = atom->f;
    const int *mask = atom->mask;
    for (int i = 0; i < atom->nlocal; i++)
      if (mask[i] & groupbit) f[i][dim] += change;
  }
}

/* ----------------------------------------------------------------------
   mean of P sin(pi t/T) over [a, b] clipped to the pulse [0, T], written as
   2P/(w (b-a)) sin(w (a+b)/2) sin(w (b'-a')/2) so that it is as well
   conditioned as sin(w t) itself (no difference of nearly equal cosines)
------------------------------------------------------------------------- */

double FixHalfSine::pulse_mean(double a, double b) const
{
  const double width = b - a;
  const double lo = std::max(a, 0.0), hi = std::min(b, duration);
  if (hi <= lo) return 0.0;
  const double w = M_PI / duration;
  const double mid = (lo == a && hi == b) ? 0.5 * (a + b) : 0.5 * (lo + hi);
  return 2.0 * amplitude / (w * width) * std::sin(w * mid) * std::sin(0.5 * w * (hi - lo));
}

/* ----------------------------------------------------------------------
   after the step's first half kick (with the force of the previous step,
   or the rest of its window after a dt change): its work
------------------------------------------------------------------------- */

void FixHalfSine::post_integrate()
{
  dt_step = update->dt;
  if (force_now == 0.0) return;
  v_mid = local_velocity();
  work_here += force_now * 0.25 * dt_step * (v_before + v_mid);
}

/* ----------------------------------------------------------------------
   after the second half kick (with this step's force): its work, with the
   step's dt even if a later fix has changed it since
------------------------------------------------------------------------- */

void FixHalfSine::end_of_step()
{
  if (force_now == 0.0) return;    // the pulse is over (the first kick's work is in)
  const double v_now = local_velocity();
  work_here += force_now * 0.25 * dt_step * (v_mid + v_now);
  v_before = v_now;
}

/* ---------------------------------------------------------------------- */

double FixHalfSine::local_velocity() const
{
  double **v = atom->v;
  const int *mask = atom->mask;
  double sum = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) sum += v[i][dim];
  return sum;
}

/* ----------------------------------------------------------------------
   work done so far, summed over ranks
------------------------------------------------------------------------- */

double FixHalfSine::compute_scalar()
{
  double total = 0.0;
  MPI_Allreduce(&work_here, &total, 1, MPI_DOUBLE, MPI_SUM, world);
  return total;
}

/* ----------------------------------------------------------------------
   restart: a NaN marker, the work done so far and the window of the last
   step's force (so that a restart where dt changed continues it exactly);
   the velocities the next kick starts from are rebuilt in setup. Files with the work alone (no marker)
   are read too.
------------------------------------------------------------------------- */

enum RestartSlot { R_MARKER = 0, R_WORK, R_STEP, R_WINDOW_LO, R_DELIVERED, R_DT_WINDOW, NRESTART };

void FixHalfSine::write_restart(FILE *fp)
{
  double list[NRESTART];
  list[R_MARKER] = std::nan("");
  list[R_WORK] = compute_scalar();
  list[R_STEP] = static_cast<double>(force_step);
  list[R_WINDOW_LO] = window_lo;
  list[R_DELIVERED] = delivered;
  list[R_DT_WINDOW] = dt_window;
  if (comm->me == 0) {
    const int size = NRESTART * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), NRESTART, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixHalfSine::restart(char *buf)
{
  double list[NRESTART];
  std::memcpy(list, buf, sizeof(double));
  double total = list[R_MARKER];
  if (std::isnan(list[R_MARKER])) {
    std::memcpy(list, buf, sizeof(list));
    total = list[R_WORK];
    force_step = static_cast<bigint>(list[R_STEP]);
    window_lo = list[R_WINDOW_LO];
    delivered = list[R_DELIVERED];
    dt_window = list[R_DT_WINDOW];
  }
  work_here = (comm->me == 0) ? total : 0.0;
}
