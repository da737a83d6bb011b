/* ----------------------------------------------------------------------
   granwave: pair style gran/ep (see docs/pair_gran_ep.md)
------------------------------------------------------------------------- */

#include "pair_gran_ep.h"

#include "atom.h"
#include "comm.h"
#include "contact_record.h"
#include "domain.h"
#include "error.h"
#include "fix_gran_ep_history.h"
#include "granwave_warnings.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

using namespace LAMMPS_NS;
using GranWave::Branch;
using GranWave::ContactLaw;
using GranWave::Model;
using GranWave::MODEL_NAMES;
namespace Record = GranWave::Record;

static const char HISTORY_ID[] = "GRAN_EP_HISTORY";

// consistent mechanical unit systems, where pressure = force / area
static const char *const UNIT_STYLES[] = {"si", "cgs", "micro", "nano", "lj"};

// defaults of the pair_style keywords
static constexpr int DEFAULT_MAX_CONTACTS = 12;
static constexpr double DEFAULT_WARN_OVERLAP = 0.2;
static constexpr double DEFAULT_MAX_OVERLAP = 1.0;

// restart settings: a file written with loading_work trapezoid starts with this marker and
// the rule's index; with gauss, the default, the marker is left out and the file is the
// layout from before loading_work existed, byte for byte (it starts with pag_form, >= 0)
static constexpr int RESTART_LOADING_WORK = -2;

// omega dt of the stiffest contact: warn beyond 0.3 (fewer than ~20 steps per oscillation
// period, energy errors of order 1e-3), stop beyond 2 (velocity Verlet is unstable)
static constexpr double WARN_OMEGA_DT = 0.3;
static constexpr double MAX_OMEGA_DT = 2.0;

enum SingleExtra { P_ALPHA = 0, P_ALPHA_MAX, P_FORCE, P_DISSIPATED, P_ALPHA_R, NEXTRA_SINGLE };

/* ---------------------------------------------------------------------- */

PairGranEP::PairGranEP(LAMMPS *lmp) :
    Pair(lmp), e_mod(nullptr), nu(nullptr), sigma_y(nullptr), estar(nullptr), model(nullptr),
    maxrad(nullptr), laws(nullptr), pag_form(GranWave::PagForm::PRINTED),
    thornton_pressure(GranWave::ThorntonPressure::P_Y),
    loading_work(GranWave::LoadingWork::GAUSS), max_contacts(DEFAULT_MAX_CONTACTS),
    warn_overlap(DEFAULT_WARN_OVERLAP), max_overlap(DEFAULT_MAX_OVERLAP), history(nullptr),
    created_history(0), warned_overlap(0), warned_mixing(0), warned_timestep(0), omega_max(0.0),
    worst_overlap{0.0, 0, 0}
{
  single_enable = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  restartinfo = 1;
  writedata = 0;

  single_extra = NEXTRA_SINGLE;
  svector = new double[NEXTRA_SINGLE];
  nextra = 1;
  pvector = new double[nextra];
  pvector[0] = 0.0;
}

/* ---------------------------------------------------------------------- */

PairGranEP::~PairGranEP()
{
  if (copymode) return;
  delete[] svector;
  delete[] pvector;
  if (created_history && modify && modify->get_fix_by_id(HISTORY_ID))
    modify->delete_fix(HISTORY_ID);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(e_mod);
    memory->destroy(nu);
    memory->destroy(sigma_y);
    memory->destroy(estar);
    memory->destroy(model);
    delete[] maxrad;
    for (int i = 0; i <= atom->ntypes; i++) delete[] laws[i];
    delete[] laws;
  }
}

/* ----------------------------------------------------------------------
   normal forces, elastic energy and history updates for all contacts
------------------------------------------------------------------------- */

