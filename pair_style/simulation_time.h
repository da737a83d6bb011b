/* -*- c++ -*- ----------------------------------------------------------
   granwave: the simulated time of the current step, as LAMMPS counts it
   (the time at the last change of dt, plus the steps since at dt)
------------------------------------------------------------------------- */

#ifndef GRANWAVE_SIMULATION_TIME_H
#define GRANWAVE_SIMULATION_TIME_H

#include "update.h"

namespace GranWave {

// with the step dt taken since update->atimestep (the previous dt while a fix changes it)
inline double simulation_time(const LAMMPS_NS::Update *update, double dt)
{
  return update->atime + static_cast<double>(update->ntimestep - update->atimestep) * dt;
}

inline double simulation_time(const LAMMPS_NS::Update *update)
{
  return simulation_time(update, update->dt);
}

}    // namespace GranWave

#endif
