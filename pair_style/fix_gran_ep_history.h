/* -*- c++ -*- ----------------------------------------------------------
   granwave: per-atom memory of elasto-plastic contacts for pair gran/ep.

   Each owned atom keeps up to max_contacts records, one per partner atom
   ID. A record is stored on both atoms of a contact (newton pair off), so
   it migrates, sorts and restarts with its atom and never needs ghosts.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_GRAN_EP_HISTORY_H
#define GRANWAVE_FIX_GRAN_EP_HISTORY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixGranEPHistory : public Fix {
 public:
  // named slots of one contact record
  enum Slot { PARTNER = 0, ALPHA_MAX, F_MAX, ALPHA_R, EXPONENT, WORK, NSLOT };

  FixGranEPHistory(class LAMMPS *, int, char **);
  ~FixGranEPHistory() override;
  int setmask() override;

  double *find(int i, tagint partner) const;
  double *insert(int i, tagint partner);
  int count(int i) const { return npartner[i]; }
  double *record(int i, int k) const { return records[i] + k * NSLOT; }
  int capacity() const { return max_contacts; }

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

 private:
  int max_contacts;    // records per atom
  int *npartner;       // records in use per atom
  double **records;    // [atom][max_contacts * NSLOT]
};

}    // namespace LAMMPS_NS

#endif
