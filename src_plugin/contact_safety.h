/* ----------------------------------------------------------------------
   liggghts-sinter: numerical safety of one contact, checked on every
   contact evaluation at the cost of one comparison pair: the normal force
   must be finite (a non-finite neck, overlap or viscous overlap makes it
   non-finite too), and the time step must lie within the contact's
   stability limit (A41). Plain C++, no LIGGGHTS types (tests/cpp).
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_CONTACT_SAFETY_H
#define LIGGGHTS_SINTER_CONTACT_SAFETY_H

#include <cmath>

namespace SinterLaw {

// A41: a contact is stable while omega dt <= STABILITY_OMEGA_DT, omega = sqrt(k_n / m_eff) of its
// tangent stiffness: half the velocity-Verlet limit 2 of an undamped spring (damping, e = 0.5,
// lowers that limit to 1.6, and a particle with several contacts is stiffer than each of them).
const double STABILITY_OMEGA_DT = 1.0;

// the contact's critical time step sqrt(m_eff / k_n) * STABILITY_OMEGA_DT (for messages)
inline double critical_time_step(double kn, double meff) { return STABILITY_OMEGA_DT * std::sqrt(meff / kn); }

// true when the force is finite and dt^2 k_n <= (omega dt)_max^2 m_eff (also false for a NaN k_n)
inline bool contact_is_safe(double Fn, double kn, double meff, double dt)
{
  return std::isfinite(Fn) && dt * dt * kn <= STABILITY_OMEGA_DT * STABILITY_OMEGA_DT * meff;
}

}  // namespace SinterLaw

#endif
