/* ----------------------------------------------------------------------
   liggghts-sinter: die-wall friction lowers the pressure the specimen feels (candidate effect,
   A52).

   Janssen (1895) / Shaxby-Evans: in a die of diameter D with wall friction mu_w and a ratio K of
   radial to axial stress, the axial stress decays from the punch as p(z) = p exp(-4 mu_w K z/D).
   Averaged over the height H (single-action pressing), the mean axial pressure is
       p_eff = p (1 - exp(-beta)) / beta,  beta = 4 mu_w K H / D
   (German, Powder Metallurgy Science, 2nd ed. 1994, Sec. 8; one parameter beta >= 0).
   Plain C++.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_DIE_FRICTION_H
#define LIGGGHTS_SINTER_DIE_FRICTION_H

#include <cmath>

namespace SinterLaw {

// p_eff / p for the friction number beta (1 at beta = 0; expm1 keeps small beta exact)
inline double janssen_pressure_factor(double beta)
{
  return beta < 1e-12 ? 1.0 - 0.5 * beta : -std::expm1(-beta) / beta;
}

}  // namespace SinterLaw

#endif
