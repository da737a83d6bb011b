/* ----------------------------------------------------------------------
   granwave: per-atom memory of elasto-plastic contacts for pair gran/ep
------------------------------------------------------------------------- */

#include "fix_gran_ep_history.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

#include <cstring>

using namespace LAMMPS_NS;

/* ----------------------------------------------------------------------
   args: ID group GRAN_EP_HISTORY max_contacts
------------------------------------------------------------------------- */

FixGranEPHistory::FixGranEPHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), max_contacts(0), npartner(nullptr), records(nullptr)
{
  if (narg != 4)
    error->all(FLERR, "Fix {} expects 1 argument (contacts per atom), got {}", style, narg - 3);
  max_contacts = utils::inumeric(FLERR, arg[3], false, lmp);
  if (max_contacts < 1)
    error->all(FLERR, "Fix {}: contacts per atom must be >= 1, got {}", style, max_contacts);

  restart_peratom = 1;
  create_attribute = 1;
  stores_ids = 1;
  maxexchange = 1 + max_contacts * NSLOT;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) npartner[i] = 0;
}

/* ---------------------------------------------------------------------- */

FixGranEPHistory::~FixGranEPHistory()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner);
  memory->destroy(records);
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::setmask()
{
  return 0;
}

/* ----------------------------------------------------------------------
   record of atom i for partner ID, or nullptr when there is none
------------------------------------------------------------------------- */

double *FixGranEPHistory::find(int i, tagint partner) const
{
  const double key = static_cast<double>(partner);
  double *rec = records[i];
  for (int k = npartner[i]; k > 0; --k, rec += NSLOT)
    if (rec[PARTNER] == key) return rec;
  return nullptr;
}

/* ----------------------------------------------------------------------
   new zeroed record of atom i for partner ID; a full table is an error
   (records exist only for contacts that yielded: none may be dropped)
------------------------------------------------------------------------- */

double *FixGranEPHistory::insert(int i, tagint partner)
{
  if (npartner[i] == max_contacts)
    error->one(FLERR,
               "Pair gran/ep: atom {} would remember more than {} contacts; raise the "
               "pair_style gran/ep keyword max_contacts",
               atom->tag[i], max_contacts);
  double *rec = records[i] + NSLOT * npartner[i]++;
  for (int s = 0; s < NSLOT; s++) rec[s] = 0.0;
  rec[PARTNER] = static_cast<double>(partner);
  return rec;
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "gran/ep/history:npartner");
  memory->grow(records, nmax, max_contacts * NSLOT, "gran/ep/history:records");
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::copy_arrays(int i, int j, int /*delflag*/)
{
  npartner[j] = npartner[i];
  std::memcpy(records[j], records[i], sizeof(double) * NSLOT * npartner[i]);
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::set_arrays(int i)
{
  npartner[i] = 0;
}

/* ----------------------------------------------------------------------
   migration: count, then the records
------------------------------------------------------------------------- */

int FixGranEPHistory::pack_exchange(int i, double *buf)
{
  const int n = NSLOT * npartner[i];
  buf[0] = npartner[i];
  std::memcpy(buf + 1, records[i], sizeof(double) * n);
  return 1 + n;
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::unpack_exchange(int nlocal, double *buf)
{
  npartner[nlocal] = static_cast<int>(buf[0]);
  const int n = NSLOT * npartner[nlocal];
  std::memcpy(records[nlocal], buf + 1, sizeof(double) * n);
  return 1 + n;
}

/* ----------------------------------------------------------------------
   restart: length of this block, count, then the records
------------------------------------------------------------------------- */

int FixGranEPHistory::pack_restart(int i, double *buf)
{
  const int n = NSLOT * npartner[i];
  buf[0] = 2 + n;
  buf[1] = npartner[i];
  std::memcpy(buf + 2, records[i], sizeof(double) * n);
  return 2 + n;
}

/* ---------------------------------------------------------------------- */

void FixGranEPHistory::unpack_restart(int nlocal, int nth)
{
  double *block = atom->extra[nlocal];
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(block[m]);
  const int count = static_cast<int>(block[m + 1]);
  if (count > max_contacts)
    error->one(FLERR,
               "Pair gran/ep: restart file holds {} contacts for atom {} but max_contacts is {}",
               count, atom->tag[nlocal], max_contacts);
  npartner[nlocal] = count;
  std::memcpy(records[nlocal], block + m + 2, sizeof(double) * NSLOT * count);
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::size_restart(int i)
{
  return 2 + NSLOT * npartner[i];
}

/* ---------------------------------------------------------------------- */

int FixGranEPHistory::maxsize_restart()
{
  return 2 + NSLOT * max_contacts;
}

/* ---------------------------------------------------------------------- */

double FixGranEPHistory::memory_usage()
{
  return static_cast<double>(atom->nmax) * (sizeof(int) + sizeof(double) * NSLOT * max_contacts);
}
