/* ----------------------------------------------------------------------
   granwave: per-atom memory of contacts for pair gran/ep
------------------------------------------------------------------------- */

#include "fix_gran_ep_history.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

#include <cstring>

using namespace LAMMPS_NS;

// marks the per-atom restart block layout written by this file; the first layout (before
// the marker) had the record count in its place, which is never negative
static constexpr double RESTART_LAYOUT = -2.0;

/* ----------------------------------------------------------------------
   args: ID group GRAN_EP_HISTORY max_contacts nvalues
------------------------------------------------------------------------- */

FixGranEPHistory::FixGranEPHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), max_contacts(0), nvalue(0), stride(0), npartner(nullptr),
    entries(nullptr), accum(nullptr)
{
  // pair gran/ep creates this fix; the messages name it, since that is what a user sees
  if (narg != 5)
    error->all(FLERR,
               "Pair gran/ep: fix {} expects 2 arguments (max_contacts, values per record), "
               "got {}",
               style, narg - 3);
  max_contacts = utils::inumeric(FLERR, arg[3], false, lmp);
  if (max_contacts < 1)
    error->all(FLERR, "Pair gran/ep: fix {} max_contacts must be >= 1, got {}", style,
               max_contacts);
  nvalue = utils::inumeric(FLERR, arg[4], false, lmp);
  if (nvalue < 1)
    error->all(FLERR, "Pair gran/ep: fix {} values per record must be >= 1, got {}", style,
               nvalue);
  stride = PAYLOAD + nvalue;

  restart_peratom = 1;
  create_attribute = 1;
  stores_ids = 1;
  maxexchange = X_HEADER + max_contacts * stride;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

/* ---------------------------------------------------------------------- */

FixGranEPHistory::~FixGranEPHistory()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner);
  memory->destroy(entries);
  memory->destroy(accum);
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::setmask()
{
  return 0;
}

/* ----------------------------------------------------------------------
   new zeroed payload of atom i for partner ID, appended after the others;
   the owner makes room first (a full table here is a bug of the owner)
------------------------------------------------------------------------- */

double *FixGranEPHistory::insert(int i, tagint partner)
{
  if (npartner[i] == max_contacts)
    error->one(FLERR, "Fix {}: atom {} has no free entry (all {} in use)", style, atom->tag[i],
               max_contacts);
  double *entry = entries[i] + stride * npartner[i]++;
  for (int s = 0; s < stride; s++) entry[s] = 0.0;
  entry[PARTNER] = static_cast<double>(partner);
  return entry + PAYLOAD;
}

/* ----------------------------------------------------------------------
   drop entry k of atom i; the entries after it move up, keeping their order
------------------------------------------------------------------------- */

void FixGranEPHistory::remove(int i, int k)
{
  double *entry = entries[i] + stride * k;
  const int after = npartner[i] - k - 1;
  if (after > 0) std::memmove(entry, entry + stride, sizeof(double) * stride * after);
  npartner[i]--;
}

/* ---------------------------------------------------------------------- */

tagint FixGranEPHistory::partner(int i, int k) const
{
  return static_cast<tagint>(entries[i][k * stride + PARTNER]);
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "gran/ep/history:npartner");
  memory->grow(entries, nmax, max_contacts * stride, "gran/ep/history:entries");
  memory->grow(accum, nmax, "gran/ep/history:accum");
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::copy_arrays(int i, int j, int /*delflag*/)
{
  npartner[j] = npartner[i];
  accum[j] = accum[i];
  std::memcpy(entries[j], entries[i], sizeof(double) * stride * npartner[i]);
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::set_arrays(int i)
{
  npartner[i] = 0;
  accum[i] = 0.0;
}

/* ----------------------------------------------------------------------
   migration: count, accumulated value, then the entries
------------------------------------------------------------------------- */

int FixGranEPHistory::pack_exchange(int i, double *buf)
{
  const int n = stride * npartner[i];
  buf[X_COUNT] = npartner[i];
  buf[X_FORGOTTEN] = accum[i];
  std::memcpy(buf + X_HEADER, entries[i], sizeof(double) * n);
  return X_HEADER + n;
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::unpack_exchange(int nlocal, double *buf)
{
  npartner[nlocal] = static_cast<int>(buf[X_COUNT]);
  accum[nlocal] = buf[X_FORGOTTEN];
  const int n = stride * npartner[nlocal];
  std::memcpy(entries[nlocal], buf + X_HEADER, sizeof(double) * n);
  return X_HEADER + n;
}

/* ----------------------------------------------------------------------
   restart: length of this block, layout marker, nvalues, count,
   accumulated value, then the entries
------------------------------------------------------------------------- */

int FixGranEPHistory::pack_restart(int i, double *buf)
{
  const int n = stride * npartner[i];
  buf[R_LENGTH] = R_HEADER + n;
  buf[R_LAYOUT] = RESTART_LAYOUT;
  buf[R_NVALUES] = nvalue;
  buf[R_COUNT] = npartner[i];
  buf[R_FORGOTTEN] = accum[i];
  std::memcpy(buf + R_HEADER, entries[i], sizeof(double) * n);
  return R_HEADER + n;
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::unpack_restart(int nlocal, int nth)
{
  double *block = atom->extra[nlocal];
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(block[m]);
  block += m;
  if (block[R_LAYOUT] != RESTART_LAYOUT)
    error->one(FLERR,
               "Pair gran/ep: the restart file's contact history (fix {}) has another layout "
               "than this build reads (written by an older granwave?); rerun from the input "
               "script",
               style);
  const int nv = static_cast<int>(block[R_NVALUES]);
  if (nv != nvalue)
    error->one(FLERR,
               "Pair gran/ep: the restart file's contact records hold {} values each but this "
               "build uses {}; rerun from the input script",
               nv, nvalue);
  const int count = static_cast<int>(block[R_COUNT]);
  if (count > max_contacts)
    error->one(FLERR,
               "Pair gran/ep: restart file holds {} contacts for atom {} but max_contacts is {}",
               count, atom->tag[nlocal], max_contacts);
  npartner[nlocal] = count;
  accum[nlocal] = block[R_FORGOTTEN];
  std::memcpy(entries[nlocal], block + R_HEADER, sizeof(double) * stride * count);
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::size_restart(int i)
{
  return R_HEADER + stride * npartner[i];
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::maxsize_restart()
{
  return R_HEADER + stride * max_contacts;
}

/* ---------------------------------------------------------------------- */

double FixGranEPHistory::memory_usage()
{
  return static_cast<double>(atom->nmax) *
      (sizeof(int) + sizeof(double) * (1 + stride * max_contacts));
}
