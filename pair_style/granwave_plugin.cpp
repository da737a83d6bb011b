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

template <class FixStyle> static void *create_fix(void *lmp, int argc, char **argv)
{
  return static_cast<Fix *>(new FixStyle(static_cast<LAMMPS *>(lmp), argc, argv));
}

// the fix styles: name, the one-line info LAMMPS prints, creator
struct granwave_fix {
  const char *name;
  const char *info;
  granwave_creator2 creator;
};

static const granwave_fix FIXES[] = {
    {"GRAN_EP_HISTORY", "per-atom contact history of pair gran/ep (created by the pair style)",
     &create_fix<FixGranEPHistory>},
    {"halfsine", "half-sine force pulse on a group, with the work it does",
     &create_fix<FixHalfSine>},
    {"dt/gran_ep", "adaptive time step from the stiffest gran/ep contact and the pulse",
     &create_fix<FixDtGranEP>},
    {"wall/gran_ep", "flat wall touching beads through the gran/ep law, with history",
     &create_fix<FixWallGranEP>},
    {"samples/gran_ep", "per-contact samples of gran/ep to a binary spool, without a dump",
     &create_fix<FixSamplesGranEP>},
};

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
  for (const granwave_fix &fix : FIXES) {
    rec.name = fix.name;
    rec.info = fix.info;
    rec.creator.v2 = fix.creator;
    add(&rec, lmp);
  }
}
