/* -*- c++ -*- ----------------------------------------------------------
   granwave: pair style gran/ep, normal contact of elastic-perfectly-plastic
   spheres (Pal-Awasthi-Geubelle 2013, Thornton 1997, Hertz) with per-contact
   memory of the largest overlap. See docs/pair_gran_ep.md.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_PAIR_GRAN_EP_H
#define GRANWAVE_PAIR_GRAN_EP_H

#include "contact_law.h"
#include "pair.h"

#include <vector>

namespace LAMMPS_NS {

class FixGranEPHistory;

class PairGranEP : public Pair {
 public:
  PairGranEP(class LAMMPS *);
  ~PairGranEP() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

  // law of type itype's beads against a flat wall (fix wall/gran_ep); false without pair_coeff I I
  bool wall_law(int itype, double e_wall, double nu_wall, double sigma_y_wall,
                GranWave::ContactLaw &law) const;

 private:
  // per-type coefficients: as given (E, nu) and in use after mixing
  double **e_mod, **nu, **sigma_y, **estar;
  int **model;                     // index into Model, -1 when unset
  double *maxrad;                  // largest radius per type
  GranWave::ContactLaw **laws;     // law per type pair, built in init_one()

  // settings
  GranWave::PagForm pag_form;
  GranWave::ThorntonPressure thornton_pressure;
  GranWave::LoadingWork loading_work;
  int max_contacts;
  double warn_overlap, max_overlap;    // thresholds on alpha/R*

  // compute(): the neighbours of one atom that touch it, with their separation
  struct Touching {
    int j;
    double delx, dely, delz, rsq, radsum;
  };
  std::vector<Touching> touching;

  FixGranEPHistory *history;    // nullptr when every type pair is hertz
  int created_history;          // 1 once this pair style has created its history fix
  int warned_overlap, warned_mixing, warned_timestep;
  double omega_max;    // sqrt(k/m*) of the stiffest touching contact, last compute(), this rank
  struct {
    double ratio;
    tagint atom1, atom2;
  } worst_overlap;    // largest overlap beyond max_overlap seen in setup
  // evictions whose partner's copy is on another rank, this force computation:
  // pairs (partner ID, ID of the atom that forgot it)
  std::vector<tagint> evicted_elsewhere;

  void allocate();
  bool needs_history() const;
  double *remember(int i, tagint partner);
  int out_of_reach(int i) const;
  void forget(int i, int k);
  void forget_mirror(int j, tagint partner);
  void forget_mirrors_elsewhere();
  void check_overlap(double alpha, double rstar, int i, int j);
  void report_setup_overlap();
  void check_timestep(double omega_dt, int i, int j);
  double dissipated_here() const;
};

}    // namespace LAMMPS_NS

#endif
