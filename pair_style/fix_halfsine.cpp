/* ----------------------------------------------------------------------
   granwave: fix halfsine (see docs/fix_halfsine.md)
------------------------------------------------------------------------- */

#include "fix_halfsine.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr double MIN_PULSE_STEPS = 20.0;

/* ----------------------------------------------------------------------
   args: ID group halfsine P T [dir x|y|z]
------------------------------------------------------------------------- */

FixHalfSine::FixHalfSine(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), amplitude(0.0), duration(0.0), dim(0), force_now(0.0),
    power_before(0.0), work_here(0.0)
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
  return FixConst::POST_FORCE | FixConst::END_OF_STEP;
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
                   "Fix halfsine: the pulse lasts {:.3g} time steps (T = {}, dt = {}): its "
                   "impulse 2PT/pi is applied exactly, but its shape only as {} step averages; "
                   "use at least {} steps per pulse to resolve it",
                   steps, duration, update->dt, static_cast<int>(std::ceil(steps)) + 1,
                   MIN_PULSE_STEPS);
}

/* ----------------------------------------------------------------------
   apply the force of the current time; start the work integral's step
------------------------------------------------------------------------- */

void FixHalfSine::setup(int vflag)
{
  post_force(vflag);
  power_before = local_power();
}

/* ---------------------------------------------------------------------- */

void FixHalfSine::post_force(int /*vflag*/)
{
  const double dt = update->dt;
  const double t = update->atime + (update->ntimestep - update->atimestep) * dt;
  // velocity Verlet applies the force of step n for dt (half before, half after t_n), the
  // force of t = 0 only for dt/2: the pulse's mean over that window makes the impulse exact
  force_now = (t > 0.0) ? pulse_mean(t - 0.5 * dt, t + 0.5 * dt) : pulse_mean(0.0, 0.5 * dt);
  if (force_now == 0.0) return;
  double **f = atom->f;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) f[i][dim] += force_now;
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
   work += dt/2 (f v before + f v now), with full-step velocities
------------------------------------------------------------------------- */

void FixHalfSine::end_of_step()
{
  const double power_now = local_power();
  work_here += 0.5 * update->dt * (power_before + power_now);
  power_before = power_now;
}

/* ---------------------------------------------------------------------- */

double FixHalfSine::local_power() const
{
  if (force_now == 0.0) return 0.0;
  double **v = atom->v;
  const int *mask = atom->mask;
  double sum = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) sum += force_now * v[i][dim];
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
   restart: the work done so far (the step's f.v is rebuilt in setup)
------------------------------------------------------------------------- */

void FixHalfSine::write_restart(FILE *fp)
{
  double total = compute_scalar();
  if (comm->me == 0) {
    const int size = sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&total, sizeof(double), 1, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixHalfSine::restart(char *buf)
{
  double total;
  std::memcpy(&total, buf, sizeof(double));
  work_here = (comm->me == 0) ? total : 0.0;
}