void PairGranEP::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **f = atom->f;
  const double *radius = atom->radius;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const bool store = !update->setupflag;    // history is frozen in setup
  const double *rmass = atom->rmass;
  const double dtsq = update->dt * update->dt;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  double scratch[Record::NSLOT];
  double omega2_max = 0.0;    // the stiffest contact, for fix dt/gran_ep

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[i][0], ytmp = x[i][1], ztmp = x[i][2];
    const double radi = radius[i];
    const int itype = type[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];

    // the neighbours that touch i, in list order: most are apart (a wave's chain, a packing
    // ahead of its front), and a loop that only filters them stays tight
    if (jnum > static_cast<int>(touching.size())) touching.resize(jnum);
    int ntouch = 0;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radsum = radi + radius[j];
      // apart: no force, records stay as they are
      if (rsq < radsum * radsum) touching[ntouch++] = {j, delx, dely, delz, rsq, radsum};
    }

    for (int t = 0; t < ntouch; t++) {
      const Touching &c = touching[t];
      const int j = c.j;
      const double delx = c.delx, dely = c.dely, delz = c.delz, rsq = c.rsq, radsum = c.radsum;
      const int jtype = type[j];
      const ContactLaw &law = laws[itype][jtype];
      const double r = std::sqrt(rsq);
      const double alpha = radsum - r;
      const double rstar = radi * radius[j] / radsum;
      if (alpha > warn_overlap * rstar) check_overlap(alpha, rstar, i, j);

      double force, energy = 0.0;
      double slope_n = 1.5, slope_from = 0.0;    // stiffness ~ n F / (alpha - alpha_R)
      double *rec = law.elastic() ? nullptr : history->find(i, tag[j]);
      if (!rec && (law.elastic() || alpha <= law.alpha_y(rstar))) {
        // Hertz, and no record: a contact is remembered only once it yields
        force = law.loading_force(rstar, alpha);
        if (eflag) energy = 0.4 * force * alpha;
      } else {
        if (!store) {
          if (rec) std::memcpy(scratch, rec, sizeof(scratch));
          else std::memset(scratch, 0, sizeof(scratch));
          rec = scratch;
        } else if (!rec) {
          rec = remember(i, tag[j]);
        }
        const bool changed =
            Record::advance(law, rstar, alpha, rec, force, eflag ? &energy : nullptr);
        slope_n = rec[Record::EXPONENT];
        slope_from = rec[Record::ALPHA_R];
        if (store && changed && j < nlocal) {
          double *mirror = history->find(j, tag[i]);
          if (!mirror) mirror = remember(j, tag[i]);
          std::memcpy(mirror, rec, sizeof(double) * Record::NSLOT);
        }
      }

      if (rmass && force > 0.0) {
        // (omega dt)^2 of the contact as a two-body oscillator, with the branch's stiffness
        // (at least the loading stiffness): Verlet is unstable beyond omega dt = 2
        const double k = slope_n * force / (alpha - slope_from);
        const double omega2 = k * (1.0 / rmass[i] + 1.0 / rmass[j]);
        if (omega2 > omega2_max) omega2_max = omega2;
        const double wdt2 = omega2 * dtsq;
        if (wdt2 > WARN_OMEGA_DT * WARN_OMEGA_DT) check_timestep(std::sqrt(wdt2), i, j);
      }

      const double fpair = force / r;
      const double fx = delx * fpair, fy = dely * fpair, fz = delz * fpair;
      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      if (j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
      }
      if (evflag) ev_tally_xyz(i, j, nlocal, 0, energy, 0.0, fx, fy, fz, delx, dely, delz);
    }
  }

  if (store && history) forget_mirrors_elsewhere();
  omega_max = std::sqrt(omega2_max);
  if (update->setupflag) report_setup_overlap();
  if (eflag_global) pvector[0] = dissipated_here();
}

/* ----------------------------------------------------------------------
   overlaps beyond max_overlap found in setup: one error on all ranks
------------------------------------------------------------------------- */

void PairGranEP::report_setup_overlap()
{
  struct {
    double ratio;
    int rank;
  } mine = {worst_overlap.ratio, comm->me}, worst = {0.0, 0};
  tagint pair[2] = {worst_overlap.atom1, worst_overlap.atom2};
  worst_overlap = {0.0, 0, 0};    // the next setup starts afresh
  MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  if (worst.ratio <= max_overlap) return;
  MPI_Bcast(pair, 2, MPI_LMP_TAGINT, worst.rank, world);
  error->all(FLERR,
             "Pair gran/ep: overlap alpha/R* = {:.4g} between atoms {} and {} exceeds "
             "max_overlap {:.4g}; the contact law means nothing there (beads placed inside "
             "each other?)",
             worst.ratio, pair[0], pair[1], max_overlap);
}

/* ----------------------------------------------------------------------
   new record of atom i for partner ID; a full table first forgets its
   oldest record whose partner is out of reach, else stops the run
------------------------------------------------------------------------- */

