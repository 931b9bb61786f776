// packing/force_biased_packing.h: the cell-built pair list against a brute-force minimum-image
// search (both grid paths: a stencil inside the box and one spanning all cells), the packer's end
// state against a brute-force overlap pass, its errors.
#include "check.h"
#include "packing/force_biased_packing.h"

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace SinterPacking;

namespace {

typedef std::set<std::pair<int, int> > PairSet;

double min_image_distance2(const std::vector<double> &x, int i, int j, const double L[3])
{
  double d2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    double d = x[3 * j + c] - x[3 * i + c];
    d -= L[c] * std::round(d / L[c]);
    d2 += d * d;
  }
  return d2;
}

PairSet brute_force(const std::vector<double> &x, const std::vector<double> &r, const double L[3], double s,
                    double skin)
{
  PairSet found;
  const int n = static_cast<int>(r.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double cut = s * (r[i] + r[j]) + skin;
      if (min_image_distance2(x, i, j, L) < cut * cut) found.insert(std::make_pair(i, j));
    }
  return found;
}

void random_spheres(int n, double spread, const double L[3], unsigned seed, std::vector<double> &x,
                    std::vector<double> &r)
{
  std::mt19937 g(seed);
  std::lognormal_distribution<double> size(0.0, spread);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  r.resize(n);
  x.resize(3 * n);
  for (int a = 0; a < n; ++a) {
    r[a] = std::min(size(g), 3.0);
    for (int c = 0; c < 3; ++c) x[3 * a + c] = unit(g) * L[c] - (c == 0 ? 0.1 * L[c] : 0.0);   // some outside
  }
}

void check_list(int n, double spread, const double L[3], double s, double skin, unsigned seed)
{
  std::vector<double> x, r;
  random_spheres(n, spread, L, seed, x, r);
  detail::PairList list;
  list.build(x, r, L, s, skin);   // wraps x into the box
  PairSet got;
  bool images_ok = true;
  for (const detail::Pair &p : list.pairs) {
    got.insert(std::make_pair(std::min(p.i, p.j), std::max(p.i, p.j)));
    double d[3];
    const double d2 = detail::separation2(x, p, L, d);
    images_ok = images_ok && check::close(d2, min_image_distance2(x, p.i, p.j, L), 1e-12, 1e-12);
  }
  const PairSet want = brute_force(x, r, L, s, skin);
  CHECK(got.size() == list.pairs.size());   // each pair once
  CHECK(got == want);
  CHECK(images_ok);
  CHECK(!want.empty());
}

}  // namespace

int main()
{
  // a box of many cells: the stencil stays inside the grid, images from the cells' offsets
  const double big[3] = {30.0, 24.0, 36.0};
  check_list(1500, 0.5, big, 1.2, 0.6, 1);
  check_list(1500, 0.1, big, 0.9, 2.5, 2);
  // a box of few cells: the stencil spans every cell, images by the minimum image
  const double small[3] = {9.0, 11.0, 8.0};
  check_list(200, 0.1, small, 1.0, 0.5, 3);

  // the order by place is a permutation
  {
    std::vector<double> x, r;
    random_spheres(500, 0.3, big, 4, x, r);
    std::vector<int> order = spatial_order(500, x.data(), big, 3.0);
    std::sort(order.begin(), order.end());
    bool permutation = true;
    for (int k = 0; k < 500; ++k) permutation = permutation && order[k] == k;
    CHECK(permutation);
  }

  // a packing of 300 spheres of two sizes: jammed, no overlap at s_in by a brute-force pass, and
  // the outer and inner factors within the meeting tolerance
  {
    const int n = 300;
    std::vector<double> r(n), x(3 * n);
    double volume = 0.0;
    for (int a = 0; a < n; ++a) {
      r[a] = a % 3 == 0 ? 1.4 : 1.0;
      volume += 4.0 / 3.0 * M_PI * r[a] * r[a] * r[a];
    }
    const double edge = std::cbrt(volume / 0.3), L[3] = {edge, edge, edge};
    std::mt19937 g(5);
    std::uniform_real_distribution<double> unit(0.0, edge);
    for (double &xi : x) xi = unit(g);
    const PackingSettings settings{100000, 1e-4, 0.9, 0.02};
    PackingState state;
    const std::string e = force_biased_packing(x, r, L, std::cbrt(0.85 / 0.3), settings, state);
    CHECK(e.empty());
    CHECK(state.jammed && state.iterations < settings.max_iterations && state.stages > 0);
    CHECK(state.s_in <= state.s_out && state.s_out - state.s_in < 1e-4 * state.s_in);
    double worst = -1e300;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        worst = std::max(worst, state.s_in * (r[i] + r[j]) - std::sqrt(min_image_distance2(x, i, j, L)));
    CHECK(worst <= 1e-9);
    CHECK(worst >= -1e-9);   // s_in is the largest factor without overlap: the closest pair touches
    const double phi = 0.3 * state.s_in * state.s_in * state.s_in;
    CHECK(phi > 0.60 && phi < 0.70);
    bool inside = true;
    for (int k = 0; k < 3 * n; ++k) inside = inside && x[k] >= 0.0 && x[k] < edge;
    CHECK(inside);
  }

  // errors: too few spheres, spheres that reach half the box, a bad radius
  {
    const double L[3] = {10.0, 10.0, 10.0};
    const PackingSettings settings{10, 1e-4, 0.9, 0.02};
    PackingState state;
    std::vector<double> x(3, 1.0), r(1, 1.0);
    CHECK(!force_biased_packing(x, r, L, 1.0, settings, state).empty());
    x.assign(6, 1.0);
    r.assign(2, 3.0);
    CHECK(!force_biased_packing(x, r, L, 1.0, settings, state).empty());
    r[1] = -1.0;
    CHECK(!force_biased_packing(x, r, L, 0.1, settings, state).empty());
  }
  return check::report("test_force_biased_packing");
}
