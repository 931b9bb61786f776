/* ----------------------------------------------------------------------
   liggghts-sinter: the viscoelastic sintering contact law as plain functions.

   Every formula of the law lives here and only here; no LIGGGHTS types, so the
   law is unit-tested on its own (tests/cpp) and reusable by reduced models.
   The contact's life (states and transitions) is in sinter_contact.h, the
   per-pair constants in sinter_pair_constants.h, the LIGGGHTS adapter in
   normal_model_sinter.h. Equation numbers: Nosewicz, Rojek et al., Materials
   2019. SI units throughout.

   Sign convention (as LIGGGHTS): overlap u > 0 when particles interpenetrate,
   v_rn < 0 when they approach, normal force > 0 when repulsive.
   Forms folded for speed sit beside the plain equation (suffix _folded or a
   note) and are tested equal to it.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_LAW_H
#define LIGGGHTS_SINTER_LAW_H

#include <cmath>

namespace SinterLaw {

const double BOLTZMANN = 1.380649e-23;   // k_B [J/K]
const double GAS_CONSTANT = 8.314462618; // R [J/(mol K)]
const double PI = 3.14159265358979323846;

// --- geometry and elasticity -----------------------------------------------------------------

// Eq. (3): effective radius; r_min enters Eq. (12)-(14)
inline double effective_radius(double ri, double rj) { return ri * rj / (ri + rj); }
inline double min_radius(double ri, double rj) { return ri < rj ? ri : rj; }

// Eq. (2) (A10: used for every pair, the mixed one included)
inline double effective_modulus(double Ei, double nui, double Ej, double nuj)
{
  return 1.0 / ((1.0 - nui * nui) / Ei + (1.0 - nuj * nuj) / Ej);
}

// Hertz prefactor K of Eq. (1): F_e = K u^(3/2), K = 4/3 E sqrt(r)
inline double hertz_prefactor(double E, double reff) { return 4.0 / 3.0 * E * std::sqrt(reff); }

// Eq. (1) elastic part, continued as an odd function to u < 0 (tension inside a neck, A11)
inline double hertz_force(double K, double u)
{
  return u >= 0.0 ? K * u * std::sqrt(u) : -K * (-u) * std::sqrt(-u);
}

// dF/du of hertz_force: 3/2 K sqrt|u|
inline double hertz_stiffness(double K, double u) { return 1.5 * K * std::sqrt(std::fabs(u)); }

// Hertz contact radius sqrt(r u) (u >= 0)
inline double hertz_contact_radius(double reff, double u) { return std::sqrt(reff * u); }

// Folded compaction force for u >= 0 given the contact radius a_h = sqrt(r u):
// 4/3 E a_h u = hertz_force(hertz_prefactor(E, r), u), stiffness 2 E a_h = hertz_stiffness(...)
inline double hertz_force_folded(double E, double a_h, double u) { return 4.0 / 3.0 * E * a_h * u; }
inline double contact_stiffness(double E, double a) { return 2.0 * E * a; }

// Elastic energy of the Hertz spring compressed (or, A11, stretched) by u_e: 2/5 K |u_e|^{5/2}
inline double hertz_energy(double K, double ue)
{
  const double a = std::fabs(ue);
  return 0.4 * K * a * a * std::sqrt(a);
}

// --- damping and friction (Eq. 1, A4, A5) ----------------------------------------------------

// LIGGGHTS' Hertz damping: with beta = ln e / sqrt(ln^2 e + pi^2) from the restitution
// coefficient e (LIGGGHTS' betaeff, <= 0), gamma_n = -2 sqrt(5/6) beta sqrt(S_n m_eff) >= 0 for the
// contact stiffness S_n = 2 E a; the damping force is -gamma_n v_n.
inline double damping_coefficient(double beta, double stiffness, double meff)
{
  const double sqrt_five_sixths = 0.91287092917527685576161630466800355658790782499663875;
  return -2.0 * sqrt_five_sixths * beta * std::sqrt(stiffness * meff);
}

// tangential stiffness 8 G a on the contact radius (A5)
inline double tangential_stiffness(double G, double a) { return 8.0 * G * a; }

// --- diffusion and the neck (Eq. 8-14) ------------------------------------------------------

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

// Folded Eq. (8): the mobility 8 D_eff / pi, so that eta = a^4 / mobility (one per pair and T)
inline double neck_mobility(double Deff) { return 8.0 * Deff / PI; }
inline double neck_viscosity_folded(double a, double mobility) { return a * a * a * a / mobility; }

// Eq. (11) sintering driving force (magnitude; it is attractive) [N]
inline double driving_force(double gamma_s, double reff, double a, double psi)
{
  return PI * gamma_s * (4.0 * reff * (1.0 - std::cos(0.5 * psi)) + a * std::sin(0.5 * psi));
}

// Folded Eq. (11) with per-pair constants: coeff = pi gamma_s (0 where the driving force is off),
// c = 1 - cos(psi/2), s = sin(psi/2)
inline double driving_force_folded(double coeff, double one_minus_cos_half_psi, double sin_half_psi,
                                   double reff, double a)
{
  return coeff * (4.0 * reff * one_minus_cos_half_psi + a * sin_half_psi);
}

// Eq. (12) neck radius at the start of sintering from the overlap u0 then
inline double initial_neck(double rmin, double u0) { return u0 > 0.0 ? std::sqrt(0.5 * rmin * u0) : 0.0; }

// Eq. (14) neck radius at which sintering of the contact ends
inline double max_neck(double rmin, double psi) { return rmin * std::sin(0.5 * psi); }

// Eq. (13) integrated exactly over one step: with v_rn = -du/dt, d(a^2)/dt = -2 r_min v_rn
// = 2 r_min du/dt, so a^2 += 2 r_min (u - u_prev) for the change of the overlap u over the step.
// Taken from the overlap, not from the particle velocities, so that an affine approach (a box
// deformed with remapped coordinates, as fix sinter/press does) grows the neck too (A14).
// Never below a_floor (A1).
inline double grow_neck(double a, double rmin, double du, double a_floor)
{
  const double a2 = a * a + 2.0 * rmin * du;
  return a2 > a_floor * a_floor ? std::sqrt(a2) : a_floor;
}

// --- the Maxwell element (Eq. 4-7) ----------------------------------------------------------

// One implicit (backward Euler) step of the Maxwell element.
// Spring F_e = K s(u_e) (Hertz, Eq. 1) in series with the dashpot F_v = eta du_v/dt (Eq. 7),
// F_e = F_v (Eq. 5), u = u_e + u_v (time integral of Eq. 4). Given the total overlap u at the
// end of the step and the viscous overlap before it, solves
//     u_e + c s(u_e) = u - u_v_old,   c = dt K / eta = dt K mobility / a^4 (Eq. 8 folded)
// for u_e (monotone, unique root); unconditionally stable for any eta/K against dt.
// ue_guess: a guess of the root (the last step's u_e; 0: none), which saves Newton steps when
// the contact changes little per step. Returns u_e; the new viscous overlap is u - u_e.
inline double maxwell_elastic_overlap_c(double c, double u, double uv_old, double ue_guess = 0.0)
{
  const double b = u - uv_old;                 // trial elastic overlap (no flow this step)
  if (b == 0.0) return 0.0;
  const double bm = std::fabs(b);
  // In y = sqrt(|u_e|): h(y) = y^2 + c y^3 - |b| = 0, h convex increasing for y > 0: Newton
  // converges monotonically from above, and from below its first step lands above the root.
  // sqrt(|b|) (no flow) bounds the root from above, and so does cbrt(|b|/c) (no elasticity),
  // the tighter one when c sqrt(|b|) > 1; the guess is used when of the same sign and below them.
  double hi = std::sqrt(bm);
  if (c * hi > 1.0) hi = std::cbrt(bm / c);
  double y = hi;
  if (ue_guess * b > 0.0) {
    const double g = std::sqrt(std::fabs(ue_guess));
    if (g < hi) y = g;
  }
  for (int it = 0; it < 60; ++it) {
    const double cy = c * y;
    const double dy = (y * y * (1.0 + cy) - bm) / (y * (2.0 + 3.0 * cy));
    y -= dy;
    if (y > hi) y = hi;                        // a first step from far below: back to the bound
    // quadratic convergence: the error after a step of |dy| is ~ dy^2 / y, below 1e-12 y here
    if (std::fabs(dy) <= 1e-6 * y) break;
  }
  const double ue = y * y;
  return b > 0.0 ? ue : -ue;
}

inline double maxwell_elastic_overlap(double K, double eta, double dt, double u, double uv_old, double ue_guess = 0.0)
{
  return maxwell_elastic_overlap_c(dt * K / eta, u, uv_old, ue_guess);
}

// --- the bond (Sec. 2.3, A12) ---------------------------------------------------------------

// Elastic bond about its rest overlap u_ref; stiffness of a flat circular contact of radius a,
// k = 2 E a (tangent of Eq. 1 at contact radius a). Carries tension.
inline double bond_stiffness(double E, double a) { return contact_stiffness(E, a); }
inline double bond_force(double k, double u, double u_ref) { return k * (u - u_ref); }
// rest overlap that makes the bond force equal F at overlap u (force continuity at the switch)
inline double bond_rest_overlap(double k, double u, double F) { return u - F / k; }
inline double bond_energy(double k, double du) { return 0.5 * k * du * du; }

// --- bookkeeping ----------------------------------------------------------------------------

// type pair code stored per contact (and in contact dumps): 100 min(type) + max(type)
inline int pair_code(int ti, int tj) { return ti < tj ? 100 * ti + tj : 100 * tj + ti; }

} // namespace SinterLaw

#endif