double *PairGranEP::remember(int i, tagint partner)
{
  if (history->full(i)) {
    const int k = out_of_reach(i);
    if (k < 0)
      error->one(FLERR,
                 "Pair gran/ep: atom {} would remember more than {} contacts; raise the "
                 "pair_style gran/ep keyword max_contacts (all {} remembered partners are within "
                 "reach, so none can be forgotten)",
                 atom->tag[i], history->capacity(), history->count(i));
    const tagint gone = history->partner(i, k);
    forget(i, k);
    // the partner's copy goes too: now if this rank owns it, else by its owner at the end
    // of this force computation (the partner cannot touch i before then)
    const int m = atom->map(gone);
    if (m >= 0 && m < atom->nlocal) {
      forget_mirror(m, atom->tag[i]);
    } else {
      evicted_elsewhere.push_back(gone);
      evicted_elsewhere.push_back(atom->tag[i]);
    }
  }
  return history->insert(i, partner);
}

/* ----------------------------------------------------------------------
   first record of atom i, in table order (the oldest), whose partner cannot
   touch i before the next neighbour list build: not on this rank (neither
   owned nor ghost), or farther than R_i + R_j + skin; -1 when there is none
------------------------------------------------------------------------- */

int PairGranEP::out_of_reach(int i) const
{
  if (atom->map_style == Atom::MAP_NONE)
    error->one(FLERR,
               "Pair gran/ep: atom {} needs room for one more contact record, and finding a "
               "partner out of reach needs an atom map: add 'atom_modify map array' (or hash)",
               atom->tag[i]);
  double **x = atom->x;
  const double *radius = atom->radius;
  for (int k = 0; k < history->count(i); k++) {
    int m = atom->map(history->partner(i, k));
    if (m < 0) return k;
    m = domain->closest_image(i, m);
    const double delx = x[i][0] - x[m][0];
    const double dely = x[i][1] - x[m][1];
    const double delz = x[i][2] - x[m][2];
    const double reach = radius[i] + radius[m] + neighbor->skin;
    if (delx * delx + dely * dely + delz * delz > reach * reach) return k;
  }
  return -1;
}

/* ----------------------------------------------------------------------
   drop record k of atom i, keeping its share (half) of the contact's
   dissipation in the atom's forgotten dissipation
------------------------------------------------------------------------- */

void PairGranEP::forget(int i, int k)
{
  history->forgotten(i) += 0.5 * Record::dissipation(history->values(i, k));
  history->remove(i, k);
}

/* ----------------------------------------------------------------------
   forget the record of owned atom j for partner ID, if it has one
------------------------------------------------------------------------- */

void PairGranEP::forget_mirror(int j, tagint partner)
{
  for (int k = 0; k < history->count(j); k++)
    if (history->partner(j, k) == partner) {
      forget(j, k);
      return;
    }
}

/* ----------------------------------------------------------------------
   owners forget the partner's copies of records evicted on other ranks, so
   both copies of a contact's record are gone by the end of every force
   computation (collective; one reduction when nothing was evicted)
------------------------------------------------------------------------- */

void PairGranEP::forget_mirrors_elsewhere()
{
  const int nprocs = comm->nprocs;
  const int mine = static_cast<int>(evicted_elsewhere.size());
  if (nprocs == 1) {
    // one rank owns every atom: only a partner deleted since the contact lands here
    evicted_elsewhere.clear();
    return;
  }
  int total = 0;
  MPI_Allreduce(&mine, &total, 1, MPI_INT, MPI_SUM, world);
  if (total == 0) return;

  std::vector<int> counts(nprocs), offsets(nprocs, 0);
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int p = 1; p < nprocs; p++) offsets[p] = offsets[p - 1] + counts[p - 1];
  std::vector<tagint> all(total);
  MPI_Allgatherv(evicted_elsewhere.data(), mine, MPI_LMP_TAGINT, all.data(), counts.data(),
                 offsets.data(), MPI_LMP_TAGINT, world);
  evicted_elsewhere.clear();

  for (int k = 0; k < total; k += 2) {
    const int m = atom->map(all[k]);
    if (m >= 0 && m < atom->nlocal) forget_mirror(m, all[k + 1]);
  }
}

/* ----------------------------------------------------------------------
   dissipation held by owned atoms: each contact is stored twice, and the
   forgotten dissipation already holds the share of the evicted copy
------------------------------------------------------------------------- */

double PairGranEP::dissipated_here() const
{
  if (!history) return 0.0;
  double sum = 0.0, forgotten = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    for (int k = 0; k < history->count(i); k++) sum += Record::dissipation(history->values(i, k));
    forgotten += history->forgotten(i);
  }
  return 0.5 * sum + forgotten;
}

