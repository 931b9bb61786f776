// grain_growth.h, thermal_lag.h, die_friction.h: the candidate effects against hand values and
// independent numerics (fine midpoint sums, RK4), and their parameter checks.
#include "check.h"
#include "die_friction.h"
#include "grain_growth.h"
#include "thermal_lag.h"

using namespace SinterLaw;

namespace {

void test_arrhenius_integral()
{
  const double Q = 500e3;
  // constant T: exactly exp(-Q/RT) dt
  CHECK_CLOSE(arrhenius_integral(Q, 1700.0, 1700.0, 7.0), 7.0 * std::exp(-Q / (GAS_CONSTANT * 1700.0)), 1e-14);
  // a 1 K step of a ramp (the DEM's steps are far shorter) against a 100000-point midpoint sum
  const double T0 = 1600.0, T1 = 1601.0, dt = 6.0;
  double ref = 0.0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) ref += std::exp(-Q / (GAS_CONSTANT * (T0 + (T1 - T0) * (k + 0.5) / n))) * dt / n;
  CHECK_CLOSE(arrhenius_integral(Q, T0, T1, dt), ref, 1e-9);
}

void test_grain_growth()
{
  GrainGrowth g = {3.0, 1e-18, 0.0, 1e-6, 4.0};    // Q = 0: G^3 = G0^3 + k0 t
  CHECK_CLOSE(grow_grain(g, 1e-6, 1500.0, 1600.0, 7.0), 2e-6, 1e-13);   // 1e-18 + 7e-18 = (2e-6)^3
  CHECK_CLOSE(grain_mobility_factor(g, 2e-6), 1.0 / 16.0, 1e-15);        // (G0/G)^4
  g.Q = 500e3;
  g.k0 = 1e-6;
  // steps compose: two half steps at constant T give the one step
  const double once = grow_grain(g, 1e-6, 1700.0, 1700.0, 100.0);
  const double twice = grow_grain(g, grow_grain(g, 1e-6, 1700.0, 1700.0, 50.0), 1700.0, 1700.0, 50.0);
  CHECK_CLOSE(twice, once, 1e-13);
  CHECK_CLOSE(std::pow(once, 3) - 1e-18, 1e-6 * 100.0 * std::exp(-500e3 / (GAS_CONSTANT * 1700.0)), 1e-12);
  CHECK(std::string(check_grain_growth(g)).empty());
  g.G0 = 0.0;
  CHECK_CONTAINS(check_grain_growth(g), "grain_growth G0");
  g.G0 = 1e-6;
  g.n = 0.5;
  CHECK_CONTAINS(check_grain_growth(g), "grain_growth n");
}

void test_thermal_lag()
{
  // constant furnace: T = Tf + (T0 - Tf) exp(-t/tau)
  CHECK_CLOSE(lagged_temperature(300.0, 1000.0, 1000.0, 50.0, 100.0), 1000.0 - 700.0 * std::exp(-0.5), 1e-14);
  // a long ramp at b settles at b tau behind the furnace
  const double b = 10.0 / 60.0, tau = 60.0;
  CHECK_CLOSE(lagged_temperature(1000.0, 1000.0, 1000.0 + b * 6000.0, 6000.0, tau), 1000.0 + b * 6000.0 - b * tau, 1e-12);
  // exact: one step equals many, and RK4 of dT/dt = (Tf(t) - T)/tau
  double T = 400.0, Tf = 500.0;
  for (int k = 0; k < 1000; ++k) { T = lagged_temperature(T, Tf, Tf + b * 0.3, 0.3, tau); Tf += b * 0.3; }
  const double one = lagged_temperature(400.0, 500.0, 500.0 + b * 300.0, 300.0, tau);
  CHECK_CLOSE(T, one, 1e-12);
  double y = 400.0;
  const double h = 0.01;
  for (int k = 0; k < 30000; ++k) {
    const double t = k * h;
    auto f = [&](double s, double v) { return (500.0 + b * s - v) / tau; };
    const double k1 = f(t, y), k2 = f(t + h / 2, y + h / 2 * k1), k3 = f(t + h / 2, y + h / 2 * k2), k4 = f(t + h, y + h * k3);
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  CHECK_CLOSE(one, y, 1e-11);
}

void test_janssen()
{
  CHECK(janssen_pressure_factor(0.0) == 1.0);
  CHECK_CLOSE(janssen_pressure_factor(1.0), 1.0 - std::exp(-1.0), 1e-15);
  CHECK_CLOSE(janssen_pressure_factor(1e-14), 1.0 - 0.5e-14, 1e-15);
  // the mean of exp(-beta z/H) over the height, by a midpoint sum
  const double beta = 2.0;
  double mean = 0.0;
  for (int k = 0; k < 100000; ++k) mean += std::exp(-beta * (k + 0.5) / 100000) / 100000;
  CHECK_CLOSE(janssen_pressure_factor(beta), mean, 1e-9);
}

}  // namespace

int main()
{
  test_arrhenius_integral();
  test_grain_growth();
  test_thermal_lag();
  test_janssen();
  return check::report("test_effects");
}
