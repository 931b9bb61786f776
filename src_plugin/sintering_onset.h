/* ----------------------------------------------------------------------
   liggghts-sinter: the start of sintering in the reduced model without a jump (A74). Plain C++,
   no LIGGGHTS types.

   At T_act the driving force of Eq. (11) switches on at full strength. A contact that carried
   F_c before must then carry F_c + F_s in its spring: the Hertz spring closes by
   ((F_c + F_s)/K)^(2/3) - (F_c/K)^(2/3) at once. For micrometre particles that is a strain of
   ~1e-3; for 10-70 nm powders (gamma_s / (E r) ~ 1e-3) a strain of 1-3 %, a step of +0.03-0.05
   in density at one temperature that no dilatometer records. The surface tension pulls at the
   contacts at every temperature (adhesion, Johnson-Kendall-Roberts): the green compact already
   carries this elastic indentation, and the measured green density includes it. So the unit cell
   places it in the contact's overlap when the contact starts sintering, not in the strain: the
   overlap becomes the one whose Hertz force is F_c + F_s / w (w the balance's weight of the
   elastic part: 9/5 in the held die, 1 else; F_c scaled where the die lets go at that instant,
   unit_cell_model.h), the balance and the density are unchanged at that instant, and the neck of
   Eq. (12) starts from that overlap.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_SINTERING_ONSET_H
#define LIGGGHTS_SINTER_SINTERING_ONSET_H

#include "sinter_law.h"
#include "sinter_pair_constants.h"
#include <cmath>

namespace SinterLaw {

// Overlap whose Hertz force (prefactor K) is F_carry plus the driving force / weight at the neck
// that the overlap itself gives (Eq. 11, Eq. 12, the floor of A1); u: the overlap before (the
// first guess of the neck). F_s depends on the neck only through a sin(Psi/2) << 4 r (1 -
// cos(Psi/2)): a few fixed-point steps converge.
inline double adhesive_overlap(const PairConstants &p, double K, double reff, double rmin, double u, double F_carry,
                               double weight)
{
  double v = u > 0.0 ? u : 0.0;
  for (int it = 0; it < 8; ++it) {
    const double a0 = initial_neck(rmin, v), a_floor = p.neck_floor * rmin;
    const double F = F_carry + pair_driving_force(p, reff, a0 > a_floor ? a0 : a_floor) / weight;
    v = F > 0.0 ? std::pow(F / K, 2.0 / 3.0) : 0.0;
  }
  return v;
}

}  // namespace SinterLaw

#endif
