/* ----------------------------------------------------------------------
   liggghts-sinter: dense random packing of polydisperse spheres in a periodic box by the
   force-biased algorithm (Jodrey & Tory 1985; Moscinski & Bargiel 1989; Bezrukov, Bargiel &
   Stoyan 2002), relaxed by FIRE (Bitzek et al. 2006). Plain C++, no LIGGGHTS types: called from
   Python (liggghts_sinter.specimen.force_biased) through c_api/force_biased_packing.cpp.

   Each sphere has an outer radius s_out r_i (a common factor that shrinks) and an inner one
   s_in r_i, s_in = min d_ij / (r_i + r_j), the largest factor without overlap. Overlapping outer
   spheres push each other apart along their centre line with the force k_ij h_ij (h_ij the overlap,
   k_ij = r_i r_j / (r_i + r_j)) with masses r_i: every pair has the same k / m, so one FIRE step
   suits all sizes. Once relaxed (r.m.s. net force on touching spheres / mean contact force below
   force_tolerance) s_out shrinks by contraction x the mean relative overlap (+ tolerance). Jammed:
   (s_out - s_in) / s_in < tolerance. Lengths are in median radii (the caller scales).
------------------------------------------------------------------------- */

#ifndef SINTER_FORCE_BIASED_PACKING_H
#define SINTER_FORCE_BIASED_PACKING_H

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace SinterPacking {

// algorithm constants, lengths in median radii
const long STAGE_ITERATIONS = 3000;   // pushes per stage at most: the contraction goes on unrelaxed after that
const double GROWTH = 1.02;           // s_out factor when the start proves to be below the jam
const double FIRE_DT0 = 0.1, FIRE_DTMAX = 0.5, FIRE_INC = 1.1, FIRE_DEC = 0.5, FIRE_ALPHA0 = 0.1,
             FIRE_FALPHA = 0.99;
const int FIRE_NMIN = 5;
const double MAX_MOVE = 0.1;          // largest step of a sphere per push
// Verlet lists: the outer one built by cells, rebuilt when a sphere has moved (SKIN_OUTER - SKIN_INNER) / 2;
// the inner one selected from it, reselected when a sphere has moved SKIN_INNER / 2
const double SKIN_OUTER = 2.5, SKIN_INNER = 0.4;

struct PackingSettings {
  long max_iterations;
  double tolerance;        // jammed: (s_out - s_in) / s_in below this
  double contraction;      // s_out shrinks by this x the mean relative overlap per relaxed stage
  double force_tolerance;  // relaxed: r.m.s. net force on touching spheres / mean contact force
};

struct PackingState {
  double s_out = 0.0, s_in = 0.0;
  bool jammed = false;
  long iterations = 0, stages = 0, builds = 0;
};

// called after each stage: (stage, iterations, s_out, s_in, residual)
typedef void (*StageCallback)(long, long, double, double, double);

namespace detail {

// 12 bytes: the push streams the whole list
struct Pair {
  int i, j;
  signed char image[3];   // periodic image of j nearest i at the build, in box lengths
};

// d = x_j - x_i + image L, its length squared
inline double separation2(const std::vector<double> &x, const Pair &p, const double L[3], double d[3])
{
  for (int c = 0; c < 3; ++c) d[c] = x[3 * p.j + c] - x[3 * p.i + c] + p.image[c] * L[c];
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

inline double wrap(double x, double L)
{
  double w = x - L * std::floor(x / L);
  return (w >= L || w < 0.0) ? 0.0 : w;   // floor of a tiny negative can round to L
}

inline int minimum_image(double d, double L) { return -static_cast<int>(std::floor(d / L + 0.5)); }

// Verlet list of the pairs with |d| < s (r_i + r_j) + skin, by cells; each pair is found from its
// larger sphere (ties by index), which searches s 2 r_i + skin: small spheres search a short reach.
class PairList {
 public:
  std::vector<Pair> pairs;
  std::vector<double> x_built;

  void build(std::vector<double> &x, const std::vector<double> &r, const double L[3], double s, double skin)
  {
    const int n = static_cast<int>(r.size());
    for (int a = 0; a < 3 * n; ++a) x[a] = wrap(x[a], L[a % 3]);
    x_built = x;
    const double cell_target = 2.0 * s + skin;   // the reach of a median sphere
    int nc[3];
    double h[3];
    for (int c = 0; c < 3; ++c) {
      nc[c] = std::max(1, std::min(static_cast<int>(L[c] / cell_target), 256));
      h[c] = L[c] / nc[c];
    }
    const int ncells = nc[0] * nc[1] * nc[2];
    std::vector<int> cell_of(n), start(ncells + 1, 0), members(n);
    for (int a = 0; a < n; ++a) {
      int q[3];
      for (int c = 0; c < 3; ++c) q[c] = std::min(static_cast<int>(x[3 * a + c] / h[c]), nc[c] - 1);
      cell_of[a] = (q[0] * nc[1] + q[1]) * nc[2] + q[2];
      ++start[cell_of[a] + 1];
    }
    for (int q = 0; q < ncells; ++q) start[q + 1] += start[q];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int a = 0; a < n; ++a) members[fill[cell_of[a]]++] = a;
    // each cell's members from the smallest sphere up (ties by index): a search stops at its own size
    auto smaller = [&r](int a, int b) { return r[a] < r[b] || (r[a] == r[b] && a < b); };
    for (int q = 0; q < ncells; ++q) std::sort(members.begin() + start[q], members.begin() + start[q + 1], smaller);

    pairs.clear();
    std::vector<int> span[3];
    std::vector<int> image[3];   // the cell's image, or UNKNOWN: by minimum image (all cells spanned)
    const int UNKNOWN = 2;
    for (int i = 0; i < n; ++i) {
      const double reach = 2.0 * s * r[i] + skin;
      const int home[3] = {cell_of[i] / (nc[1] * nc[2]), (cell_of[i] / nc[2]) % nc[1], cell_of[i] % nc[2]};
      for (int c = 0; c < 3; ++c) {   // the cells within reach, each once
        span[c].clear();
        image[c].clear();
        const int k = static_cast<int>(std::ceil(reach / h[c]));
        if (2 * k + 1 >= nc[c]) {
          for (int q = 0; q < nc[c]; ++q) span[c].push_back(q), image[c].push_back(UNKNOWN);
        } else {
          for (int o = -k; o <= k; ++o) {   // home + o off the grid: j's image across the box
            const int q = home[c] + o;
            span[c].push_back((q + nc[c]) % nc[c]);
            image[c].push_back(q < 0 ? -1 : q >= nc[c] ? 1 : 0);
          }
        }
      }
      for (size_t a = 0; a < span[0].size(); ++a)
        for (size_t b = 0; b < span[1].size(); ++b)
          for (size_t e = 0; e < span[2].size(); ++e) {
            const int q = (span[0][a] * nc[1] + span[1][b]) * nc[2] + span[2][e];
            const int cell_image[3] = {image[0][a], image[1][b], image[2][e]};
            for (int m = start[q]; m < start[q + 1]; ++m) {
              const int j = members[m];
              if (!smaller(j, i)) break;
              Pair p{i, j, {0, 0, 0}};
              for (int c = 0; c < 3; ++c)
                p.image[c] = static_cast<signed char>(
                    cell_image[c] == UNKNOWN ? minimum_image(x[3 * j + c] - x[3 * i + c], L[c]) : cell_image[c]);
              double d[3];
              const double cut = s * (r[i] + r[j]) + skin;
              if (separation2(x, p, L, d) < cut * cut) pairs.push_back(p);
            }
          }
    }
  }

  // the pairs of `outer` with |d| < s (r_i + r_j) + skin now
  void select(const PairList &outer, const std::vector<double> &x, const std::vector<double> &r, const double L[3],
              double s, double skin)
  {
    x_built = x;
    pairs.clear();
    double d[3];
    for (const Pair &p : outer.pairs) {
      const double cut = s * (r[p.i] + r[p.j]) + skin;
      if (separation2(x, p, L, d) < cut * cut) pairs.push_back(p);
    }
  }

  // the largest displacement since the build, squared
  double moved2(const std::vector<double> &x) const
  {
    double worst = 0.0;
    for (size_t a = 0; a < x.size(); a += 3) {
      const double dx = x[a] - x_built[a], dy = x[a + 1] - x_built[a + 1], dz = x[a + 2] - x_built[a + 2];
      worst = std::max(worst, dx * dx + dy * dy + dz * dz);
    }
    return worst;
  }
};

}  // namespace detail

// The spheres (x: n x 3 in the box L) ordered by cells of edge `cell` (rows along z): neighbours
// near in memory
inline std::vector<int> spatial_order(int n, const double *x, const double L[3], double cell)
{
  int nc[3];
  for (int c = 0; c < 3; ++c) nc[c] = std::max(1, std::min(static_cast<int>(L[c] / cell), 1024));
  std::vector<long> key(n);
  for (int a = 0; a < n; ++a) {
    long q = 0;
    for (int c = 0; c < 3; ++c)
      q = q * nc[c] + std::min(static_cast<long>(detail::wrap(x[3 * a + c], L[c]) / L[c] * nc[c]), nc[c] - 1L);
    key[a] = q;
  }
  std::vector<int> order(n);
  for (int a = 0; a < n; ++a) order[a] = a;
  std::stable_sort(order.begin(), order.end(), [&key](int a, int b) { return key[a] < key[b]; });
  return order;
}

namespace detail {

// force_biased_packing on spheres already in their spatial order
inline std::string pack_in_order(std::vector<double> &x, const std::vector<double> &r, const double L[3],
                                 double s_out_start, const PackingSettings &settings, PackingState &state,
                                 StageCallback progress)
{
  const int n = static_cast<int>(r.size());
  double top[2] = {0.0, 0.0};
  for (double ri : r) {
    if (!(ri > 0.0) || !std::isfinite(ri)) return "radii must be positive and finite";
    if (ri > top[0]) top[1] = top[0], top[0] = ri;
    else if (ri > top[1]) top[1] = ri;
  }
  const double Lmin = std::min(L[0], std::min(L[1], L[2]));
  // skin for the minimum image: every listed pair nearer than half the shortest box length
  auto skin_at = [&](double s) { return std::min(SKIN_OUTER, 0.9 * (0.5 * Lmin - s * (top[0] + top[1]))); };
  if (!(s_out_start > 0.0) || skin_at(s_out_start) <= 0.0)
    return "the two largest spheres at the starting packing fraction reach half the shortest box length";

  detail::PairList outer, list;
  std::vector<double> v(3 * n, 0.0), F(3 * n), a(3 * n);
  std::vector<char> touching(n);
  double s_out = s_out_start, s_in = 0.0, dt = FIRE_DT0, alpha = FIRE_ALPHA0, skin = skin_at(s_out);
  long stage_pushes = 0, it = 0;
  int n_positive = 0;
  bool built = false, contracted = false;
  state = PackingState();
  for (it = 1; it <= settings.max_iterations; ++it) {
    double skin_inner = std::min(SKIN_INNER, 0.5 * skin);
    if (!built || outer.moved2(x) > 0.25 * (skin - skin_inner) * (skin - skin_inner)) {
      skin = skin_at(s_out);
      if (skin <= 0.0) return "the two largest spheres reach half the shortest box length";
      skin_inner = std::min(SKIN_INNER, 0.5 * skin);
      outer.build(x, r, L, s_out, skin);
      list.select(outer, x, r, L, s_out, skin_inner);
      built = true;
      ++state.builds;
    } else if (list.moved2(x) > 0.25 * skin_inner * skin_inner) {
      list.select(outer, x, r, L, s_out, skin_inner);
    }
    // distances, s_in (pairs off the list are farther than s_out (r_i + r_j): exact below s_out),
    // the overlaps' forces
    std::fill(F.begin(), F.end(), 0.0);
    std::fill(touching.begin(), touching.end(), 0);
    double ratio_min = s_out, sum_fc = 0.0, sum_rel = 0.0;
    long n_over = 0;
    for (const detail::Pair &p : list.pairs) {
      double d[3];
      const double rs = r[p.i] + r[p.j], contact = s_out * rs, d2 = detail::separation2(x, p, L, d);
      if (d2 >= contact * contact) continue;   // apart: no force, and its ratio is not below s_out
      const double dist = std::sqrt(d2);
      ratio_min = std::min(ratio_min, dist / rs);
      const double h = contact - dist, fc = r[p.i] * r[p.j] / rs * h, f = fc / dist;
      for (int c = 0; c < 3; ++c) {
        F[3 * p.j + c] += f * d[c];
        F[3 * p.i + c] -= f * d[c];
      }
      touching[p.i] = touching[p.j] = 1;
      sum_fc += fc;
      sum_rel += h / contact;
      ++n_over;
    }
    s_in = ratio_min;
    if (s_out - s_in < settings.tolerance * s_in || n_over == 0) {
      if (contracted) {
        state.jammed = true;
        break;
      }
      s_out *= GROWTH;   // relaxed apart before any contraction: below the jam
      built = false;
      std::fill(v.begin(), v.end(), 0.0);
      continue;
    }
    double f2 = 0.0;
    long n_touching = 0;
    for (int b = 0; b < n; ++b)
      if (touching[b]) {
        f2 += F[3 * b] * F[3 * b] + F[3 * b + 1] * F[3 * b + 1] + F[3 * b + 2] * F[3 * b + 2];
        ++n_touching;
      }
    const double residual = std::sqrt(f2 / n_touching) / (sum_fc / n_over);
    ++stage_pushes;
    if (residual < settings.force_tolerance || stage_pushes >= STAGE_ITERATIONS) {
      // + tolerance: near the jam the mean overlap vanishes; a step of the meeting tolerance below
      // it lets the outer spheres relax apart, where they meet the inner ones
      s_out *= 1.0 - settings.contraction * sum_rel / n_over - settings.tolerance;
      ++state.stages;
      stage_pushes = 0;
      contracted = true;
      if (progress) progress(state.stages, it, s_out, s_in, residual);
      std::fill(v.begin(), v.end(), 0.0);
      alpha = FIRE_ALPHA0;
      n_positive = 0;
      continue;
    }
    // FIRE: downhill, steer the velocity along the force and speed up; uphill, stop and slow down
    double power = 0.0, mv2 = 0.0, ma2 = 0.0;
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < 3; ++c) {
        const int k = 3 * b + c;
        a[k] = F[k] / r[b];
        power += F[k] * v[k];
        mv2 += r[b] * v[k] * v[k];
        ma2 += r[b] * a[k] * a[k];
      }
    if (power > 0.0) {
      const double steer = ma2 > 0.0 ? alpha * std::sqrt(mv2 / ma2) : 0.0;
      for (int k = 0; k < 3 * n; ++k) v[k] = (1.0 - alpha) * v[k] + steer * a[k];
      if (++n_positive > FIRE_NMIN) dt = std::min(dt * FIRE_INC, FIRE_DTMAX), alpha *= FIRE_FALPHA;
    } else {
      std::fill(v.begin(), v.end(), 0.0);
      dt *= FIRE_DEC;
      alpha = FIRE_ALPHA0;
      n_positive = 0;
    }
    double largest = 0.0;
    for (int k = 0; k < 3 * n; ++k) {
      v[k] += a[k] * dt;
      largest = std::max(largest, std::fabs(v[k] * dt));
    }
    const double cap = largest > MAX_MOVE ? MAX_MOVE / largest : 1.0;
    for (int k = 0; k < 3 * n; ++k) x[k] += cap * v[k] * dt;
  }
  state.iterations = std::min(it, settings.max_iterations);
  // s_in afresh: after the last push (the cap) the list's value is one step old
  list.build(x, r, L, s_out, 0.0);
  s_in = s_out;
  double d[3];
  for (const detail::Pair &p : list.pairs)
    s_in = std::min(s_in, std::sqrt(detail::separation2(x, p, L, d)) / (r[p.i] + r[p.j]));
  state.s_out = s_out;
  state.s_in = s_in;
  return "";
}

}  // namespace detail

