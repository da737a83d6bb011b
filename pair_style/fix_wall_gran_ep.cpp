/* ----------------------------------------------------------------------
   granwave: fix wall/gran_ep (see docs/fix_wall_gran_ep.md)
------------------------------------------------------------------------- */

#include "fix_wall_gran_ep.h"

#include "pair_gran_ep.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;
using GranWave::ContactLaw;
namespace Record = GranWave::Record;

static const char *const FACES[] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
static const char SYNTAX[] = "ID group wall/gran_ep FACE COORD rigid|E nu sigma_y";

// per-atom restart block: its length, the record size it was written with, then the state
// and the extras; the exchange buffer: the state and the extras
enum RestartField { R_LENGTH = 0, R_NSLOT, R_HEADER };
enum Extra { X_F_LAST = 0, X_PEAK, NEXTRA };
// global restart: the wall, so that a restart continues against the same one
enum WallField { W_DIM = 0, W_SIDE, W_COORD, W_RIGID, W_E, W_NU, W_SIGMA_Y, NWALL };

/* ----------------------------------------------------------------------
   args: ID group wall/gran_ep FACE COORD rigid|E nu sigma_y
------------------------------------------------------------------------- */

FixWallGranEP::FixWallGranEP(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), dim(0), side(1), coord(0.0), rigid(1), e_wall(0.0), nu_wall(0.0),
    sigma_y_wall(0.0), near_valid(0), state(nullptr), f_last(nullptr), peak(nullptr),
    force_here(0.0), elastic_here(0.0), touching_here(0), omega_max(0.0),
    totals{0.0, 0.0, 0.0, 0.0, 0.0}, forces_done(0), reduced_at(-1)
{
  parse_wall(narg, arg);

  vector_flag = 1;
  size_vector = NOUTPUT;
  global_freq = 1;
  extvector = 1;
  peratom_flag = 1;
  size_peratom_cols = 0;
  peratom_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange = NSTATE + NEXTRA;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixWallGranEP::~FixWallGranEP()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(state);
  memory->destroy(f_last);
  memory->destroy(peak);
}

/* ----------------------------------------------------------------------
   FACE, COORD and the wall's material, each checked by name
------------------------------------------------------------------------- */

void FixWallGranEP::parse_wall(int narg, char **arg)
{
  if (narg < 6)
    error->all(FLERR, "Fix wall/gran_ep expects: {}, got {} values", SYNTAX, narg - 3);
  const int face = GranWave::name_index(FACES, arg[3]);
  if (face < 0)
    error->all(FLERR, "Fix wall/gran_ep FACE must be {}, got {}", GranWave::name_choices(FACES),
               arg[3]);
  dim = face / 2;
  side = (face % 2 == 1) ? 1 : -1;
  if (domain->periodicity[dim])
    error->all(FLERR,
               "Fix wall/gran_ep {}: the box is periodic in {}; a wall needs a non-periodic "
               "boundary there (boundary f or s)",
               arg[3], "xyz"[dim]);
  coord = parse_number("COORD", arg[4]);

  const std::string mat = arg[5];
  if (mat == "rigid") {
    if (narg != 6)
      error->all(FLERR,
                 "Fix wall/gran_ep: a rigid wall takes no material values, got {} after rigid",
                 narg - 6);
    rigid = 1;
    // zero compliance: the wall's term of 1/E* vanishes; the bead's yield strength rules
    e_wall = std::numeric_limits<double>::infinity();
    nu_wall = 0.0;
    sigma_y_wall = std::numeric_limits<double>::infinity();
    return;
  }
  if (!utils::is_double(mat))
    error->all(FLERR, "Fix wall/gran_ep WALLMAT must be rigid or E nu sigma_y, got {}", mat);
  if (narg != 8)
    error->all(FLERR,
               "Fix wall/gran_ep: a wall of a material takes 3 values (E nu sigma_y), got {}",
               narg - 5);
  rigid = 0;
  e_wall = parse_number("E", arg[5]);
  nu_wall = parse_number("nu", arg[6]);
  sigma_y_wall = parse_number("sigma_y", arg[7]);
  if (!(e_wall > 0.0))
    error->all(FLERR, "Fix wall/gran_ep: the wall's Young's modulus E must be > 0, got {}", arg[5]);
  if (!(nu_wall > -1.0 && nu_wall < 0.5))
    error->all(FLERR,
               "Fix wall/gran_ep: the wall's Poisson's ratio nu must be in (-1, 0.5), got {}",
               arg[6]);
  if (!(sigma_y_wall > 0.0))
    error->all(FLERR, "Fix wall/gran_ep: the wall's yield strength sigma_y must be > 0, got {}",
               arg[7]);
}

