// sinter_pair_constants.h: the range check of every constant (one message naming constant and
// pair), the folded constants and the temperature-dependent rates against hand calculations.
#include "check.h"
#include "sinter_pair_constants.h"

#include <cmath>
#include <limits>

using namespace SinterLaw;

namespace {

void test_checks()
{
  // a valid value of each constant passes; below the lower bound, above the upper bound and NaN fail
  const double valid[N_CONSTANTS] = {1.2e-29, 2.55e-5, 185e3, 0.5e-9, 1.57, 147.0, 956.15, 1.0, 0.01};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < N_CONSTANTS; ++k) {
    CHECK(check_constant(k, 1, 2, valid[k]).empty());
    const std::string bad = check_constant(k, 1, 2, -1.0);
    CHECK_CONTAINS(bad, CONSTANTS[k].name);
    CHECK_CONTAINS(bad, "type pair 1-2");
    CHECK(!check_constant(k, 2, 1, CONSTANTS[k].hi * 2 + 2).empty());
    CHECK(!check_constant(k, 2, 1, nan).empty());
  }
  // open / closed lower bounds as documented (docs/styles/index.md, the material constants)
  CHECK(!check_constant(OMEGA, 1, 1, 0.0).empty());
  CHECK(check_constant(DHGB, 1, 1, 0.0).empty());
  CHECK(check_constant(GAMMA_S, 1, 1, 0.0).empty());
  CHECK(!check_constant(PSI, 1, 1, 0.0).empty());
  CHECK(check_constant(PSI, 1, 1, 180.0).empty());
  CHECK(!check_constant(PSI, 1, 1, 180.5).empty());
  CHECK(check_constant(NECK_FLOOR, 1, 1, 1.0).empty());
  CHECK(!check_constant(NECK_FLOOR, 1, 1, 0.0).empty());
  // the driving-force switch takes exactly 0 or 1
  CHECK(check_constant(DRIVE, 1, 2, 0.0).empty());
  CHECK_CONTAINS(check_constant(DRIVE, 1, 2, 0.5), "must be 0 or 1");
  CHECK_CONTAINS(check_constant(D0GB, 2, 3, -1.0), "sinterDiffusionPrefactor for type pair 2-3 is -1: must be > 0");
}

void test_fold_and_rates()
{
  // NiAl-Al2O3 (Table 3; Psi 137 deg A3; no driving force A2)
  const double v[N_CONSTANTS] = {9.01e-30, 3e-2, 280e3, 0.5e-9, 1.425, 137.0, 956.15, 0.0, 0.01};
  const PairConstants p = fold_constants(v);
  CHECK_CLOSE(p.omega_delta, 9.01e-30 * 0.5e-9, 1e-15);
  CHECK_CLOSE(p.psi, 137.0 * 3.14159265358979323846 / 180.0, 1e-15);
  CHECK_CLOSE(p.sin_half_psi, 0.9304175679820246, 1e-12);      // sin(68.5 deg)
  CHECK_CLOSE(p.one_minus_cos_half_psi, 1.0 - 0.3665012267242973, 1e-12);
  CHECK(p.drive_coeff == 0.0);
  CHECK(pair_driving_force(p, 1e-6, 1e-7) == 0.0);
  CHECK(p.T_act == 956.15 && p.neck_floor == 0.01 && p.D0gb == 3e-2 && p.dHgb == 280e3);

  // rates at 1400 degC, speed-up 1000: mobility = 1000 * 8/pi * D0 exp(-dH/RT) delta Omega / (kB T)
  const double T = 1673.15;
  const double hand = 1000.0 * 8.0 / 3.14159265358979323846 * 3e-2 * std::exp(-280e3 / (8.314462618 * T)) *
                      0.5e-9 * 9.01e-30 / (1.380649e-23 * T);
  const PairRates r = pair_rates(p, T, false, 1000.0);
  CHECK_CLOSE(r.mobility, hand, 1e-12);
  CHECK(r.sintering);
  CHECK_CLOSE(pair_rates(p, T, false, 1.0).mobility * 1000.0, r.mobility, 1e-14);   // speed-up is a factor
  CHECK(!pair_rates(p, T, true, 1000.0).sintering);            // cooling: no sintering (A13)
  CHECK(!pair_rates(p, 956.0, false, 1000.0).sintering);       // below T_act
  CHECK(pair_rates(p, 956.15, false, 1000.0).sintering);       // at T_act
}

}  // namespace

int main()
{
  test_checks();
  test_fold_and_rates();
  return check::report("test_pair_constants");
}