/* ----------------------------------------------------------------------
   overlaps beyond the fitted range: one warning, then an error at the limit
------------------------------------------------------------------------- */

void PairGranEP::check_overlap(double alpha, double rstar, int i, int j)
{
  const double ratio = alpha / rstar;
  if (ratio > max_overlap && update->setupflag) {
    // in setup, report collectively after the loop (error->all, output never lost)
    if (ratio > worst_overlap.ratio) worst_overlap = {ratio, atom->tag[i], atom->tag[j]};
    return;
  }
  if (ratio > max_overlap)
    error->one(FLERR,
               "Pair gran/ep: overlap alpha/R* = {:.4g} between atoms {} and {} exceeds "
               "max_overlap {:.4g}; the contact law means nothing there (time step too large, "
               "or beads placed inside each other?)",
               ratio, atom->tag[i], atom->tag[j], max_overlap);
  if (!warned_overlap) {
    warned_overlap = 1;
    error->warning(FLERR,
                   "Pair gran/ep: overlap alpha/R* = {:.4g} between atoms {} and {} is beyond "
                   "warn_overlap {:.4g}: the PAG law was fitted on smaller overlaps and "
                   "every model here assumes small strains; forces are extrapolated "
                   "(warned once per process)",
                   ratio, atom->tag[i], atom->tag[j], warn_overlap);
  }
}

/* ----------------------------------------------------------------------
   a contact too stiff for the time step: one warning, then an error at the
   stability limit of velocity Verlet
------------------------------------------------------------------------- */

void PairGranEP::check_timestep(double omega_dt, int i, int j)
{
  if (omega_dt > MAX_OMEGA_DT)
    error->one(FLERR,
               "Pair gran/ep: the contact between atoms {} and {} oscillates with omega dt = "
               "{:.3g} > {} at time step {}: velocity Verlet is unstable; use a time step below "
               "{:.3g}",
               atom->tag[i], atom->tag[j], omega_dt, MAX_OMEGA_DT, update->dt,
               update->dt * WARN_OMEGA_DT / omega_dt);
  if (!warned_timestep) {
    warned_timestep = 1;
    error->warning(FLERR,
                   "{} {} and {} oscillates with omega dt = {:.3g} at time step {}: fewer "
                   "than {:.0f} steps per period, expect energy errors of ~{:.1g}; a time step "
                   "below {:.3g} resolves it (warned once per process)",
                   GranWave::warning_text(GranWave::Warning::OSCILLATION), atom->tag[i], atom->tag[j], omega_dt, update->dt, 2.0 * M_PI / omega_dt,
                   omega_dt * omega_dt / 24.0, update->dt * WARN_OMEGA_DT / omega_dt);
  }
}

/* ----------------------------------------------------------------------
   allocate per-type arrays
------------------------------------------------------------------------- */

void PairGranEP::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(e_mod, n, n, "pair:e_mod");
  memory->create(nu, n, n, "pair:nu");
  memory->create(sigma_y, n, n, "pair:sigma_y");
  memory->create(estar, n, n, "pair:estar");
  memory->create(model, n, n, "pair:model");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      e_mod[i][j] = nu[i][j] = sigma_y[i][j] = estar[i][j] = 0.0;
      model[i][j] = -1;
    }
  maxrad = new double[n];
  laws = new ContactLaw *[n];
  for (int i = 0; i < n; i++) laws[i] = new ContactLaw[n];
}

/* ----------------------------------------------------------------------
   pair_style gran/ep [keyword value ...]
------------------------------------------------------------------------- */