/* ---------------------------------------------------------------------- */

double FixWallGranEP::parse_number(const char *what, const char *value)
{
  if (!utils::is_double(value))
    error->all(FLERR, "Fix wall/gran_ep {} must be a number, got {}", what, value);
  const double x = utils::numeric(FLERR, value, false, lmp);
  if (!std::isfinite(x))
    error->all(FLERR, "Fix wall/gran_ep {} must be finite, got {}", what, value);
  return x;
}

/* ---------------------------------------------------------------------- */

int FixWallGranEP::setmask()
{
  return FixConst::POST_NEIGHBOR | FixConst::POST_FORCE;
}

/* ----------------------------------------------------------------------
   the law of each atom type on this wall, from pair gran/ep's coefficients
------------------------------------------------------------------------- */

void FixWallGranEP::init()
{
  near_valid = 0;    // a run may start without a neighbour list build (run N pre no)
  if (update->whichflag == 2)
    error->all(FLERR,
               "Fix wall/gran_ep {} does not take part in energy minimisation; unfix it before "
               "minimize",
               id);
  if (strcmp(update->integrate_style, "verlet") != 0)
    error->all(FLERR, "Fix wall/gran_ep supports run_style verlet only, not {}",
               update->integrate_style);
  if (!atom->radius_flag)
    error->all(FLERR, "Fix wall/gran_ep requires atom attribute radius (use atom_style sphere)");
  auto *pair = dynamic_cast<PairGranEP *>(force->pair_match("gran/ep", 1));
  if (!pair)
    error->all(FLERR,
               "Fix wall/gran_ep requires pair_style gran/ep (the beads' side of the contact law "
               "comes from its pair_coeff), got pair style {}",
               force->pair_style ? force->pair_style : "none");

  const int ntypes = atom->ntypes;
  laws.assign(ntypes + 1, ContactLaw());
  has_law.assign(ntypes + 1, 0);
  for (int t = 1; t <= ntypes; t++)
    has_law[t] = pair->wall_law(t, e_wall, nu_wall, sigma_y_wall, laws[t]) ? 1 : 0;

  int missing = ntypes + 1;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && !has_law[atom->type[i]])
      missing = MIN(missing, atom->type[i]);
  int first = 0;
  MPI_Allreduce(&missing, &first, 1, MPI_INT, MPI_MIN, world);
  if (first <= ntypes)
    error->all(FLERR,
               "Fix wall/gran_ep {}: atoms of type {} touch the wall but pair gran/ep has no "
               "pair_coeff {} {} (the wall takes the material of type I from pair_coeff I I)",
               id, first, first, first);
}

/* ----------------------------------------------------------------------
   the wall force of the current positions, history frozen (as the pair's)
------------------------------------------------------------------------- */

void FixWallGranEP::setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::setup_post_neighbor()
{
  post_neighbor();
}

/* ----------------------------------------------------------------------
   the atoms that can touch the wall before the next build: between builds
   an atom moves less than skin/2 since the last one (LAMMPS rebuilds the
   lists before that, check yes), so one a skin away cannot reach the wall
------------------------------------------------------------------------- */

void FixWallGranEP::post_neighbor()
{
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const double *radius = atom->radius;
  double **x = atom->x;
  const double reach = -neighbor->skin;
  near.clear();
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double alpha = radius[i] - side * (coord - x[i][dim]);
    if (alpha > reach || f_last[i] != 0.0) near.push_back(i);
  }
  near_valid = 1;
}

/* ----------------------------------------------------------------------
   wall force on every group atom near the wall; records advance (not in
   setup), and each atom's impulse gains dt (F_last + F_now) / 2, what
   velocity Verlet's two half kicks of this step took from the wall
------------------------------------------------------------------------- */

