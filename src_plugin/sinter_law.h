/* ----------------------------------------------------------------------
   liggghts-sinter: the viscoelastic sintering contact law as plain functions.

   No LIGGGHTS types here, so the law can be unit-tested on its own and reused
   by reduced models. Equation numbers refer to Nosewicz, Rojek et al.,
   Materials 2019 ("DEM modeling of intermetallic matrix composite
   manufacturing by powder metallurgy"). SI units throughout.

   Sign convention (as LIGGGHTS): overlap u > 0 when particles interpenetrate,
   v_rn < 0 when they approach, normal force > 0 when repulsive.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_LAW_H
#define LIGGGHTS_SINTER_LAW_H

#include <cmath>

namespace SinterLaw {

const double BOLTZMANN = 1.380649e-23;   // k_B [J/K]
const double GAS_CONSTANT = 8.314462618; // R [J/(mol K)]
const double PI = 3.14159265358979323846;

// contact state stored per contact
enum State { COMPACTION = 0, SINTERING = 1, BOND = 2 };

// Eq. (3): effective radius; r_min enters Eq. (12)-(14)
inline double effective_radius(double ri, double rj) { return ri * rj / (ri + rj); }
inline double min_radius(double ri, double rj) { return ri < rj ? ri : rj; }

// Eq. (2)
inline double effective_modulus(double Ei, double nui, double Ej, double nuj)
{
  return 1.0 / ((1.0 - nui * nui) / Ei + (1.0 - nuj * nuj) / Ej);
}

// Hertz prefactor K of Eq. (1): F_e = K u^(3/2), K = 4/3 E sqrt(r)
inline double hertz_prefactor(double E, double reff) { return 4.0 / 3.0 * E * std::sqrt(reff); }

// Eq. (1) elastic part, extended as an odd function to u < 0 (tension inside a neck)
inline double hertz_force(double K, double u)
{
  return u >= 0.0 ? K * u * std::sqrt(u) : -K * (-u) * std::sqrt(-u);
}

// Eq. (10) Arrhenius grain-boundary diffusion coefficient [m^2/s]
inline double grain_boundary_diffusivity(double D0gb, double dHgb, double T)
{
  return D0gb * std::exp(-dHgb / (GAS_CONSTANT * T));
}

// Eq. (9) effective diffusion coefficient D_eff = D_gb delta Omega / (k_B T) [m^5/(N s)]
inline double effective_diffusivity(double Dgb, double delta, double Omega, double T)
{
  return Dgb * delta * Omega / (BOLTZMANN * T);
}

// Eq. (8) viscosity of the neck eta = pi a^4 / (8 D_eff) [N s/m]
inline double neck_viscosity(double a, double Deff) { return PI * a * a * a * a / (8.0 * Deff); }

// Eq. (11) sintering driving force (magnitude; it is attractive) [N]
inline double driving_force(double gamma_s, double reff, double a, double psi)
{
  return PI * gamma_s * (4.0 * reff * (1.0 - std::cos(0.5 * psi)) + a * std::sin(0.5 * psi));
}

// Eq. (12) neck radius at the start of sintering from the overlap u0 then
inline double initial_neck(double rmin, double u0) { return u0 > 0.0 ? std::sqrt(0.5 * rmin * u0) : 0.0; }

// Eq. (14) neck radius at which sintering of the contact ends
inline double max_neck(double rmin, double psi) { return rmin * std::sin(0.5 * psi); }

// Eq. (13) integrated exactly over one step: with v_rn = -du/dt, d(a^2)/dt = -2 r_min v_rn
// = 2 r_min du/dt, so a^2 += 2 r_min (u - u_prev) for the change of the overlap u over the step.
// Taken from the overlap, not from the particle velocities, so that an affine approach (a box
// deformed with remapped coordinates, as fix sinter/press does) grows the neck too (A14).
// Never below a_floor.
inline double grow_neck(double a, double rmin, double du, double a_floor)
{
  const double a2 = a * a + 2.0 * rmin * du;
  return a2 > a_floor * a_floor ? std::sqrt(a2) : a_floor;
}

// Eq. (4)-(7), one implicit (backward Euler) step of the Maxwell element.
// Spring F_e = K s(u_e) (Hertz, Eq. 1) in series with the dashpot F_v = eta du_v/dt (Eq. 7),
// F_e = F_v (Eq. 5), u = u_e + u_v (time integral of Eq. 4). Given the total overlap u at the
// end of the step and the viscous overlap before it, solves
//     u_e + (dt/eta) K s(u_e) = u - u_v_old
// for u_e (monotone, unique root); unconditionally stable for any eta/K against dt.
// Returns u_e; the new viscous overlap is u - u_e, the spring/dashpot force K s(u_e).
inline double maxwell_elastic_overlap(double K, double eta, double dt, double u, double uv_old)
{
  const double b = u - uv_old;                 // trial elastic overlap (no flow this step)
  if (b == 0.0) return 0.0;
  const double bm = std::fabs(b);
  const double c = dt * K / eta;               // ratio of step to relaxation time scale
  // In y = sqrt(|u_e|): h(y) = y^2 + c y^3 - |b| = 0, h convex increasing for y > 0, so
  // Newton from an upper bound converges monotonically. sqrt(|b|) (no flow) bounds the root
  // from above, and so does cbrt(|b|/c) (no elasticity), the tighter one when c sqrt(|b|) > 1.
  double y = std::sqrt(bm);
  if (c * y > 1.0) y = std::cbrt(bm / c);
  for (int it = 0; it < 60; ++it) {
    const double cy = c * y;
    const double dy = (y * y * (1.0 + cy) - bm) / (y * (2.0 + 3.0 * cy));
    y -= dy;
    if (dy <= 1e-12 * y) break;
  }
  const double ue = y * y;
  return b > 0.0 ? ue : -ue;
}

// Section 2.3: elastic bond about its reference overlap u_ref; stiffness of a flat
// circular contact of radius a, k = 2 E a (tangent of Eq. 1 at contact radius a). Carries tension.
inline double bond_stiffness(double E, double a) { return 2.0 * E * a; }

} // namespace SinterLaw

#endif
