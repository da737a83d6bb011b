/* -*- c++ -*- ----------------------------------------------------------
   granwave: the memory of one elasto-plastic contact, and how it advances.

   LAMMPS-free, like contact_law.h: a record is NSLOT doubles with named
   slots; the pair style's compute() and single() advance and read records
   through these functions only, and the history fix stores them as opaque
   payloads. Changing the slots here changes what the fix is asked to hold
   (Record::NVALUES) and nothing else.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_CONTACT_RECORD_H
#define GRANWAVE_CONTACT_RECORD_H

#include "contact_law.h"

namespace GranWave {
namespace Record {

  // named slots of one record: the unloading branch fixed by alpha_max, and
  // the work done on the contact along the loading curve up to alpha_max
  enum Slot : int { ALPHA_MAX = 0, F_MAX, ALPHA_R, EXPONENT, WORK, NSLOT };

  // doubles per record: what the pair style asks its history fix to store
  constexpr int NVALUES = NSLOT;

  /* --------------------------------------------------------------------
     a record of a contact that has not loaded yet (alpha_max 0)
  ----------------------------------------------------------------------- */

  inline void clear(double *rec)
  {
    for (int s = 0; s < NSLOT; s++) rec[s] = 0.0;
  }

  /* --------------------------------------------------------------------
     unloading branch stored in a record
  ----------------------------------------------------------------------- */

  inline Branch branch(const double *rec)
  {
    Branch b;
    b.alpha_max = rec[ALPHA_MAX];
    b.f_max = rec[F_MAX];
    b.alpha_r = rec[ALPHA_R];
    b.n = rec[EXPONENT];
    return b;
  }

  /* --------------------------------------------------------------------
     energy dissipated in a record's contact: loading work minus what the
     unloading branch gives back; zero if the contact never yielded
  ----------------------------------------------------------------------- */

  inline double dissipation(const double *rec)
  {
    if (rec[ALPHA_R] <= 0.0) return 0.0;    // never yielded: Hertz, reversible
    return rec[WORK] - ContactLaw::branch_capacity(branch(rec));
  }

  /* --------------------------------------------------------------------
     advance a record to overlap alpha > 0; returns true when the record
     changed (loading: on the loading curve alpha_max follows alpha).
     force is the contact force; energy, if given, the elastic energy.
  ----------------------------------------------------------------------- */

  // always inlined: called out of line, from PairGranEP::compute, the dense plastic
  // benchmark took 7 % more instructions (docs/performance.md)
  [[gnu::always_inline]] inline bool advance(const ContactLaw &law, double rstar, double alpha,
                                             double *rec, double &force,
                                             double *energy = nullptr)
  {
    Branch b;
    bool changed = false;
    if (alpha > rec[ALPHA_MAX]) {
      if (law.trapezoid()) {    // needs the new force first
        b = law.branch(rstar, alpha);
        rec[WORK] += law.trapezoid_work(rstar, rec[ALPHA_MAX], rec[F_MAX], alpha, b.f_max);
      } else {    // the loading curve's integral to alpha, a function of alpha alone
        b = law.branch(rstar, alpha, &rec[WORK]);
      }
      rec[ALPHA_MAX] = b.alpha_max;
      rec[F_MAX] = b.f_max;
      rec[ALPHA_R] = b.alpha_r;
      rec[EXPONENT] = b.n;
      force = b.f_max;
      changed = true;
    } else {
      b = branch(rec);
      force = ContactLaw::branch_force(b, alpha);
    }
    if (energy) *energy = ContactLaw::branch_energy(b, alpha, force);
    return changed;
  }

}    // namespace Record
}    // namespace GranWave

#endif