void PairGranEP::settings(int narg, char **arg)
{
  // a repeated pair_style command re-specifies every setting: start from the defaults
  pag_form = GranWave::PagForm::PRINTED;
  thornton_pressure = GranWave::ThorntonPressure::P_Y;
  loading_work = GranWave::LoadingWork::GAUSS;
  max_contacts = DEFAULT_MAX_CONTACTS;
  warn_overlap = DEFAULT_WARN_OVERLAP;
  max_overlap = DEFAULT_MAX_OVERLAP;

  for (int iarg = 0; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg)
      error->all(FLERR, "Pair style gran/ep keyword {} needs a value", key);
    const std::string val = arg[iarg + 1];
    if (key == "pag_form") {
      const int k = GranWave::name_index(GranWave::PAG_FORM_NAMES, val.c_str());
      if (k < 0)
        error->all(FLERR, "Pair style gran/ep pag_form must be {}, got {}",
                   GranWave::name_choices(GranWave::PAG_FORM_NAMES), val);
      pag_form = static_cast<GranWave::PagForm>(k);
    } else if (key == "thornton_pressure") {
      const int k = GranWave::name_index(GranWave::THORNTON_PRESSURE_NAMES, val.c_str());
      if (k < 0)
        error->all(FLERR, "Pair style gran/ep thornton_pressure must be {}, got {}",
                   GranWave::name_choices(GranWave::THORNTON_PRESSURE_NAMES), val);
      thornton_pressure = static_cast<GranWave::ThorntonPressure>(k);
    } else if (key == "loading_work") {
      const int k = GranWave::name_index(GranWave::LOADING_WORK_NAMES, val.c_str());
      if (k < 0)
        error->all(FLERR, "Pair style gran/ep loading_work must be {}, got {}",
                   GranWave::name_choices(GranWave::LOADING_WORK_NAMES), val);
      loading_work = static_cast<GranWave::LoadingWork>(k);
    } else if (key == "max_contacts") {
      max_contacts = utils::inumeric(FLERR, val, false, lmp);
      if (max_contacts < 1)
        error->all(FLERR, "Pair style gran/ep max_contacts must be >= 1, got {}", max_contacts);
    } else if (key == "warn_overlap") {
      warn_overlap = utils::numeric(FLERR, val, false, lmp);
      if (warn_overlap <= 0.0)
        error->all(FLERR, "Pair style gran/ep warn_overlap must be > 0, got {}", warn_overlap);
    } else if (key == "max_overlap") {
      max_overlap = utils::numeric(FLERR, val, false, lmp);
      if (max_overlap <= 0.0 || max_overlap > 2.0)
        error->all(FLERR, "Pair style gran/ep max_overlap must be in (0, 2], got {}",
                   max_overlap);
    } else {
      error->all(FLERR,
                 "Unknown pair style gran/ep keyword {}: expected pag_form, thornton_pressure, "
                 "loading_work, max_contacts, warn_overlap or max_overlap",
                 key);
    }
  }
  if (warn_overlap > max_overlap)
    error->all(FLERR, "Pair style gran/ep warn_overlap {} must not exceed max_overlap {}",
               warn_overlap, max_overlap);
}

/* ----------------------------------------------------------------------
   pair_coeff I J pag|thornton E nu sigma_y  or  pair_coeff I J hertz E nu
------------------------------------------------------------------------- */

void PairGranEP::coeff(int narg, char **arg)
{
  if (narg < 3)
    error->all(FLERR, "Pair coeff for gran/ep expects: I J model E nu [sigma_y], got {} values",
               narg);
  if (!allocated) allocate();

  const std::string name = arg[2];
  const int m = GranWave::name_index(MODEL_NAMES, name.c_str());
  if (m < 0)
    error->all(FLERR, "Unknown gran/ep model {}: expected {}", name,
               GranWave::name_choices(MODEL_NAMES));

  const int nparam = (m == static_cast<int>(Model::HERTZ)) ? 2 : 3;
  if (narg != 3 + nparam)
    error->all(FLERR, "Pair coeff {} for gran/ep expects {} values after the model ({}), got {}",
               name, nparam, nparam == 2 ? "E nu" : "E nu sigma_y", narg - 3);

  const double e = utils::numeric(FLERR, arg[3], false, lmp);
  const double poisson = utils::numeric(FLERR, arg[4], false, lmp);
  const double sy = (nparam == 3) ? utils::numeric(FLERR, arg[5], false, lmp) : 0.0;
  if (!(e > 0.0)) error->all(FLERR, "Pair gran/ep: Young's modulus E must be > 0, got {}", e);
  if (!(poisson > -1.0 && poisson < 0.5))
    error->all(FLERR, "Pair gran/ep: Poisson's ratio nu must be in (-1, 0.5), got {}", poisson);
  if (nparam == 3 && !(sy > 0.0))
    error->all(FLERR, "Pair gran/ep: yield strength sigma_y must be > 0, got {}", sy);

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      model[i][j] = model[j][i] = m;
      e_mod[i][j] = e_mod[j][i] = e;
      nu[i][j] = nu[j][i] = poisson;
      sigma_y[i][j] = sigma_y[j][i] = sy;
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients (no type pair set)");
}

/* ----------------------------------------------------------------------
   requirements, neighbor list, largest radii, history storage
------------------------------------------------------------------------- */

