/* -*- c++ -*- ----------------------------------------------------------
   granwave: per-atom memory of contacts for pair gran/ep.

   Each owned atom keeps up to max_contacts entries, one per partner atom
   ID, each with an opaque payload of nvalues doubles that the pair style
   reads and writes (pair_style/contact_record.h); plus one per-atom value
   the owner accumulates into (pair gran/ep: dissipation of the records it
   evicted). A contact is stored on both atoms (newton pair off), so the
   entries migrate, sort and restart with their atom and never need ghosts.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_GRAN_EP_HISTORY_H
#define GRANWAVE_FIX_GRAN_EP_HISTORY_H

#include "fix.h"

namespace LAMMPS_NS {

class FixGranEPHistory : public Fix {
 public:
  FixGranEPHistory(class LAMMPS *, int, char **);
  ~FixGranEPHistory() override;
  int setmask() override;

  // payload of atom i for partner ID, or nullptr when there is none (inline: the pair
  // style's compute() asks for every touching pair)
  double *find(int i, tagint partner) const
  {
    const double key = static_cast<double>(partner);
    double *entry = entries[i];
    for (int k = npartner[i]; k > 0; --k, entry += stride)
      if (entry[PARTNER] == key) return entry + PAYLOAD;
    return nullptr;
  }
  double *insert(int i, tagint partner);
  void remove(int i, int k);
  int count(int i) const { return npartner[i]; }
  bool full(int i) const { return npartner[i] == max_contacts; }
  tagint partner(int i, int k) const;
  double *values(int i, int k) const { return entries[i] + k * stride + PAYLOAD; }
  double &forgotten(int i) { return accum[i]; }
  double forgotten(int i) const { return accum[i]; }
  int capacity() const { return max_contacts; }
  int nvalues() const { return nvalue; }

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
  // one entry: the partner's atom ID (as a double, exact below 2^53), then the payload
  enum Entry { PARTNER = 0, PAYLOAD = 1 };
  // per-atom restart block: its length, the layout marker, nvalues, count, the
  // accumulated value, then the entries
  enum RestartField { R_LENGTH = 0, R_LAYOUT, R_NVALUES, R_COUNT, R_FORGOTTEN, R_HEADER };
  // exchange buffer: count, accumulated value, then the entries
  enum ExchangeField { X_COUNT = 0, X_FORGOTTEN, X_HEADER };

  int max_contacts;    // entries per atom
  int nvalue;          // payload doubles per entry
  int stride;          // doubles per entry, PAYLOAD + nvalue
  int *npartner;       // entries in use per atom
  double **entries;    // [atom][max_contacts * stride]
  double *accum;       // per-atom accumulator, forgotten()
};

}    // namespace LAMMPS_NS

#endif
