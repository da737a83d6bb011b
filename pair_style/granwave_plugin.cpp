/* ----------------------------------------------------------------------
   granwave: registers pair gran/ep, its history fix, fix halfsine, fix dt/gran_ep,
   fix wall/gran_ep and fix samples/gran_ep
------------------------------------------------------------------------- */

#include "fix_dt_gran_ep.h"
#include "fix_gran_ep_history.h"
#include "fix_halfsine.h"
#include "fix_samples_gran_ep.h"
#include "fix_wall_gran_ep.h"
#include "pair_gran_ep.h"

#include "lammps.h"

using namespace LAMMPS_NS;

// The plugin interface as documented by LAMMPS (the wheel ships no
// lammpsplugin.h): one record per style, handed to the registration callback.
extern "C" {
typedef void *(*granwave_creator1)(void *);
typedef void *(*granwave_creator2)(void *, int, char **);
struct granwave_plugin_record {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    granwave_creator1 v1;
    granwave_creator2 v2;
  } creator;
  void *handle;
};
typedef void (*granwave_register)(granwave_plugin_record *, void *);

void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

/* ---------------------------------------------------------------------- */

static void *create_pair(void *lmp)
{
  return static_cast<Pair *>(new PairGranEP(static_cast<LAMMPS *>(lmp)));
}

static void *create_halfsine(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixHalfSine(static_cast<LAMMPS *>(lmp), argc, argv));
}

static void *create_dt(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixDtGranEP(static_cast<LAMMPS *>(lmp), argc, argv));
}

static void *create_wall(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixWallGranEP(static_cast<LAMMPS *>(lmp), argc, argv));
}

static void *create_samples(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixSamplesGranEP(static_cast<LAMMPS *>(lmp), argc, argv));
}

static void *create_history(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixGranEPHistory(static_cast<LAMMPS *>(lmp), argc, argv));
}

/* ---------------------------------------------------------------------- */

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto add = reinterpret_cast<granwave_register>(regfunc);
  granwave_plugin_record rec;

  rec.version = GRANWAVE_LAMMPS_VERSION;    // set by CMake from the installed wheel
  rec.style = "pair";
  rec.name = "gran/ep";
  rec.info = "granwave elasto-plastic normal contact (PAG 2013, Thornton 1997, Hertz)";
  rec.author = "granwave developers";
  rec.creator.v1 = &create_pair;
  rec.handle = handle;
  add(&rec, lmp);

  rec.style = "fix";
  rec.name = "GRAN_EP_HISTORY";
  rec.info = "per-atom contact history of pair gran/ep (created by the pair style)";
  rec.creator.v2 = &create_history;
  add(&rec, lmp);

  rec.name = "halfsine";
  rec.info = "half-sine force pulse on a group, with the work it does";
  rec.creator.v2 = &create_halfsine;
  add(&rec, lmp);

  rec.name = "dt/gran_ep";
  rec.info = "adaptive time step from the stiffest gran/ep contact and the pulse";
  rec.creator.v2 = &create_dt;
  add(&rec, lmp);

  rec.name = "wall/gran_ep";
  rec.info = "flat wall touching beads through the gran/ep law, with history";
  rec.creator.v2 = &create_wall;
  add(&rec, lmp);

  rec.name = "samples/gran_ep";
  rec.info = "per-contact samples of gran/ep to a binary spool, without a dump";
  rec.creator.v2 = &create_samples;
  add(&rec, lmp);
}