void PairGranEP::init_style()
{
  if (!atom->radius_flag)
    error->all(FLERR, "Pair gran/ep requires atom attribute radius (use atom_style sphere)");
  if (force->newton_pair)
    error->all(FLERR,
               "Pair gran/ep requires newton pair off ('newton off'): contact history is kept "
               "on both atoms of a contact");
  bool units_ok = false;
  for (const char *u : UNIT_STYLES)
    if (strcmp(update->unit_style, u) == 0) units_ok = true;
  if (!units_ok)
    error->all(FLERR,
               "Pair gran/ep does not support units {}: E and sigma_y must be force/area, "
               "which holds for units si, cgs, micro, nano and lj",
               update->unit_style);

  neighbor->add_request(this, NeighConst::REQ_SIZE);

  // largest radius per type sets the cutoff; radii must be positive
  const int ntypes = atom->ntypes;
  std::vector<double> local(ntypes + 1, 0.0);
  const double *radius = atom->radius;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(radius[i] > 0.0))
      error->one(FLERR, "Pair gran/ep: atom {} has radius {}; radii must be > 0", atom->tag[i],
                 radius[i]);
    local[type[i]] = MAX(local[type[i]], radius[i]);
  }
  MPI_Allreduce(local.data(), maxrad, ntypes + 1, MPI_DOUBLE, MPI_MAX, world);

  // the history fix is looked up afresh at every init: the user may have deleted it
  history = nullptr;
  if (needs_history()) {
    Fix *fix = modify->get_fix_by_id(HISTORY_ID);
    if (!fix) {
      if (created_history)
        error->all(FLERR,
                   "Pair gran/ep: the contact history (fix {}) was deleted, so every remembered "
                   "contact is lost; issue 'pair_style none' and define gran/ep again to start "
                   "without history",
                   HISTORY_ID);
      fix = modify->add_fix(
          fmt::format("{} all {} {} {}", HISTORY_ID, HISTORY_ID, max_contacts, Record::NVALUES));
      created_history = 1;
    }
    history = dynamic_cast<FixGranEPHistory *>(fix);
    if (!history)
      error->all(FLERR,
                 "Pair gran/ep: fix ID {} is reserved for the contact history but is a fix {}",
                 HISTORY_ID, fix->style);
    if (history->capacity() != max_contacts)
      error->all(FLERR,
                 "Pair gran/ep: max_contacts is {} but the contact history in use holds {} "
                 "records per atom; max_contacts cannot change once contacts are remembered",
                 max_contacts, history->capacity());
    if (history->nvalues() != Record::NVALUES)
      error->all(FLERR,
                 "Pair gran/ep: the contact history (fix {}) holds {} values per record but "
                 "this build needs {}",
                 HISTORY_ID, history->nvalues(), Record::NVALUES);
  }
}

/* ----------------------------------------------------------------------
   true when some type pair (set or mixed) is plastic
------------------------------------------------------------------------- */

bool PairGranEP::needs_history() const
{
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (setflag[i][j] && model[i][j] != static_cast<int>(Model::HERTZ)) return true;
  return false;
}

/* ----------------------------------------------------------------------
   law and cutoff of one type pair; mixing when only I I and J J are set
------------------------------------------------------------------------- */

double PairGranEP::init_one(int i, int j)
{
  int m;
  double es, sy;
  if (setflag[i][j]) {
    m = model[i][j];
    es = GranWave::effective_modulus(e_mod[i][j], nu[i][j], e_mod[i][j], nu[i][j]);
    sy = sigma_y[i][j];
  } else {
    if (!setflag[i][i] || !setflag[j][j])
      error->all(FLERR,
                 "Pair gran/ep coefficients for types {} {} are missing: give pair_coeff {} {} "
                 "or both {} {} and {} {}",
                 i, j, i, j, i, i, j, j);
    if (model[i][i] != model[j][j])
      error->all(FLERR,
                 "Pair gran/ep cannot mix models {} (type {}) and {} (type {}); give pair_coeff "
                 "{} {} explicitly",
                 MODEL_NAMES[model[i][i]], i, MODEL_NAMES[model[j][j]], j, i, j);
    m = model[i][i];
    es = GranWave::effective_modulus(e_mod[i][i], nu[i][i], e_mod[j][j], nu[j][j]);
    sy = MIN(sigma_y[i][i], sigma_y[j][j]);
    // Hertz's E* mixes exactly; the plastic laws extrapolate a like pair's (docs, "Mixing")
    const bool differ = m != static_cast<int>(Model::HERTZ) &&
        (e_mod[i][i] != e_mod[j][j] || nu[i][i] != nu[j][j] || sigma_y[i][i] != sigma_y[j][j]);
    if (differ && !warned_mixing && comm->me == 0)
      error->warning(FLERR,
                     "Pair gran/ep mixes different materials for types {} {}: {} for spheres of "
                     "one material (sigma_y = the smaller value {})",
                     i, j,
                     m == static_cast<int>(Model::PAG) ? "the PAG law was fitted"
                                                       : "Thornton's model is derived",
                     sy);
    if (differ) warned_mixing = 1;
    model[j][i] = model[i][j] = m;
  }
  estar[i][j] = estar[j][i] = es;
  sigma_y[j][i] = sigma_y[i][j] = sy;
  laws[i][j] = laws[j][i] = ContactLaw(static_cast<Model>(m), es, sy, pag_form,
                                       thornton_pressure, loading_work);
  return maxrad[i] + maxrad[j];
}