// Packs the n spheres of radii r (median 1) from x (n x 3, in/out) in the periodic box L, from the
// outer factor s_out_start, for at most settings.max_iterations pushes. Returns "" or an error (x
// then unchanged). The spheres are moved in the order of their place (spatial_order): pairs of
// neighbours are then near in memory, which a large specimen needs.
inline std::string force_biased_packing(std::vector<double> &x, const std::vector<double> &r, const double L[3],
                                        double s_out_start, const PackingSettings &settings, PackingState &state,
                                        StageCallback progress = nullptr)
{
  const int n = static_cast<int>(r.size());
  if (n < 2 || x.size() != 3 * r.size()) return "need at least 2 spheres and 3 coordinates each";
  const std::vector<int> order = spatial_order(n, x.data(), L, 2.0 * s_out_start);
  std::vector<double> xs(3 * r.size()), rs(r.size());
  for (int k = 0; k < n; ++k) {
    rs[k] = r[order[k]];
    for (int c = 0; c < 3; ++c) xs[3 * k + c] = x[3 * order[k] + c];
  }
  const std::string e = detail::pack_in_order(xs, rs, L, s_out_start, settings, state, progress);
  if (!e.empty()) return e;
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) x[3 * order[k] + c] = xs[3 * k + c];
  return "";
}

}  // namespace SinterPacking

#endif
