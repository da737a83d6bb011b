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
  void post_integrate() override;
  void end_of_step() override;
  void reset_dt() override;
  double compute_scalar() override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double amplitude, duration;    // P (force) and T (time)
  int dim;                       // 0, 1, 2 for x, y, z
  double force_now;              // force applied on this step
  // the work of each half kick, f dt/2 times the mean of the velocities before and after it
  // (summed over the owned group atoms): the kinetic energy the kick gives, exactly
  double v_before;               // sum of v over owned group atoms before the step's first kick
  double v_mid;                  // the same between the step's two half kicks
  double dt_step;                // the step's dt (a later fix may change it at end_of_step)
  double work_here;              // work done on owned atoms so far

  // the Verlet window of the force of step force_step (for a dt changed between steps, as
  // fix dt/gran_ep does): it starts at window_lo, its first half kick took dt_window / 2 and
  // delivered the impulse `delivered`; the second half kick takes the next step's dt / 2
  bigint force_step;
  double window_lo, delivered, dt_window;

  double local_velocity() const;
  double pulse_mean(double a, double b) const;
  double rest_of_window(double t) const;
};

}    // namespace LAMMPS_NS

#endif