void FixWallGranEP::post_force(int /*vflag*/)
{
  if (!near_valid) post_neighbor();
  double **x = atom->x;
  const double *radius = atom->radius;
  const bool store = !update->setupflag;    // history is frozen in setup

  Sums sums;
  for (const int i : near) {
    const double alpha = radius[i] - side * (coord - x[i][dim]);
    // apart now and at the last force computation: nothing to do
    if (alpha > 0.0 || f_last[i] != 0.0) contact(i, alpha, store, sums);
  }

  if (sums.beyond >= 0) {
    const int i = sums.beyond;
    const double ratio = 1.0 - side * (coord - x[i][dim]) / radius[i];
    error->one(FLERR,
               "Fix wall/gran_ep {}: atom {} overlaps the wall by {:.4g} of its radius, its "
               "centre is beyond the wall (placed there, or a time step far too large)",
               id, atom->tag[i], ratio);
  }

  force_here = sums.force;
  elastic_here = sums.energy;
  touching_here = sums.touching;
  omega_max = std::sqrt(sums.omega2_max);
  forces_done++;
}

/* ----------------------------------------------------------------------
   atom i at overlap alpha, touching now or at the last force computation:
   its wall force, record, largest overlap and impulse
------------------------------------------------------------------------- */

void FixWallGranEP::contact(int i, double alpha, bool store, Sums &sums)
{
  double *s = state[i];
  double force = 0.0;
  if (alpha > 0.0) {
    const double rstar = atom->radius[i];
    if (alpha > rstar && sums.beyond < 0) sums.beyond = i;
    const ContactLaw &law = laws[atom->type[i]];
    double energy;
    double slope_n = 1.5, slope_from = 0.0;    // stiffness ~ n F / (alpha - alpha_R)
    if (law.elastic() || (s[Record::ALPHA_MAX] == 0.0 && alpha <= law.alpha_y(rstar))) {
      // Hertz, and no record: as the pair, a contact is remembered once it yields
      force = law.loading_force(rstar, alpha);
      energy = 0.4 * force * alpha;
    } else {
      double scratch[Record::NSLOT];
      double *rec = s;
      if (!store) {
        std::memcpy(scratch, s, sizeof(scratch));
        rec = scratch;
      }
      Record::advance(law, rstar, alpha, rec, force, &energy);
      slope_n = rec[Record::EXPONENT];
      slope_from = rec[Record::ALPHA_R];
    }
    if (force > 0.0) {
      atom->f[i][dim] -= side * force;
      sums.force += force;
      sums.energy += energy;
      sums.touching++;
      if (atom->rmass) {
        const double omega2 = slope_n * force / (alpha - slope_from) / atom->rmass[i];
        if (omega2 > sums.omega2_max) sums.omega2_max = omega2;
      }
    }
    if (store && alpha > peak[i]) peak[i] = alpha;
  }
  if (store) s[IMPULSE] += 0.5 * update->dt * (f_last[i] + force);
  f_last[i] = force;
}

/* ----------------------------------------------------------------------
   1 wall force, 2 impulse, 3 dissipated energy, 4 elastic energy, 5 atoms
   touching; summed over ranks once per force computation
------------------------------------------------------------------------- */

double FixWallGranEP::compute_vector(int n)
{
  if (reduced_at != forces_done) {
    double local[NOUTPUT] = {force_here, 0.0, 0.0, elastic_here,
                             static_cast<double>(touching_here)};
    for (int i = 0; i < atom->nlocal; i++) {
      local[O_IMPULSE] += state[i][IMPULSE];
      local[O_DISSIPATED] += Record::dissipation(state[i]);
    }
    MPI_Allreduce(local, totals, NOUTPUT, MPI_DOUBLE, MPI_SUM, world);
    reduced_at = forces_done;
  }
  return totals[n];
}

/* ----------------------------------------------------------------------
   omega_max (dim 0): sqrt(k/m) of this rank's stiffest wall contact in the
   last force computation, read by fix dt/gran_ep
------------------------------------------------------------------------- */

void *FixWallGranEP::extract(const char *str, int &dim0)
{
  if (strcmp(str, "omega_max") == 0) {
    dim0 = 0;
    return (void *) &omega_max;
  }
  return nullptr;
}

/* ----------------------------------------------------------------------
   restart: the wall, checked when the fix is given again after read_restart
------------------------------------------------------------------------- */

