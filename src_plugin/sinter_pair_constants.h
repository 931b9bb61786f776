/* ----------------------------------------------------------------------
   liggghts-sinter: per-type-pair material constants of the sintering law, and
   their checks, folded constants and temperature-dependent rates. Plain C++,
   no LIGGGHTS types (unit-tested in tests/cpp); sinter_params.h connects it
   to LIGGGHTS' property registry. Per-contact state lives in the contact
   history (sinter_contact.h), not here.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PAIR_CONSTANTS_H
#define LIGGGHTS_SINTER_PAIR_CONSTANTS_H

#include "input_bounds.h"
#include "sinter_law.h"
#include <cmath>
#include <cstdio>
#include <string>

namespace SinterLaw {

// One entry per constant: property name, meaning, allowed range (lo inclusive unless lo_open,
// hi inclusive), whether it is an on/off switch (0 or 1). The upper bounds reject only what no
// material has (docs/inputs.md gives each bound's reason): atomic volumes are 1e-30 - 1e-28 m^3,
// D0gb follows a fitted dH_gb (3Y-TZP: dH 660 kJ/mol gives D0gb ~ 3e6 m^2/s, the DEM stage's mapping up
// to 4 decades more: 1e12, A69), dH_gb <= 1e6 J/mol, grain
// boundaries are ~1 nm wide, surface energies <= ~3 J/m^2, and no solid sinters above 5000 K.
struct ConstantSpec {
  const char *name;
  const char *meaning;
  double lo, hi;
  bool lo_open;
  bool is_switch;
};

// Table 2 / Table 3 of the paper plus our switches; index = enum Constant.
enum Constant { OMEGA, D0GB, DHGB, DELTA, GAMMA_S, PSI, T_ACT, DRIVE, NECK_FLOOR, N_CONSTANTS };

static const ConstantSpec CONSTANTS[N_CONSTANTS] = {
  {"sinterAtomicVolume",          "mean atomic volume Omega [m^3], Eq. (9)",                0.0, 1e-27, true,  false},
  {"sinterDiffusionPrefactor",    "pre-exponential factor D0gb [m^2/s], Eq. (10)",          0.0, 1e12,   true,  false},
  {"sinterActivationEnthalpy",    "activation enthalpy dH_gb [J/mol], Eq. (10)",            0.0, 2e6,   false, false},
  {"sinterBoundaryWidth",         "grain boundary width delta [m], Eq. (9)",                0.0, 1e-8,  true,  false},
  {"sinterSurfaceEnergy",         "surface energy gamma_s [J/m^2], Eq. (11)",               0.0, 10.0,  false, false},
  {"sinterDihedralAngle",         "dihedral angle Psi [deg], Eq. (11), (14)",               0.0, 180.0, true,  false},
  {"sinterActivationTemperature", "temperature at which the pair starts sintering [K]",     0.0, MAX_TEMPERATURE_K, true, false},
  {"sinterDrivingForce",          "1 = Eq. (11) driving force acts, 0 = none (mixed pair)", 0.0, 1.0,   false, true},
  {"sinterNeckFloor",             "smallest neck radius as a fraction of r_min",            0.0, 1.0,   true,  false},
};

// "" if value v of constant k for type pair i-j is allowed, else the message naming it
inline std::string check_constant(int k, int i, int j, double v)
{
  const ConstantSpec &c = CONSTANTS[k];
  char msg[512];
  if (c.is_switch) {
    if (v == 0.0 || v == 1.0) return "";
    snprintf(msg, sizeof(msg), "%s for type pair %d-%d is %g: must be 0 or 1 (%s)", c.name, i, j, v, c.meaning);
    return msg;
  }
  const bool low = c.lo_open ? !(v > c.lo) : !(v >= c.lo);
  if (!low && v <= c.hi) return "";                   // also rejects NaN
  snprintf(msg, sizeof(msg), "%s for type pair %d-%d is %g: must be %s %g and <= %g (%s)",
           c.name, i, j, v, c.lo_open ? ">" : ">=", c.lo, c.hi, c.meaning);
  return msg;
}

// Per-pair constants that do not depend on temperature, folded once per run.
struct PairConstants {
  double omega_delta;             // Omega * delta, Eq. (9)
  double D0gb, dHgb;              // Eq. (10)
  double T_act;                   // activation temperature [K]
  double drive_coeff;             // pi gamma_s (0 with the driving force off), Eq. (11)
  double psi;                     // dihedral angle [rad]
  double sin_half_psi;            // Eq. (11), (14)
  double one_minus_cos_half_psi;  // Eq. (11)
  double neck_floor;              // smallest a / r_min (A1)
};

// values[k] = constant k (CONSTANTS order, SI units, Psi in degrees) of one type pair
inline PairConstants fold_constants(const double values[N_CONSTANTS])
{
  PairConstants p;
  p.psi = values[PSI] * PI / 180.0;
  p.omega_delta = values[OMEGA] * values[DELTA];
  p.D0gb = values[D0GB];
  p.dHgb = values[DHGB];
  p.T_act = values[T_ACT];
  p.drive_coeff = PI * values[GAMMA_S] * values[DRIVE];
  p.sin_half_psi = std::sin(0.5 * p.psi);
  p.one_minus_cos_half_psi = 1.0 - std::cos(0.5 * p.psi);
  p.neck_floor = values[NECK_FLOOR];
  return p;
}

// Temperature-dependent per-pair factors, refreshed when T changes (once per step at most).
struct PairRates {
  bool sintering;   // T >= T_act and not cooling (A13)
  double mobility;  // neck_mobility of Eq. (8)-(10) times the diffusion speed-up of the time scaling
};

// speedup: process seconds per simulated second (time scaling, A19); diffusion runs that much
// faster so the law's only time scale follows the scaled clock
inline PairRates pair_rates(const PairConstants &p, double T, bool cooling, double speedup)
{
  PairRates r;
  const double Dgb = grain_boundary_diffusivity(p.D0gb, p.dHgb, T);
  // Eq. (9) with delta and Omega folded into omega_delta
  r.mobility = speedup * neck_mobility(effective_diffusivity(Dgb, 1.0, p.omega_delta, T));
  r.sintering = !cooling && T >= p.T_act;
  return r;
}

// Eq. (11) of the pair at neck a
inline double pair_driving_force(const PairConstants &p, double reff, double a)
{
  return driving_force_folded(p.drive_coeff, p.one_minus_cos_half_psi, p.sin_half_psi, reff, a);
}

}  // namespace SinterLaw

#endif
