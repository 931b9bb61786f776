/* ----------------------------------------------------------------------
   liggghts-sinter: the reduced (representative-contact) model of a sintering powder compact,
   on the plugin's own kernel: each type pair IJ has one representative contact whose life is
   advanced by the very functions the DEM runs (sinter_contact.h: advance_contact /
   contact_force; sinter_pair_constants.h: pair_rates) under the process schedule
   (piecewise_program.h) and the candidate effects (grain_growth.h, thermal_lag.h,
   die_friction.h). Plain C++, SI units; exposed to Python through sinter_kernel_c_api.cpp.

   Kinematics (affine, A53): every contact approaches with the same mean normal strain eps
   (overlap u_IJ = eps l_IJ, l_IJ = r_i + r_j, touching at the green density), and the volumetric
   strain is three times the mean normal strain: rho = rho_g / (1 - eps)^3.
   Statics (virial of an isotropic random packing, Helle, Easterling & Ashby, Acta Metall. 33
   (1985) 2163; Arzt, Acta Metall. 30 (1982) 1883): sum_c F_c l_c = 3 V sigma_m, so per contact
       sum_IJ w_IJ l_IJ F_IJ = 3 V sigma_m / N_c = 6 v_p sigma_m / (Z rho)
   (monosized: F = 4 pi R^2 sigma / (Z rho)), w_IJ the share of contacts, v_p the mean particle
   volume, Z the coordination. Averaging a normal contact force linear in the approach over
   isotropic contact normals under uniaxial strain (the die, A8, holding: x, y fixed) gives the
   same equation with the elastic/viscous part weighted 9/5 and sigma_m = p; with the die open
   (lateral stress would be tensile) sigma_m = p/3 (free uniaxial compression, weight 1). The die
   holds while 3 p V / N_c >= 2 sum w l F_s (lateral stress >= 0; derivation in docs, A53).
   Coordination (German, Powder Technol. 253 (2014) 368: Z = 2 + 11 rho^2), shifted to the
   system's green coordination: Z(rho) = Z_g + 11 (rho^2 - rho_g^2) (A54).
   Each step solves the force balance for eps at the end of the step with the kernel's implicit
   Maxwell step inside (monotone in eps: bracketing + Illinois regula falsi); the step is halved
   when a neck would change by more than `max_neck_change` (relative) or eps by more than
   `max_strain_step`.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_UNIT_CELL_MODEL_H
#define LIGGGHTS_SINTER_UNIT_CELL_MODEL_H

#include "die_friction.h"
#include "grain_growth.h"
#include "piecewise_program.h"
#include "sinter_contact.h"
#include "sinter_law.h"
#include "sinter_pair_constants.h"
#include "thermal_lag.h"
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace SinterLaw {

struct UnitCellPair {
  PairConstants constants;   // fold_constants of the pair's material constants
  double ri, rj;             // mean radii of the two types [m]
  double E;                  // Eq. (2) [Pa]
  double share;              // share of all contacts (sum 1)
  int code;                  // pair_code
};

struct UnitCellSystem {
  std::vector<UnitCellPair> pairs;
  double particle_volume;    // mean particle volume v_p [m^3]
  double green_density;      // rho_g, relative
  double green_coordination; // Z_g at rho_g
};

struct UnitCellEffects {
  bool grain_growth;
  GrainGrowth grain;
  double lag_time;           // thermal lag tau [s]; 0 = off
  double janssen_beta;       // die friction beta; 0 = off
  UnitCellEffects() : grain_growth(false), lag_time(0.0), janssen_beta(0.0) { grain.n = 3; grain.k0 = 0; grain.Q = 0; grain.G0 = 1e-6; grain.m = 1; }
};

struct UnitCellControl {
  double max_step;           // largest step [s]
  double max_neck_change;    // largest relative change of a neck per step
  double max_strain_step;    // largest change of eps per step
  UnitCellControl() : max_step(5.0), max_neck_change(0.02), max_strain_step(1e-3) {}
};

struct UnitCellSample { double t, T_furnace, T, rho, Z, G; };

class UnitCellModel {
public:
  UnitCellModel(const UnitCellSystem &s, const UnitCellEffects &e, const UnitCellControl &c)
    : sys_(s), fx_(e), ctl_(c) {}

  // "" when the system is usable, else the message naming the problem
  std::string check() const
  {
    if (sys_.pairs.empty()) return "the system has no type pairs";
    double sum = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      if (!(p.ri > 0.0 && p.rj > 0.0)) return "a pair radius is not > 0";
      if (!(p.E > 0.0)) return "a pair modulus is not > 0";
      if (!(p.share >= 0.0)) return "a contact share is < 0";
      sum += p.share;
    }
    if (std::fabs(sum - 1.0) > 1e-9) return "the contact shares do not sum to 1";
    if (!(sys_.particle_volume > 0.0)) return "the mean particle volume is not > 0";
    if (!(sys_.green_density > 0.0 && sys_.green_density < 1.0)) return "green_density must be in (0, 1)";
    if (!(sys_.green_coordination > 0.0)) return "the green coordination must be > 0";
    if (fx_.grain_growth) { const char *m = check_grain_growth(fx_.grain); if (*m) return m; }
    if (!(fx_.lag_time >= 0.0) || !std::isfinite(fx_.lag_time)) return "thermal_lag tau must be >= 0 s";
    if (!(fx_.janssen_beta >= 0.0) || !std::isfinite(fx_.janssen_beta)) return "die_friction beta must be >= 0";
    if (!(ctl_.max_step > 0.0 && ctl_.max_neck_change > 0.0 && ctl_.max_strain_step > 0.0)) return "step controls must be > 0";
    return "";
  }

  // Runs the schedule (T [K], p [Pa] programs in process time) and samples at `times` (sorted,
  // within [0, end]). Returns "" or the problem.
  std::string run(const PiecewiseLinearProgram &T_program, const PiecewiseLinearProgram &p_program,
                  const std::vector<double> &times, std::vector<UnitCellSample> &out)
  {
    const std::string bad = check();
    if (!bad.empty()) return bad;
    for (size_t k = 1; k < times.size(); ++k) if (times[k] < times[k - 1]) return "sample times must be sorted";
    State s = initial_state(T_program.value(0.0));
    std::vector<double> stops = breakpoints(T_program, p_program, times);
    out.clear();
    size_t next_sample = 0;
    while (next_sample < times.size() && times[next_sample] <= s.t) out.push_back(sample(s, T_program)), ++next_sample;
    for (size_t k = 0; k < stops.size() && next_sample < times.size(); ++k) {
      while (s.t < stops[k]) {
        double h = std::min(ctl_.max_step, stops[k] - s.t);
        for (int tries = 0;; ++tries) {
          State trial = s;
          // a change that persists down to a vanishing step is instantaneous (the elastic response
          // to a new load or a new neck, Eq. 12): taken as it is
          const int ok = step(trial, h, T_program, p_program, tries >= 40);
          if (ok == 0) {
            if (stops[k] - trial.t < 1e-9 * (1.0 + stops[k])) trial.t = stops[k];
            s = trial;
            break;
          }
          h *= 0.5;
        }
        if (!std::isfinite(s.eps) || s.eps >= 1.0) return "the densification diverged (strain not finite)";
      }
      while (next_sample < times.size() && times[next_sample] <= s.t + 1e-9 * (1.0 + s.t))
        out.push_back(sample(s, T_program)), ++next_sample;
    }
    while (next_sample < times.size()) out.push_back(sample(s, T_program)), ++next_sample;
    return "";
  }

  // Z(rho) (A54) and rho(eps) (A53)
  double coordination(double rho) const
  {
    return sys_.green_coordination + 11.0 * (rho * rho - sys_.green_density * sys_.green_density);
  }
  double density(double eps) const { const double c = 1.0 - eps; return sys_.green_density / (c * c * c); }

private:
  struct State {
    double t, eps, T, G;
    std::vector<double> u;   // overlap per pair [m]
    std::vector<double> h;   // N_HISTORY slots per pair
  };

  State initial_state(double T0) const
  {
    State s;
    s.t = 0.0;
    s.eps = 0.0;
    s.T = T0;
    s.G = fx_.grain.G0;
    s.u.assign(sys_.pairs.size(), 0.0);
    s.h.assign(sys_.pairs.size() * N_HISTORY, 0.0);
    return s;
  }

  UnitCellSample sample(const State &s, const PiecewiseLinearProgram &T_program) const
  {
    const double rho = density(s.eps);
    UnitCellSample x = {s.t, T_program.value(s.t), s.T, rho, coordination(rho), s.G};
    return x;
  }

  // every time the programs bend or a sample is due, sorted and unique
  static std::vector<double> breakpoints(const PiecewiseLinearProgram &a, const PiecewiseLinearProgram &b,
                                         const std::vector<double> &times)
  {
    std::vector<double> v(times);
    for (int k = 1; k <= a.n_segments(); ++k) v.push_back(a.segment_end_time(k));
    for (int k = 1; k <= b.n_segments(); ++k) v.push_back(b.segment_end_time(k));
    std::sort(v.begin(), v.end());
    std::vector<double> u;
    for (size_t k = 0; k < v.size(); ++k)
      if (v[k] > 0.0 && (u.empty() || v[k] > u.back() * (1.0 + 1e-12))) u.push_back(v[k]);
    return u;
  }

  static ContactGeometry geometry(const UnitCellPair &p, double u)
  {
    ContactGeometry g;
    g.reff = effective_radius(p.ri, p.rj);
    g.rmin = min_radius(p.ri, p.rj);
    g.u = u;
    g.E = p.E;
    return g;
  }

  // Overlap of pair k at mean strain eps: affine from the step's start, except a passive pair
  // (compaction contacts that do not sinter while another pair does: they rearrange with the
  // flowing matrix, A53), which keeps its overlap.
  double overlap(const State &s, size_t k, double eps, const std::vector<bool> &passive) const
  {
    return passive[k] ? s.u[k] : s.u[k] + (eps - s.eps) * (sys_.pairs[k].ri + sys_.pairs[k].rj);
  }

  // advances every pair's contact to strain eps over the step; returns the balance residual
  // sum w l (c F_el - F_s) - target and leaves the advanced histories in h_out
  double residual(const State &s, double eps, double dt, const std::vector<PairRates> &rates,
                  const std::vector<bool> &passive, bool cooling, double sigma, double rho, bool die_held,
                  std::vector<double> &h_out) const
  {
    h_out = s.h;
    const double weight = die_held ? 9.0 / 5.0 : 1.0;
    const double Z = coordination(rho);
    double sum = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      const ContactGeometry g = geometry(p, overlap(s, k, eps, passive));
      double *h = &h_out[k * N_HISTORY];
      // every step follows the last: a unit-cell contact never separates beyond the bond range
      if (!passive[k]) advance_contact(h, p.code, p.constants, rates[k], cooling, g, dt, h[HIST_LAST_STEP] + 1.0);
      double kn;
      const double F = contact_force(h, p.constants, g, kn);
      const double Fs = contact_state(h) == SINTERING ? pair_driving_force(p.constants, g.reff, h[HIST_NECK]) : 0.0;
      sum += p.share * (p.ri + p.rj) * (weight * (F + Fs) - Fs);
    }
    return sum - 6.0 * sys_.particle_volume * sigma / (Z * rho);
  }

  // sum w l F_s of the sintering contacts at the state (the die's holding condition)
  double driving_sum(const State &s) const
  {
    double sum = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      const double *h = &s.h[k * N_HISTORY];
      if (contact_state(h) == SINTERING)
        sum += p.share * (p.ri + p.rj) * pair_driving_force(p.constants, effective_radius(p.ri, p.rj), h[HIST_NECK]);
    }
    return sum;
  }

  // One step of length dt; 0 = done, 1 = too large (retry with a smaller step) unless `accept`.
  int step(State &s, double dt, const PiecewiseLinearProgram &T_program, const PiecewiseLinearProgram &p_program,
           bool accept) const
  {
    const double t1 = s.t + dt;
    const double Tf0 = T_program.value(s.t), Tf1 = T_program.value(t1);
    const double T0 = s.T;
    const double T1 = fx_.lag_time > 0.0 ? lagged_temperature(T0, Tf0, Tf1, dt, fx_.lag_time) : Tf1;
    double G1 = s.G, speedup = 1.0;
    if (fx_.grain_growth) {
      G1 = grow_grain(fx_.grain, s.G, T0, T1, dt);
      speedup = grain_mobility_factor(fx_.grain, G1);
    }
    const bool cooling = T_program.slope(s.t + 0.5 * dt) < 0.0;   // the furnace program (A13)
    std::vector<PairRates> rates(sys_.pairs.size());
    bool any_sintering = false;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      rates[k] = pair_rates(sys_.pairs[k].constants, T1, cooling, speedup);
      any_sintering = any_sintering || rates[k].sintering;
    }
    std::vector<bool> passive(sys_.pairs.size());
    for (size_t k = 0; k < sys_.pairs.size(); ++k)
      passive[k] = any_sintering && !rates[k].sintering && contact_state(&s.h[k * N_HISTORY]) == COMPACTION;
    const double p = p_program.value(t1) * janssen_pressure_factor(fx_.janssen_beta);
    const double rho = density(s.eps);
    const double Vc = 2.0 * sys_.particle_volume / (coordination(rho) * rho);   // V / N_c
    const bool die_held = p > 0.0 && 3.0 * p * Vc >= 2.0 * driving_sum(s);
    const double sigma = die_held ? p : p / 3.0;

    std::vector<double> h;
    const double eps1 = solve(s, dt, rates, passive, cooling, sigma, rho, die_held, h);
    if (!accept && std::fabs(eps1 - s.eps) > ctl_.max_strain_step) return 1;
    for (size_t k = 0; k < sys_.pairs.size() && !accept; ++k) {
      const double a0 = s.h[k * N_HISTORY + HIST_NECK], a1 = h[k * N_HISTORY + HIST_NECK];
      if (contact_state(&s.h[k * N_HISTORY]) == SINTERING && a0 > 0.0 && std::fabs(a1 - a0) > ctl_.max_neck_change * a0) return 1;
    }
    for (size_t k = 0; k < sys_.pairs.size(); ++k) s.u[k] = overlap(s, k, eps1, passive);
    s.t = t1;
    s.eps = eps1;
    s.T = T1;
    s.G = G1;
    s.h = h;
    return 0;
  }

  // eps at the end of the step that balances the stress (residual monotone increasing in eps)
  double solve(const State &s, double dt, const std::vector<PairRates> &rates, const std::vector<bool> &passive,
               bool cooling, double sigma, double rho, bool die_held, std::vector<double> &h) const
  {
    double lo = s.eps, flo = residual(s, lo, dt, rates, passive, cooling, sigma, rho, die_held, h);
    if (flo == 0.0) return lo;
    const double dir = flo > 0.0 ? -1.0 : 1.0;   // too much repulsion: open up
    double d = 1e-12, hi = lo, fhi = flo;
    for (int it = 0; it < 200; ++it) {
      hi = s.eps + dir * d;
      fhi = residual(s, hi, dt, rates, passive, cooling, sigma, rho, die_held, h);
      if (fhi == 0.0) return hi;
      if ((fhi > 0.0) != (flo > 0.0)) break;
      lo = hi;
      flo = fhi;
      d *= 4.0;
      if (d > 0.5) return hi;   // no balance within half the contact length: the caller rejects it
    }
    // Illinois regula falsi on [lo, hi]
    int side = 0;
    for (int it = 0; it < 200; ++it) {
      const double x = (lo * fhi - hi * flo) / (fhi - flo);
      const double fx = residual(s, x, dt, rates, passive, cooling, sigma, rho, die_held, h);
      if (fx == 0.0 || std::fabs(hi - lo) < 1e-15) return x;
      if ((fx > 0.0) == (fhi > 0.0)) {
        hi = x; fhi = fx;
        if (side == -1) flo *= 0.5;
        side = -1;
      } else {
        lo = x; flo = fx;
        if (side == 1) fhi *= 0.5;
        side = 1;
      }
      if (std::fabs(hi - lo) <= 1e-14 * (1e-6 + std::fabs(x))) {
        const double xm = 0.5 * (lo + hi);
        residual(s, xm, dt, rates, passive, cooling, sigma, rho, die_held, h);
        return xm;
      }
    }
    const double xm = 0.5 * (lo + hi);
    residual(s, xm, dt, rates, passive, cooling, sigma, rho, die_held, h);
    return xm;
  }

  UnitCellSystem sys_;
  UnitCellEffects fx_;
  UnitCellControl ctl_;
};

}  // namespace SinterLaw

#endif
