/* ----------------------------------------------------------------------
   liggghts-sinter: thermal lag between furnace and specimen (candidate effect, A51).

   The specimen temperature follows the furnace program as a first-order system (lumped
   capacitance, Newton's law of heating; Incropera & DeWitt, Fundamentals of Heat and Mass
   Transfer, Sec. 5.1): dT/dt = (T_f(t) - T)/tau, tau = rho c V / (h A). Over a step in which the
   furnace temperature is linear, T_f(s) = T_f0 + b s, the exact solution is
       T(dt) = T_f1 - b tau + (T0 - T_f0 + b tau) exp(-dt/tau).
   Plain C++, SI units.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_THERMAL_LAG_H
#define LIGGGHTS_SINTER_THERMAL_LAG_H

#include <cmath>

namespace SinterLaw {

// specimen temperature after a step dt, from T0, with the furnace linear from Tf0 to Tf1
inline double lagged_temperature(double T0, double Tf0, double Tf1, double dt, double tau)
{
  if (dt <= 0.0) return T0;
  const double b = (Tf1 - Tf0) / dt, bt = b * tau;
  return Tf1 - bt + (T0 - Tf0 + bt) * std::exp(-dt / tau);
}

}  // namespace SinterLaw

#endif
