/* -*- c++ -*- ----------------------------------------------------------
   granwave: fix samples/gran_ep, every N steps each touching pair's IDs and
   pair gran/ep's five single() values appended to a per-rank binary spool,
   the records granwave.core.samples reads. See docs/fix_samples_gran_ep.md.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_FIX_SAMPLES_GRAN_EP_H
#define GRANWAVE_FIX_SAMPLES_GRAN_EP_H

#include "fix.h"

#include <cstdio>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixSamplesGranEP : public Fix {
 public:
  FixSamplesGranEP(class LAMMPS *, int, char **);
  ~FixSamplesGranEP() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void post_run() override;

 private:
  std::string path;               // this rank's spool
  FILE *fp;
  class PairGranEP *pair;
  std::vector<double> values;    // one record's rows, reused

  void sample();
};

}    // namespace LAMMPS_NS

#endif
