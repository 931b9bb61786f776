// density_measure.h: Eq. (15)-(16) against a hand calculation for NiAl - 20 vol% Al2O3.
#include "check.h"
#include "density_measure.h"

#include <vector>

using namespace SinterLaw;

int main()
{
  std::vector<Phase> phases(2);
  phases[0].rho0 = 5910.0; phases[0].alpha = 11.5e-6; phases[0].V0 = 8e-15;   // 80 vol% NiAl
  phases[1].rho0 = 3970.0; phases[1].alpha = 7.4e-6;  phases[1].V0 = 2e-15;   // 20 vol% Al2O3
  // room temperature: 0.8 * 5910 + 0.2 * 3970 = 5522 kg/m^3
  CHECK_CLOSE(theoretical_density(phases, 0.0), 5522.0, 1e-14);
  // 1000 K hotter: each phase's density / (1 + alpha dT)^3
  const double hot = 0.8 * 5910.0 / (1.0115 * 1.0115 * 1.0115) + 0.2 * 3970.0 / (1.0074 * 1.0074 * 1.0074);
  CHECK_CLOSE(theoretical_density(phases, 1000.0), hot, 1e-14);
  CHECK_CLOSE(specimen_mass(phases), 5910.0 * 8e-15 + 3970.0 * 2e-15, 1e-14);
  // a specimen of that mass in 1.6e-14 m^3: rho = M / V, rho_rel = rho / rho_theo (Eq. 15)
  CHECK_CLOSE(relative_density(specimen_mass(phases) / 1.6e-14, 5522.0), 5.522e-11 / 1.6e-14 / 5522.0, 1e-14);
  CHECK(theoretical_density(std::vector<Phase>(), 0.0) == 0.0);
  CHECK(relative_density(1.0, 0.0) == 0.0);
  return check::report("test_density_measure");
}