void FixWallGranEP::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    const double wall[NWALL] = {static_cast<double>(dim), static_cast<double>(side), coord,
                                static_cast<double>(rigid), e_wall, nu_wall, sigma_y_wall};
    const int size = sizeof(wall);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(wall, sizeof(double), NWALL, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::restart(char *buf)
{
  double wall[NWALL];
  std::memcpy(wall, buf, sizeof(wall));
  const bool same = wall[W_DIM] == dim && wall[W_SIDE] == side && wall[W_COORD] == coord &&
      wall[W_RIGID] == rigid && wall[W_E] == e_wall && wall[W_NU] == nu_wall &&
      wall[W_SIGMA_Y] == sigma_y_wall;
  if (!same) {
    const int face = 2 * static_cast<int>(wall[W_DIM]) + (wall[W_SIDE] > 0 ? 1 : 0);
    const std::string was = (wall[W_RIGID] != 0.0)
        ? std::string("rigid")
        : fmt::format("{} {} {}", wall[W_E], wall[W_NU], wall[W_SIGMA_Y]);
    const std::string now =
        rigid ? std::string("rigid") : fmt::format("{} {} {}", e_wall, nu_wall, sigma_y_wall);
    error->all(FLERR,
               "Fix wall/gran_ep {}: the restart file's wall is {} {} {} but this command gives "
               "{} {} {}; give the same wall to continue its contacts, or another fix ID for a "
               "new wall",
               id, FACES[face], wall[W_COORD], was, FACES[2 * dim + (side > 0 ? 1 : 0)], coord,
               now);
  }
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::grow_arrays(int nmax)
{
  memory->grow(state, nmax, NSTATE, "wall/gran_ep:state");
  memory->grow(f_last, nmax, "wall/gran_ep:f_last");
  memory->grow(peak, nmax, "wall/gran_ep:peak");
  vector_atom = peak;
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::copy_arrays(int i, int j, int /*delflag*/)
{
  std::memcpy(state[j], state[i], sizeof(double) * NSTATE);
  f_last[j] = f_last[i];
  peak[j] = peak[i];
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::set_arrays(int i)
{
  for (int s = 0; s < NSTATE; s++) state[i][s] = 0.0;
  f_last[i] = peak[i] = 0.0;
}

/* ----------------------------------------------------------------------
   migration: the state, then the largest overlap
------------------------------------------------------------------------- */

int FixWallGranEP::pack_exchange(int i, double *buf)
{
  std::memcpy(buf, state[i], sizeof(double) * NSTATE);
  buf[NSTATE + X_F_LAST] = f_last[i];
  buf[NSTATE + X_PEAK] = peak[i];
  return NSTATE + NEXTRA;
}

/* ---------------------------------------------------------------------- */

int FixWallGranEP::unpack_exchange(int nlocal, double *buf)
{
  std::memcpy(state[nlocal], buf, sizeof(double) * NSTATE);
  f_last[nlocal] = buf[NSTATE + X_F_LAST];
  peak[nlocal] = buf[NSTATE + X_PEAK];
  return NSTATE + NEXTRA;
}

/* ----------------------------------------------------------------------
   restart: length of this block, record size, the state, the last force and
   the largest overlap
------------------------------------------------------------------------- */

int FixWallGranEP::pack_restart(int i, double *buf)
{
  buf[R_LENGTH] = R_HEADER + NSTATE + NEXTRA;
  buf[R_NSLOT] = Record::NSLOT;
  std::memcpy(buf + R_HEADER, state[i], sizeof(double) * NSTATE);
  buf[R_HEADER + NSTATE + X_F_LAST] = f_last[i];
  buf[R_HEADER + NSTATE + X_PEAK] = peak[i];
  return R_HEADER + NSTATE + NEXTRA;
}

/* ---------------------------------------------------------------------- */

void FixWallGranEP::unpack_restart(int nlocal, int nth)
{
  double *block = atom->extra[nlocal];
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(block[m]);
  block += m;
  if (static_cast<int>(block[R_NSLOT]) != Record::NSLOT)
    error->one(FLERR,
               "Fix wall/gran_ep {}: the restart file's wall records hold {} values each but "
               "this build uses {}; rerun from the input script",
               id, static_cast<int>(block[R_NSLOT]), static_cast<int>(Record::NSLOT));
  std::memcpy(state[nlocal], block + R_HEADER, sizeof(double) * NSTATE);
  f_last[nlocal] = block[R_HEADER + NSTATE + X_F_LAST];
  peak[nlocal] = block[R_HEADER + NSTATE + X_PEAK];
}

/* ---------------------------------------------------------------------- */

int FixWallGranEP::size_restart(int /*i*/)
{
  return R_HEADER + NSTATE + NEXTRA;
}

/* ---------------------------------------------------------------------- */

int FixWallGranEP::maxsize_restart()
{
  return R_HEADER + NSTATE + NEXTRA;
}

/* ---------------------------------------------------------------------- */

double FixWallGranEP::memory_usage()
{
  return static_cast<double>(atom->nmax) * sizeof(double) * (NSTATE + NEXTRA);
}