/* ----------------------------------------------------------------------
   one pair for compute pair/local; never changes the history
------------------------------------------------------------------------- */

double PairGranEP::single(int i, int j, int itype, int jtype, double rsq, double /*factor_coul*/,
                          double /*factor_lj*/, double &fforce)
{
  const double *radius = atom->radius;
  const double radsum = radius[i] + radius[j];
  const double r = std::sqrt(rsq);
  const double alpha = radsum - r;
  const double rstar = radius[i] * radius[j] / radsum;
  const ContactLaw &law = laws[itype][jtype];

  double rec[Record::NSLOT] = {0.0};
  const double *stored = (history && !law.elastic()) ? history->find(i, atom->tag[j]) : nullptr;
  if (stored) std::memcpy(rec, stored, sizeof(rec));

  double force = 0.0, energy = 0.0;
  if (alpha > 0.0) {
    if (!stored && (law.elastic() || alpha <= law.alpha_y(rstar))) {
      force = law.loading_force(rstar, alpha);
      energy = 0.4 * force * alpha;
      rec[Record::ALPHA_MAX] = alpha;
    } else {
      Record::advance(law, rstar, alpha, rec, force, &energy);
    }
  }
  svector[P_ALPHA] = alpha;
  svector[P_ALPHA_MAX] = rec[Record::ALPHA_MAX];
  svector[P_FORCE] = force;
  const bool remembered = rec[Record::ALPHA_MAX] > 0.0 && !law.elastic();
  svector[P_DISSIPATED] = remembered ? Record::dissipation(rec) : 0.0;
  svector[P_ALPHA_R] = rec[Record::ALPHA_R];
  fforce = (r > 0.0) ? force / r : 0.0;
  return energy;
}

/* ----------------------------------------------------------------------
   restart: settings, then coefficients of every set type pair
------------------------------------------------------------------------- */

void PairGranEP::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        fwrite(&model[i][j], sizeof(int), 1, fp);
        fwrite(&e_mod[i][j], sizeof(double), 1, fp);
        fwrite(&nu[i][j], sizeof(double), 1, fp);
        fwrite(&sigma_y[i][j], sizeof(double), 1, fp);
      }
    }
}

/* ---------------------------------------------------------------------- */

void PairGranEP::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        if (me == 0) {
          utils::sfread(FLERR, &model[i][j], sizeof(int), 1, fp, nullptr, error);
          utils::sfread(FLERR, &e_mod[i][j], sizeof(double), 1, fp, nullptr, error);
          utils::sfread(FLERR, &nu[i][j], sizeof(double), 1, fp, nullptr, error);
          utils::sfread(FLERR, &sigma_y[i][j], sizeof(double), 1, fp, nullptr, error);
        }
        MPI_Bcast(&model[i][j], 1, MPI_INT, 0, world);
        MPI_Bcast(&e_mod[i][j], 1, MPI_DOUBLE, 0, world);
        MPI_Bcast(&nu[i][j], 1, MPI_DOUBLE, 0, world);
        MPI_Bcast(&sigma_y[i][j], 1, MPI_DOUBLE, 0, world);
      }
    }
}

/* ---------------------------------------------------------------------- */

