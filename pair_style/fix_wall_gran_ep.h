/* -*- c++ -*- ----------------------------------------------------------
   granwave: fix wall/gran_ep, a flat wall perpendicular to x, y or z that
   touches the beads of a group through the gran/ep law of their type (R* =
   R of the bead, E* from the bead and the wall), with a per-atom contact
   record that migrates and restarts with its atom; it reports the wall
   force, the impulse, the dissipated and the stored energy. See
   docs/fix_wall_gran_ep.md.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_WALL_GRAN_EP_H
#define GRANWAVE_FIX_WALL_GRAN_EP_H

#include "contact_law.h"
#include "contact_record.h"
#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixWallGranEP : public Fix {
 public:
  FixWallGranEP(class LAMMPS *, int, char **);
  ~FixWallGranEP() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void setup_post_neighbor() override;
  void post_neighbor() override;
  void post_force(int) override;
  double compute_vector(int) override;
  void *extract(const char *, int &) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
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
  // per-atom state: the contact record (contact_record.h's slots), then the impulse
  // received from the wall so far
  enum Slot : int { IMPULSE = GranWave::Record::NSLOT, NSTATE };
  // global outputs, compute_vector(0..4)
  enum Output : int { O_FORCE = 0, O_IMPULSE, O_DISSIPATED, O_ELASTIC, O_TOUCHING, NOUTPUT };

  int dim;                 // 0, 1, 2 for x, y, z
  int side;                // +1 for a hi wall (atoms below COORD), -1 for lo
  double coord;            // position of the wall plane
  int rigid;               // 1: zero compliance
  double e_wall, nu_wall, sigma_y_wall;    // the wall's material (rigid: E, sigma_y infinite)

  std::vector<GranWave::ContactLaw> laws;    // by atom type, built in init()
  std::vector<int> has_law;                  // 1 where pair_coeff I I was given

  // group atoms that can touch the wall before the next neighbour list build (those within
  // a skin of it, or pushed at the last force computation), by local index
  std::vector<int> near;
  int near_valid;          // 0 until the list is built for the current atom order

  double **state;          // [atom][NSTATE]
  double *f_last;          // wall force on the atom at the last force computation
  double *peak;            // largest overlap per atom (the per-atom output)

  double force_here, elastic_here;    // this rank's sums at the last force computation
  int touching_here;
  double omega_max;                    // sqrt(k/m) of this rank's stiffest wall contact
  double totals[NOUTPUT];              // summed over ranks, at the force computation reduced_at
  bigint forces_done, reduced_at;      // force computations so far; the one in totals (-1: none)

  // this rank's sums over the contacts of one force computation
  struct Sums {
    double force = 0.0, energy = 0.0, omega2_max = 0.0;
    int touching = 0;
    int beyond = -1;    // first atom whose centre is beyond the wall
  };

  void contact(int i, double alpha, bool store, Sums &sums);
  void parse_wall(int narg, char **arg);
  double parse_number(const char *what, const char *value);
};

}    // namespace LAMMPS_NS

#endif
