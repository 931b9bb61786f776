/* ----------------------------------------------------------------------
   liggghts-sinter: the final stage of the reduced model — pores close and isolate, and the
   compact's resistance to further densification grows without bound as the density approaches
   full density (A73). Plain C++, no LIGGGHTS types.

   A contact law alone (Eq. 4-14) does not know that the pore space is running out: the unit cell's
   affine strain rho = rho_g / (1 - eps)^3 passes 1 when the necks may still grow (Psi above
   ~110 deg). Continuum sintering theory gives the bulk viscosity of a porous body a factor
   ~ 1 / (1 - rho) near full density (Skorohod; Olevsky, Mater. Sci. Eng. R 23 (1998) 41), and the
   final stage starts where the open pore channels pinch off into isolated pores (Coble,
   J. Appl. Phys. 32 (1961) 787: rho ~ 0.92). So above the closure density rho_c every neck's
   mobility (Eq. 8) is scaled by (1 - rho) / (1 - rho_c): continuous at rho_c, zero at rho = 1,
   where no viscous flow is left. The unit cell evaluates it at the end of each implicit step,
   so no step can carry the density past 1 by flow.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PORE_CLOSURE_H
#define LIGGGHTS_SINTER_PORE_CLOSURE_H

namespace SinterLaw {

// Coble's pore isolation (A73); the loop may calibrate it (parameter closure_density)
const double DEFAULT_CLOSURE_DENSITY = 0.92;

// factor of the neck mobility at relative density rho: 1 up to rho_c, (1 - rho)/(1 - rho_c) above,
// 0 at and beyond full density
inline double pore_closure_factor(double rho, double rho_c)
{
  if (rho <= rho_c) return 1.0;
  if (rho >= 1.0) return 0.0;
  return (1.0 - rho) / (1.0 - rho_c);
}

// "" when rho_c is usable (a density strictly between 0 and 1), else the problem
inline const char *check_closure_density(double rho_c)
{
  return rho_c > 0.0 && rho_c < 1.0 ? "" : "closure_density must be in (0, 1)";
}

}  // namespace SinterLaw

#endif
