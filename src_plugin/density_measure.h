/* ----------------------------------------------------------------------
   liggghts-sinter: theoretical and relative density of a multi-phase
   specimen, Eq. (15)-(16). Plain C++, no LIGGGHTS types. SI units.

   Phase k has room-temperature density rho0_k, linear expansion alpha_k and
   reference (room-temperature) solid volume V0_k, so its volume fraction is
   f_k = V0_k / sum V0. At temperature increment dT:
     rho_theo = sum_k f_k rho0_k / (1 + alpha_k dT)^3          Eq. (16)
     rho      = M / V_specimen, M = sum_k rho0_k V0_k           (bulk density)
     rho_rel  = rho / rho_theo                                  Eq. (15)
   M uses the true densities, so mass scaling of the particles does not enter.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_DENSITY_MEASURE_H
#define LIGGGHTS_SINTER_DENSITY_MEASURE_H

#include <vector>

namespace SinterLaw {

struct Phase {
  double rho0;    // theoretical density at room temperature [kg/m^3]
  double alpha;   // linear thermal expansion coefficient [1/K]
  double V0;      // solid volume at room temperature [m^3]
};

inline double theoretical_density(const std::vector<Phase> &phases, double dT)   // Eq. (16)
{
  double V0 = 0.0, rho = 0.0;
  for (size_t k = 0; k < phases.size(); ++k) V0 += phases[k].V0;
  if (V0 <= 0.0) return 0.0;
  for (size_t k = 0; k < phases.size(); ++k) {
    const double g = 1.0 + phases[k].alpha * dT;
    rho += phases[k].V0 / V0 * phases[k].rho0 / (g * g * g);
  }
  return rho;
}

inline double specimen_mass(const std::vector<Phase> &phases)
{
  double M = 0.0;
  for (size_t k = 0; k < phases.size(); ++k) M += phases[k].rho0 * phases[k].V0;
  return M;
}

inline double relative_density(double bulk_density, double rho_theo)   // Eq. (15)
{
  return rho_theo > 0.0 ? bulk_density / rho_theo : 0.0;
}

} // namespace SinterLaw

#endif
