/* ----------------------------------------------------------------------
   granwave: fix samples/gran_ep (see docs/fix_samples_gran_ep.md)
------------------------------------------------------------------------- */

#include "fix_samples_gran_ep.h"

#include "pair_gran_ep.h"
#include "simulation_time.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "neigh_list.h"
#include "update.h"

#include <cerrno>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
// a record is rows of doubles, each ID i, ID j and the pair's single() values; its first row is
// the header: step, time, rows that follow, then HEADER_MARK (no pair's alpha_max is negative,
// so a reader finds the headers without walking the records)
constexpr int ID_COLUMNS = 2;
constexpr double HEADER_MARK = -1.0;
constexpr const char *SYNTAX = "ID group samples/gran_ep N FILE [append yes|no]";
}    // namespace

/* ----------------------------------------------------------------------
   args: ID group samples/gran_ep N FILE [append yes|no]; a % in FILE is
   replaced by the rank
------------------------------------------------------------------------- */

FixSamplesGranEP::FixSamplesGranEP(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fp(nullptr), pair(nullptr)
{
  if (narg != 5 && narg != 7)
    error->all(FLERR, "Fix samples/gran_ep expects: {}, got {} values", SYNTAX, narg - 3);
  nevery = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nevery <= 0)
    error->all(FLERR, "Fix samples/gran_ep N (steps between samples) must be > 0, got {}",
               arg[3]);
  path = arg[4];
  const auto mark = path.find('%');
  if (mark != std::string::npos)
    path.replace(mark, 1, std::to_string(comm->me));
  else if (comm->nprocs > 1)
    error->all(FLERR,
               "Fix samples/gran_ep FILE {} must hold a % (replaced by the rank) when running "
               "on {} ranks",
               arg[4], comm->nprocs);
  bool append = false;
  if (narg == 7) {
    if (strcmp(arg[5], "append") != 0)
      error->all(FLERR, "Unknown fix samples/gran_ep keyword {}: expected append", arg[5]);
    append = utils::logical(FLERR, arg[6], false, lmp) == 1;
  }
  fp = fopen(path.c_str(), append ? "ab" : "wb");
  if (!fp)
    error->one(FLERR, "Fix samples/gran_ep cannot open {}: {}", path, strerror(errno));
}

/* ---------------------------------------------------------------------- */

FixSamplesGranEP::~FixSamplesGranEP()
{
  if (fp) fclose(fp);
}

/* ---------------------------------------------------------------------- */

int FixSamplesGranEP::setmask()
{
  return FixConst::POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixSamplesGranEP::init()
{
  if (!atom->radius_flag)
    error->all(FLERR, "Fix samples/gran_ep requires atom attribute radius (use atom_style sphere)");
  pair = dynamic_cast<PairGranEP *>(force->pair_match("gran/ep", 1));
  if (!pair)
    error->all(FLERR, "Fix samples/gran_ep requires pair_style gran/ep, got pair style {}",
               force->pair_style ? force->pair_style : "none");
}

/* ----------------------------------------------------------------------
   a sample at the run's first step too, when it is a multiple of N
------------------------------------------------------------------------- */

void FixSamplesGranEP::setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixSamplesGranEP::post_force(int /*vflag*/)
{
  if (update->ntimestep % nevery == 0) sample();
}

/* ----------------------------------------------------------------------
   the spool is complete on disk after every run (a checkpoint follows one)
------------------------------------------------------------------------- */

void FixSamplesGranEP::post_run()
{
  if (fflush(fp) != 0)
    error->one(FLERR, "Fix samples/gran_ep cannot write {}: {}", path, strerror(errno));
}

/* ----------------------------------------------------------------------
   the pairs of the pair's neighbour list whose spheres overlap, both in the
   group, in list order, with the values of PairGranEP::single()
------------------------------------------------------------------------- */

void FixSamplesGranEP::sample()
{
  const NeighList *list = pair->list;
  double **x = atom->x;
  const double *radius = atom->radius;
  const tagint *tag = atom->tag;
  const int *type = atom->type;
  const int *mask = atom->mask;
  const int width = pair->single_extra;

  const int row = ID_COLUMNS + width;
  values.assign(row, HEADER_MARK);     // the header, filled in below
  double unused = 0.0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!(mask[j] & groupbit)) continue;
      const double delx = x[i][0] - x[j][0];
      const double dely = x[i][1] - x[j][1];
      const double delz = x[i][2] - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum) continue;
      pair->single(i, j, type[i], type[j], rsq, 1.0, 1.0, unused);
      values.push_back(static_cast<double>(tag[i]));
      values.push_back(static_cast<double>(tag[j]));
      values.insert(values.end(), pair->svector, pair->svector + width);
    }
  }
  values[0] = static_cast<double>(update->ntimestep);
  values[1] = GranWave::simulation_time(update);
  values[2] = static_cast<double>(values.size() / row - 1);
  if (fwrite(values.data(), sizeof(double), values.size(), fp) != values.size())
    error->one(FLERR, "Fix samples/gran_ep cannot write {}: {}", path, strerror(errno));
}
