/* ----------------------------------------------------------------------
   liggghts-sinter: compute sinter/density

   compute ID group sinter/density TEMPFIX density rho1 ... rhoN [volume box | volume v_NAME]

   Relative density of the specimen, Eq. (15), with the temperature-dependent
   theoretical density of Eq. (16) (density_measure.h). One room-temperature
   density [kg/m^3] per atom type; 0 leaves a type out (e.g. walls). The
   expansion coefficients, the temperature T and the reference temperature
   come from fix TEMPFIX (sinter/temperature). Specimen volume: the box
   (default, for fix sinter/press) or an equal-style variable [m^3].
   Output: c_ID = rho_rel; c_ID[1..5] = rho_rel, rho_theo [kg/m^3],
   bulk density [kg/m^3], specimen volume [m^3], solid volume at T [m^3].
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS
ComputeStyle(sinter/density,ComputeSinterDensity)
#else

#ifndef LMP_COMPUTE_SINTER_DENSITY_H
#define LMP_COMPUTE_SINTER_DENSITY_H

#include "compute.h"
#include <vector>

namespace LAMMPS_NS {

class ComputeSinterDensity : public Compute {
public:
  ComputeSinterDensity(class LAMMPS *, int &iarg, int, char **);
  ~ComputeSinterDensity();
  void init();
  double compute_scalar();
  void compute_vector();

private:
  std::vector<double> rho0_;   // per type, index 1..ntypes
  char *fix_id_, *volume_var_;
  class FixSinterTemperature *fixT_;
  int ivar_;
};

}

#endif
#endif
