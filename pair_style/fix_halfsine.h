/* -*- c++ -*- ----------------------------------------------------------
   granwave: fix halfsine, the pulse P sin(pi t/T) for 0 <= t <= T on each
   atom of a group, with the work it does integrated in time (f_ID).
   Cheaper than fix addforce with an equal-style variable, which also makes
   LAMMPS tally energies on every step. See docs/fix_halfsine.md.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_HALFSINE_H
#define GRANWAVE_FIX_HALFSINE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixHalfSine : public Fix {
 public:
  FixHalfSine(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void end_of_step() override;
  double compute_scalar() override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double amplitude, duration;    // P (force) and T (time)
  int dim;                       // 0, 1, 2 for x, y, z
  double force_now;              // force applied on this step
  double power_before;           // sum of f.v over owned group atoms, previous step
  double work_here;              // work done on owned atoms so far (trapezoidal rule)

  double local_power() const;
  double pulse_mean(double a, double b) const;
};

}    // namespace LAMMPS_NS

#endif
