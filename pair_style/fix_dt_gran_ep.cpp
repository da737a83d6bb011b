/* ----------------------------------------------------------------------
   granwave: fix dt/gran_ep (see docs/fix_dt_gran_ep.md)
------------------------------------------------------------------------- */

#include "fix_dt_gran_ep.h"

#include "simulation_time.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "output.h"
#include "pair.h"
#include "timer.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

static constexpr double DEFAULT_GROW = 1.1;

/* ----------------------------------------------------------------------
   args: ID group dt/gran_ep N fraction [pulse T Tfraction] [min dtmin]
         [max dtmax] [grow g] [end t_end]
------------------------------------------------------------------------- */

FixDtGranEP::FixDtGranEP(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fraction(0.0), pulse_t(0.0), pulse_fraction(0.0), dtmin(0.0),
    dtmax(0.0), grow(DEFAULT_GROW), every(1), t_stop(0.0), omega_max(nullptr), tc_last(0.0),
    resets(0), checked_step(-1)
{
  if (narg < 5)
    error->all(FLERR,
               "Fix dt/gran_ep expects: ID group dt/gran_ep N fraction [pulse T Tfraction] "
               "[min dtmin] [max dtmax] [grow g] [end t_end], got {} values",
               narg - 3);
  every = utils::inumeric(FLERR, arg[3], false, lmp);
  if (every < 1) error->all(FLERR, "Fix dt/gran_ep: N must be an integer >= 1, got {}", arg[3]);
  fraction = utils::numeric(FLERR, arg[4], false, lmp);
  if (!(fraction > 0.0 && fraction <= 1.0))
    error->all(FLERR,
               "Fix dt/gran_ep: fraction must be in (0, 1] (of the contact time t_c; Verlet is "
               "unstable beyond sqrt(2)), got {}",
               arg[4]);

  int iarg = 5;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (key == "pulse") {
      if (iarg + 2 >= narg)
        error->all(FLERR, "Fix dt/gran_ep keyword pulse needs two values: T Tfraction");
      pulse_t = parse_positive("pulse T", arg[iarg + 1]);
      pulse_fraction = parse_positive("pulse Tfraction", arg[iarg + 2]);
      if (pulse_fraction > 1.0)
        error->all(FLERR, "Fix dt/gran_ep: pulse Tfraction must be in (0, 1], got {}",
                   arg[iarg + 2]);
      iarg += 3;
    } else if (key == "end") {
      if (iarg + 1 >= narg) error->all(FLERR, "Fix dt/gran_ep keyword end needs a value");
      t_stop = parse_positive("end", arg[iarg + 1]);
      iarg += 2;
    } else if (key == "min" || key == "max" || key == "grow") {
      if (iarg + 1 >= narg) error->all(FLERR, "Fix dt/gran_ep keyword {} needs a value", key);
      const double value = parse_positive(key.c_str(), arg[iarg + 1]);
      if (key == "min") dtmin = value;
      else if (key == "max") dtmax = value;
      else if (value < 1.0)
        error->all(FLERR, "Fix dt/gran_ep: grow must be >= 1, got {}", arg[iarg + 1]);
      else grow = value;
      iarg += 2;
    } else {
      error->all(FLERR, "Unknown fix dt/gran_ep keyword {}: expected pulse, min, max, grow or end",
                 key);
    }
  }
  if (dtmin > 0.0 && dtmax > 0.0 && dtmin > dtmax)
    error->all(FLERR, "Fix dt/gran_ep: min {} must not exceed max {}", dtmin, dtmax);

  // with end, called every step to stop the run in time; dt still changes every N steps
  nevery = (t_stop > 0.0) ? 1 : every;
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  restart_global = 1;
  extscalar = 0;
  extvector = 0;
}

/* ---------------------------------------------------------------------- */

double FixDtGranEP::parse_positive(const char *keyword, const char *value)
{
  const double x = utils::numeric(FLERR, value, false, lmp);
  if (!(x > 0.0) || !std::isfinite(x))
    error->all(FLERR, "Fix dt/gran_ep: {} must be > 0, got {}", keyword, value);
  return x;
}

/* ---------------------------------------------------------------------- */

int FixDtGranEP::setmask()
{
  return FixConst::END_OF_STEP | FixConst::POST_RUN;
}

/* ----------------------------------------------------------------------
   the stiffest contact comes from pair gran/ep; plain velocity Verlet only
------------------------------------------------------------------------- */

