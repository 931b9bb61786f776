/* ----------------------------------------------------------------------
   liggghts-sinter: per-type-pair material constants of the sintering law.

   Read from `fix property/global NAME peratomtypepair N v11 ... vNN` (SI units),
   validated with one ERROR line naming the constant and the type pair, and
   folded into per-pair constants for the contact loop. Per-contact state lives
   in the contact history, not here (normal_model_sinter.h).
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PARAMS_H
#define LIGGGHTS_SINTER_PARAMS_H

#include "global_properties.h"
#include "property_registry.h"
#include "error.h"
#include "sinter_law.h"
#include <cstdio>
#include <vector>

namespace LIGGGHTS {
namespace SinterParams {

// One entry per constant: property name, meaning, unit, allowed range (lo/hi inclusive unless *_open).
struct ConstantSpec {
  const char *name;
  const char *meaning;
  double lo, hi;
  bool lo_open;
};

// Table 2 / Table 3 of the paper plus our switches. Index order = fields of PairInput below.
static const ConstantSpec CONSTANTS[] = {
  {"sinterAtomicVolume",          "mean atomic volume Omega [m^3], Eq. (9)",                0.0, 1e-25, true},
  {"sinterDiffusionPrefactor",    "pre-exponential factor D0gb [m^2/s], Eq. (10)",          0.0, 1e6,   true},
  {"sinterActivationEnthalpy",    "activation enthalpy dH_gb [J/mol], Eq. (10)",            0.0, 1e7,   false},
  {"sinterBoundaryWidth",         "grain boundary width delta [m], Eq. (9)",                0.0, 1e-6,  true},
  {"sinterSurfaceEnergy",         "surface energy gamma_s [J/m^2], Eq. (11)",               0.0, 100.0, false},
  {"sinterDihedralAngle",         "dihedral angle Psi [deg], Eq. (11), (14)",               0.0, 180.0, true},
  {"sinterActivationTemperature", "temperature at which the pair starts sintering [K]",     0.0, 1e5,   true},
  {"sinterDrivingForce",          "1 = Eq. (11) driving force acts, 0 = none (mixed pair)", 0.0, 1.0,   false},
  {"sinterNeckFloor",             "smallest neck radius as a fraction of r_min",            0.0, 1.0,   true},
};
static const int N_CONSTANTS = sizeof(CONSTANTS) / sizeof(CONSTANTS[0]);

// Creator functions (the registry wants one function pointer per property name).
template<int K>
inline MatrixProperty *createConstant(PropertyRegistry &registry, const char *caller, bool)
{
  return MODEL_PARAMS::createPerTypePairProperty(registry, CONSTANTS[K].name, caller);
}

// Per-pair constants that do not depend on temperature, folded once per run.
struct PairConstants {
  double omega_delta;        // Omega * delta
  double D0gb, dHgb;
  double T_act;              // activation temperature [K]
  double drive_coeff;        // pi * gamma_s * (0 or 1): Eq. (11) switch as a factor
  double sin_half_psi;       // Eq. (11), (14)
  double one_minus_cos_half_psi;
  double neck_floor;         // fraction of r_min
};

// Temperature-dependent per-pair factors, refreshed when T changes (once per step at most).
struct PairRates {
  bool sintering;            // T >= T_act and not cooling
  double mobility;           // 8 D_eff / pi, so that 1/eta = mobility / a^4, Eq. (8)-(10)
};

class Table {
public:
  Table() : ntypes_(0), T_(-1.0), cooling_(false), speedup_(1.0) {}

  void connect(PropertyRegistry &registry, const char *caller)
  {
    static const MatrixPropertyCreator creators[N_CONSTANTS] = {
      &createConstant<0>, &createConstant<1>, &createConstant<2>, &createConstant<3>, &createConstant<4>,
      &createConstant<5>, &createConstant<6>, &createConstant<7>, &createConstant<8>};
    for (int k = 0; k < N_CONSTANTS; ++k) registry.registerProperty(CONSTANTS[k].name, creators[k]);
    double **m[N_CONSTANTS];
    for (int k = 0; k < N_CONSTANTS; ++k) {
      m[k] = NULL;
      registry.connect(CONSTANTS[k].name, m[k], caller);
    }
    LAMMPS_NS::LAMMPS *lmp = registry.getLAMMPS();
    ntypes_ = registry.max_type();
    pairs_.assign((ntypes_ + 1) * (ntypes_ + 1), PairConstants());
    rates_.assign((ntypes_ + 1) * (ntypes_ + 1), PairRates());
    for (int i = 1; i <= ntypes_; ++i)
      for (int j = 1; j <= ntypes_; ++j) {
        for (int k = 0; k < N_CONSTANTS; ++k) check(lmp, k, i, j, m[k][i][j]);
        const double psi = m[5][i][j] * SinterLaw::PI / 180.0;
        PairConstants &p = pairs_[index(i, j)];
        p.omega_delta = m[0][i][j] * m[3][i][j];
        p.D0gb = m[1][i][j];
        p.dHgb = m[2][i][j];
        p.drive_coeff = SinterLaw::PI * m[4][i][j] * m[7][i][j];
        p.sin_half_psi = std::sin(0.5 * psi);
        p.one_minus_cos_half_psi = 1.0 - std::cos(0.5 * psi);
        p.T_act = m[6][i][j];
        p.neck_floor = m[8][i][j];
      }
    T_ = -1.0;
  }

  // Eq. (8)-(10) factors for all pairs at temperature T (cheap: ntypes^2 exp()); speedup: process
  // seconds per simulated second (time scaling, A30): diffusion that much faster
  void update_temperature(double T, bool cooling, double speedup)
  {
    if (T == T_ && cooling == cooling_ && speedup == speedup_) return;
    T_ = T;
    cooling_ = cooling;
    speedup_ = speedup;
    for (int i = 1; i <= ntypes_; ++i)
      for (int j = 1; j <= ntypes_; ++j) {
        const PairConstants &p = pairs_[index(i, j)];
        PairRates &r = rates_[index(i, j)];
        const double Dgb = SinterLaw::grain_boundary_diffusivity(p.D0gb, p.dHgb, T);
        r.mobility = speedup * 8.0 * SinterLaw::effective_diffusivity(Dgb, 1.0, p.omega_delta, T) / SinterLaw::PI;
        r.sintering = !cooling && T >= p.T_act;
      }
  }

  const PairConstants &pair(int i, int j) const { return pairs_[index(i, j)]; }
  const PairRates &rates(int i, int j) const { return rates_[index(i, j)]; }

private:
  int index(int i, int j) const { return i * (ntypes_ + 1) + j; }

  static void check(LAMMPS_NS::LAMMPS *lmp, int k, int i, int j, double v)
  {
    const ConstantSpec &c = CONSTANTS[k];
    const bool low = c.lo_open ? !(v > c.lo) : !(v >= c.lo);
    const bool bad_switch = (k == 7) && v != 0.0 && v != 1.0;
    if (low || !(v <= c.hi) || bad_switch) {
      char msg[512];
      snprintf(msg, sizeof(msg), "%s for type pair %d-%d is %g: must be %s %g and <= %g (%s)",
               c.name, i, j, v, c.lo_open ? ">" : ">=", c.lo, c.hi, c.meaning);
      if (bad_switch)
        snprintf(msg, sizeof(msg), "%s for type pair %d-%d is %g: must be 0 or 1 (%s)", c.name, i, j, v, c.meaning);
      lmp->error->all(FLERR, msg);
    }
  }

  int ntypes_;
  double T_;
  bool cooling_;
  double speedup_;
  std::vector<PairConstants> pairs_;
  std::vector<PairRates> rates_;
};

} // namespace SinterParams
} // namespace LIGGGHTS

#endif
