/* -*- c++ -*- ----------------------------------------------------------
   granwave: fix dt/gran_ep, an adaptive time step. Every N steps it sets dt
   to a fraction of the contact time scale of the stiffest touching gran/ep
   contact, bounded by the pulse, a growth factor and dtmin/dtmax, in the
   manner of LAMMPS' fix dt/reset; optionally it ends runs at a given time. See docs/fix_dt_gran_ep.md.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_DT_GRAN_EP_H
#define GRANWAVE_FIX_DT_GRAN_EP_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixDtGranEP : public Fix {
 public:
  FixDtGranEP(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double fraction;                       // dt = fraction * t_c of the stiffest contact
  double pulse_t, pulse_fraction;        // dt <= pulse_fraction * pulse_t while t < pulse_t
  double dtmin, dtmax;                   // bounds (0: none)
  double grow;                           // largest factor dt may grow by per reset
  int every;                             // steps between resets (N)
  double t_stop;                         // stop a run once time >= t_stop (0: never)
  const double *omega_max;               // sqrt(k/m*) of the stiffest contact, from gran/ep
  std::vector<const double *> wall_omega;    // the same of each fix wall/gran_ep's contacts
  double tc_last;                        // t_c of the stiffest contact at the last reset (0: none)
  bigint resets;                         // how many times dt changed
  bigint checked_step;                   // step of the last reset check (-1: none yet)

  void adapt();
  double parse_positive(const char *keyword, const char *value);
};

}    // namespace LAMMPS_NS

#endif