void FixDtGranEP::init()
{
  if (strcmp(update->integrate_style, "verlet") != 0)
    error->all(FLERR, "Fix dt/gran_ep supports run_style verlet only, not {}",
               update->integrate_style);
  if (!atom->rmass_flag)
    error->all(FLERR, "Fix dt/gran_ep requires per-atom masses (atom_style sphere)");
  int dim = -1;
  omega_max = nullptr;
  if (force->pair) omega_max = static_cast<const double *>(force->pair->extract("omega_max", dim));
  if (!omega_max || dim != 0)
    error->all(FLERR,
               "Fix dt/gran_ep requires pair_style gran/ep (it reads the stiffest contact "
               "from it), got pair style {}",
               force->pair_style ? force->pair_style : "none");
  // fix halfsine corrects its force when dt changes (reset_dt); in setup that force must
  // already be in f, so the pulse must come first. A wall's contacts are computed in its
  // setup, so walls come first too.
  bool seen_self = false;
  wall_omega.clear();
  for (auto &ifix : modify->get_fix_list()) {
    if (ifix == this) seen_self = true;
    else if (seen_self && strcmp(ifix->style, "halfsine") == 0)
      error->all(FLERR,
                 "Fix dt/gran_ep {} must be defined after fix halfsine {} (the pulse corrects "
                 "its force when dt changes)",
                 id, ifix->id);
    else if (strcmp(ifix->style, "wall/gran_ep") == 0) {
      if (seen_self)
        error->all(FLERR,
                   "Fix dt/gran_ep {} must be defined after fix wall/gran_ep {} (the step "
                   "follows the wall's contacts, which the wall computes first)",
                   id, ifix->id);
      int wdim = -1;
      const auto *w = static_cast<const double *>(ifix->extract("omega_max", wdim));
      if (w && wdim == 0) wall_omega.push_back(w);
    }
  }
  if (dtmin > 0.0 && update->dt < dtmin && comm->me == 0)
    error->warning(FLERR, "Fix dt/gran_ep: the time step {} is below min {}; it will be raised",
                   update->dt, dtmin);
}

/* ----------------------------------------------------------------------
   reset at the start of a run only on the steps end_of_step would, and not
   again on a step already checked (a run that ended there, then a setup, or
   a restart written there), so that a run split into pieces, re-set up or
   restarted takes the same steps as one run
------------------------------------------------------------------------- */

void FixDtGranEP::setup(int /*vflag*/)
{
  if (update->ntimestep % every == 0 && update->ntimestep != checked_step) adapt();
  if (t_stop > 0.0 && GranWave::simulation_time(update) >= t_stop)
    timer->force_timeout();
}

/* ----------------------------------------------------------------------
   every N steps a new dt; with end, stop the run at the first step whose
   time reaches t_end (as fix halt does: a forced timeout, undone in post_run)
------------------------------------------------------------------------- */

void FixDtGranEP::end_of_step()
{
  if (update->ntimestep % every == 0) adapt();
  if (t_stop > 0.0 && GranWave::simulation_time(update) >= t_stop)
    timer->force_timeout();
}

/* ---------------------------------------------------------------------- */

void FixDtGranEP::post_run()
{
  if (t_stop > 0.0) timer->reset_timeout();
}

/* ----------------------------------------------------------------------
   new dt from the forces just computed: fraction * t_c of the stiffest
   contact, bead-bead or bead-wall (t_c = sqrt(2 m* / k) = sqrt(2) / omega,
   as core/timestep.py; m* = m on a wall), at most grow * dt, at most
   Tfraction * T during the pulse, within [dtmin, dtmax]; unchanged when
   nothing touches
------------------------------------------------------------------------- */

void FixDtGranEP::adapt()
{
  checked_step = update->ntimestep;
  double omega = 0.0, mine = *omega_max;
  for (const double *w : wall_omega) mine = std::max(mine, *w);
  MPI_Allreduce(&mine, &omega, 1, MPI_DOUBLE, MPI_MAX, world);

  const double dt_old = update->dt;
  double dt = dt_old;
  tc_last = 0.0;
  if (omega > 0.0) {
    tc_last = std::sqrt(2.0) / omega;
    dt = std::min(fraction * tc_last, grow * dt_old);
  }
  const double t = GranWave::simulation_time(update, dt_old);
  if (pulse_t > 0.0 && t < pulse_t) dt = std::min(dt, pulse_fraction * pulse_t);
  if (dtmax > 0.0) dt = std::min(dt, dtmax);
  if (dtmin > 0.0) dt = std::max(dt, dtmin);
  if (dt == dt_old) return;

  // the time so far at the old step, then the new step everywhere it is cached
  update->update_time();
  update->dt = dt;
  update->dt_default = 0;
  if (force->pair) force->pair->reset_dt();
  for (auto &ifix : modify->get_fix_list()) ifix->reset_dt();
  output->reset_dt();
  resets++;
}

/* ----------------------------------------------------------------------
   the time step in use
------------------------------------------------------------------------- */

double FixDtGranEP::compute_scalar()
{
  return update->dt;
}

/* ----------------------------------------------------------------------
   1: t_c of the stiffest contact at the last check (0 when none touched),
   2: number of changes of dt so far (this run)
------------------------------------------------------------------------- */

double FixDtGranEP::compute_vector(int n)
{
  return n == 0 ? tc_last : static_cast<double>(resets);
}

/* ----------------------------------------------------------------------
   restart: the step of the last check, so that a run restarted on a step
   already checked does not reset dt twice there
------------------------------------------------------------------------- */

void FixDtGranEP::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    const double step = static_cast<double>(checked_step);
    const int size = sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&step, sizeof(double), 1, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixDtGranEP::restart(char *buf)
{
  double step;
  std::memcpy(&step, buf, sizeof(double));
  checked_step = static_cast<bigint>(step);
}
