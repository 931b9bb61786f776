// contact_census.h: the lens volume of two overlapping spheres against a numerical integration
// of the cross-sections, and the row numbering of type pairs.
#include "check.h"
#include "contact_census.h"

#include <algorithm>
#include <cmath>

using namespace SinterCensus;

namespace {

// volume of the intersection of spheres (0, r1) and (d, r2) on the x axis: integral of the
// smaller of the two circular cross-sections where both exist (midpoint rule)
double lens_by_integration(double r1, double r2, double d)
{
  const double lo = std::max(-r1, d - r2), hi = std::min(r1, d + r2);
  if (hi <= lo) return 0.0;
  const int n = 200000;
  const double h = (hi - lo) / n;
  double v = 0.0;
  for (int k = 0; k < n; ++k) {
    const double x = lo + (k + 0.5) * h;
    const double a1 = r1 * r1 - x * x, a2 = r2 * r2 - (x - d) * (x - d);
    v += M_PI * std::max(0.0, std::min(a1, a2));
  }
  return v * h;
}

}  // namespace

int main()
{
  const double r1 = 2e-6, r2 = 1.3e-6;
  for (double d = 0.8e-6; d < 3.4e-6; d += 0.37e-6)
    CHECK_NEAR(lens_volume(r1, r2, d), lens_by_integration(r1, r2, d), 1e-6, 1e-30);
  CHECK(lens_volume(r1, r2, 3.3e-6) == 0.0 && lens_volume(r1, r2, 4e-6) == 0.0);
  CHECK_CLOSE(lens_volume(r1, r2, 0.5e-6), 4.0 / 3.0 * M_PI * r2 * r2 * r2, 1e-14);   // contained
  // equal spheres: two caps of height h = r - d/2: 2 * pi h^2 (3r - h) / 3
  const double h = 1e-6 - 0.9e-6;
  CHECK_CLOSE(lens_volume(1e-6, 1e-6, 1.8e-6), 2 * M_PI * h * h * (3e-6 - h) / 3, 1e-10);
  // rows 11 12 13 22 23 33 for three types, either order
  int expected = 0;
  for (int i = 1; i <= 3; ++i)
    for (int j = i; j <= 3; ++j) {
      CHECK(pair_row(i, j, 3) == expected && pair_row(j, i, 3) == expected);
      ++expected;
    }
  CHECK(pair_rows(3) == 6 && pair_rows(1) == 1);
  return check::report("test_contact_census");
}
