/* ----------------------------------------------------------------------
   liggghts-sinter: grain growth slowing densification (candidate effect, A50).

   Grain growth law (Burke & Turnbull 1952; Brook 1976, "Controlled grain growth", Treatise on
   Materials Science and Technology 9, 331):
       G^n - G0^n = k0 \int exp(-Q/(R T(t))) dt
   integrated exactly over a step of a piecewise-linear T (the process programs) by 3-point
   Gauss-Legendre quadrature of the Arrhenius factor (relative error < 1e-9 for steps with
   Q/(R T) * dT/T < 0.1, which the callers keep: they sub-step).
   Effect on the law: grain-boundary diffusion needs grain boundaries, whose area per volume
   falls as 1/G, so the neck mobility 8 D_eff / pi (Eq. 8-10) is multiplied by (G0/G)^m
   (m = 1 boundary density; m = 4 Coble-type scaling of the combined-stage model, Hansen, Rusin,
   Teng & Johnson, J. Am. Ceram. Soc. 75 (1992) 1129). Plain C++, SI units.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_GRAIN_GROWTH_H
#define LIGGGHTS_SINTER_GRAIN_GROWTH_H

#include "sinter_law.h"
#include <cmath>

namespace SinterLaw {

struct GrainGrowth {
  double n;    // growth exponent (2: boundary-curvature controlled, 3: solute/pore drag)
  double k0;   // rate prefactor [m^n/s]
  double Q;    // activation energy [J/mol]
  double G0;   // initial grain size [m]
  double m;    // exponent of the mobility factor (G0/G)^m
};

// \int_{t0}^{t0+dt} exp(-Q/(R T(t))) dt for T linear from T0 to T1 over the step [s]
inline double arrhenius_integral(double Q, double T0, double T1, double dt)
{
  static const double x[3] = {-0.77459666924148337704, 0.0, 0.77459666924148337704};
  static const double w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double T = 0.5 * (T0 + T1) + 0.5 * (T1 - T0) * x[k];
    s += w[k] * std::exp(-Q / (GAS_CONSTANT * T));
  }
  return 0.5 * dt * s;
}

// grain size after a step of T linear T0 -> T1 over dt, from G before it
inline double grow_grain(const GrainGrowth &g, double G, double T0, double T1, double dt)
{
  return std::pow(std::pow(G, g.n) + g.k0 * arrhenius_integral(g.Q, T0, T1, dt), 1.0 / g.n);
}

// factor of the neck mobility at grain size G
inline double grain_mobility_factor(const GrainGrowth &g, double G) { return std::pow(g.G0 / G, g.m); }

// "" if the parameters are allowed, else the message naming the first bad one
inline const char *check_grain_growth(const GrainGrowth &g)
{
  if (!(g.n >= 1.0 && g.n <= 10.0)) return "grain_growth n (growth exponent) must be in [1, 10]";
  if (!(g.k0 >= 0.0) || !std::isfinite(g.k0)) return "grain_growth k0 (rate prefactor, m^n/s) must be >= 0";
  if (!(g.Q >= 0.0 && g.Q <= 2e6)) return "grain_growth Q (activation energy, J/mol) must be in [0, 2e6]";
  if (!(g.G0 > 0.0 && g.G0 < 1e-2)) return "grain_growth G0 (initial grain size, m) must be in (0, 1e-2)";
  if (!(g.m >= 0.0 && g.m <= 6.0)) return "grain_growth m (mobility exponent) must be in [0, 6]";
  return "";
}

}  // namespace SinterLaw

#endif