void PairGranEP::write_restart_settings(FILE *fp)
{
  const int form = static_cast<int>(pag_form);
  const int tp = static_cast<int>(thornton_pressure);
  const int lw = static_cast<int>(loading_work);
  if (loading_work != GranWave::LoadingWork::GAUSS) {
    fwrite(&RESTART_LOADING_WORK, sizeof(int), 1, fp);
    fwrite(&lw, sizeof(int), 1, fp);
  }
  fwrite(&form, sizeof(int), 1, fp);
  fwrite(&tp, sizeof(int), 1, fp);
  fwrite(&max_contacts, sizeof(int), 1, fp);
  fwrite(&warn_overlap, sizeof(double), 1, fp);
  fwrite(&max_overlap, sizeof(double), 1, fp);
}

/* ---------------------------------------------------------------------- */

void PairGranEP::read_restart_settings(FILE *fp)
{
  int form = 0, tp = 0, lw = static_cast<int>(GranWave::LoadingWork::GAUSS);
  if (comm->me == 0) {
    utils::sfread(FLERR, &form, sizeof(int), 1, fp, nullptr, error);
    if (form == RESTART_LOADING_WORK) {
      utils::sfread(FLERR, &lw, sizeof(int), 1, fp, nullptr, error);
      utils::sfread(FLERR, &form, sizeof(int), 1, fp, nullptr, error);
    }
    utils::sfread(FLERR, &tp, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &max_contacts, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &warn_overlap, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &max_overlap, sizeof(double), 1, fp, nullptr, error);
  }
  MPI_Bcast(&form, 1, MPI_INT, 0, world);
  MPI_Bcast(&tp, 1, MPI_INT, 0, world);
  MPI_Bcast(&lw, 1, MPI_INT, 0, world);
  MPI_Bcast(&max_contacts, 1, MPI_INT, 0, world);
  MPI_Bcast(&warn_overlap, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&max_overlap, 1, MPI_DOUBLE, 0, world);
  pag_form = static_cast<GranWave::PagForm>(form);
  thornton_pressure = static_cast<GranWave::ThorntonPressure>(tp);
  if (lw < 0 || lw >= static_cast<int>(std::size(GranWave::LOADING_WORK_NAMES)))
    error->all(FLERR,
               "Pair gran/ep: the restart file's loading_work is rule {}, which this build "
               "does not know ({}); rerun from the input script",
               lw, GranWave::name_choices(GranWave::LOADING_WORK_NAMES));
  loading_work = static_cast<GranWave::LoadingWork>(lw);
}

/* ----------------------------------------------------------------------
   per-type-pair coefficients: E and nu as given, Estar and sigma_y in use;
   omega_max (dim 0): sqrt(k/m*) of this rank's stiffest touching contact in
   the last compute() (0 when none touches), read by fix dt/gran_ep
------------------------------------------------------------------------- */

void *PairGranEP::extract(const char *str, int &dim)
{
  if (strcmp(str, "omega_max") == 0) {
    dim = 0;
    return (void *) &omega_max;
  }
  dim = 2;
  if (strcmp(str, "E") == 0) return (void *) e_mod;
  if (strcmp(str, "nu") == 0) return (void *) nu;
  if (strcmp(str, "sigma_y") == 0) return (void *) sigma_y;
  if (strcmp(str, "Estar") == 0) return (void *) estar;
  return nullptr;
}

/* ---------------------------------------------------------------------- */

double PairGranEP::memory_usage()
{
  const double n = atom->ntypes + 1;
  return n * n * (5.0 * sizeof(double) + 2.0 * sizeof(int) + sizeof(ContactLaw)) +
      static_cast<double>(touching.capacity() * sizeof(Touching));
}

/* ----------------------------------------------------------------------
   law of type itype's beads on a flat wall of E, nu, sigma_y (fix wall/gran_ep;
   a rigid wall has e_wall infinite and sigma_y_wall infinite): E* from the bead's
   pair_coeff I I and the wall, the smaller sigma_y, this pair style's options;
   false when pair_coeff I I was not given
------------------------------------------------------------------------- */

bool PairGranEP::wall_law(int itype, double e_wall, double nu_wall, double sigma_y_wall,
                          ContactLaw &law) const
{
  if (!allocated || itype < 1 || itype > atom->ntypes || !setflag[itype][itype]) return false;
  const double es =
      GranWave::effective_modulus(e_mod[itype][itype], nu[itype][itype], e_wall, nu_wall);
  const double sy = MIN(sigma_y[itype][itype], sigma_y_wall);
  law = ContactLaw(static_cast<Model>(model[itype][itype]), es, sy, pag_form, thornton_pressure,
                   loading_work);
  return true;
}
