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
   `max_strain_step`, down to the smallest step (a change that persists there is instantaneous).
   Final stage: above the closure density the neck mobility falls to 0 at rho = 1 (pore_closure.h,
   A73), and the strain stops at rho = 1 (a dense body takes the rest of the load). Start of sintering: a contact's spring takes the driving force into its overlap, not into
   the strain (sintering_onset.h, A74). Every run is bounded: at most MAX_STEPS steps, else an
   error naming the time and each pair's state.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_UNIT_CELL_MODEL_H
#define LIGGGHTS_SINTER_UNIT_CELL_MODEL_H

#include "die_friction.h"
#include "grain_growth.h"
#include "piecewise_program.h"
#include "pore_closure.h"
#include "sinter_contact.h"
#include "sinter_law.h"
#include "sinter_pair_constants.h"
#include "sintering_onset.h"
#include "thermal_lag.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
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
  double closure_density;    // rho_c of the final stage (A73)
  UnitCellSystem() : particle_volume(0.0), green_density(0.0), green_coordination(0.0),
                     closure_density(DEFAULT_CLOSURE_DENSITY) {}
};

// the bound of a run: steps (accepted or not) before it stops with an error naming its state
const long MAX_STEPS = 400000;
// the smallest step relative to the process time (1 + t): a change that persists at it is instantaneous
const double MIN_STEP_RELATIVE = 1e-9;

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
    if (*check_closure_density(sys_.closure_density)) return check_closure_density(sys_.closure_density);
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
    long steps = 0;
    while (next_sample < times.size() && times[next_sample] <= s.t) out.push_back(sample(s, T_program)), ++next_sample;
    for (size_t k = 0; k < stops.size() && next_sample < times.size(); ++k) {
      while (s.t < stops[k]) {
        const double h_min = MIN_STEP_RELATIVE * (1.0 + s.t);
        double h = std::min(ctl_.max_step, stops[k] - s.t);
        for (;;) {
          if (++steps > MAX_STEPS) return stuck(s, T_program, steps);
          State trial = s;
          // a change that persists down to the smallest step is instantaneous (the elastic response
          // to a new load, Eq. 12): taken as it is
          const bool smallest = h <= h_min;
          if (smallest) h = std::min(h_min, stops[k] - s.t);
          const int ok = step(trial, h, T_program, p_program, smallest);
          if (ok == 0) {
            if (stops[k] - trial.t < h_min) trial.t = stops[k];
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

  // the error of a run that hit MAX_STEPS: where it was and what each pair was doing
  std::string stuck(const State &s, const PiecewiseLinearProgram &T_program, long steps) const
  {
    char buf[256];
    snprintf(buf, sizeof(buf), "the run did not finish in %ld steps: stopped at t = %.6g s (furnace %.6g K, "
             "specimen %.6g K), rho %.6g;", steps - 1, s.t, T_program.value(s.t), s.T, density(s.eps));
    std::string m = buf;
    static const char *names[] = {"compaction", "sintering", "bond"};
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      const double *h = &s.h[k * N_HISTORY];
      const int st = contact_state(h);
      snprintf(buf, sizeof(buf), " pair %d-%d: %s, neck a/r_min %.4g, overlap/l %.4g;", p.code / 100, p.code % 100,
               st >= 0 && st <= 2 ? names[st] : "?", h[HIST_NECK] / min_radius(p.ri, p.rj), s.u[k] / (p.ri + p.rj));
      m += buf;
    }
    return m + " (the step controls max_step_s / max_neck_change / max_strain_step, or the inputs, are out of range)";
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
    // the final stage at the end of the step (implicit): no flow is left at full density (A73)
    const double closure = pore_closure_factor(density(eps), sys_.closure_density);
    double sum = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      const ContactGeometry g = geometry(p, overlap(s, k, eps, passive));
      double *h = &h_out[k * N_HISTORY];
      PairRates r = rates[k];
      r.mobility *= closure;
      // every step follows the last: a unit-cell contact never separates beyond the bond range
      if (!passive[k]) advance_contact(h, p.code, p.constants, r, cooling, g, dt, h[HIST_LAST_STEP] + 1.0);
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

  // w l F_s of pair k as it would start sintering at overlap u (Eq. 11 at the Eq. 12 neck, floored)
  double starting_drive(size_t k, double u) const
  {
    const UnitCellPair &p = sys_.pairs[k];
    const double rmin = min_radius(p.ri, p.rj);
    const double a0 = std::max(initial_neck(rmin, u), p.constants.neck_floor * rmin);
    return p.share * (p.ri + p.rj) * pair_driving_force(p.constants, effective_radius(p.ri, p.rj), a0);
  }

  // The contacts that start sintering take the driving force into their overlaps (A74): each
  // spring then carries lambda F_c + F_s / w, lambda chosen so that the balance at the step's
  // start holds at the present strain under the die's state after the start (lambda = 1 unless the
  // die lets go: the compaction forces are then those of the open die's balance).
  void start_without_strain(State &s, const std::vector<bool> &starting, bool die_held, double p0, double rho) const
  {
    const double weight = die_held ? 9.0 / 5.0 : 1.0;
    const double target = 6.0 * sys_.particle_volume * (die_held ? p0 : p0 / 3.0) / (coordination(rho) * rho);
    double others = 0.0, carried = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      const UnitCellPair &p = sys_.pairs[k];
      const ContactGeometry g = geometry(p, s.u[k]);
      const double *h = &s.h[k * N_HISTORY];
      double kn;
      const double F = contact_force(h, p.constants, g, kn);
      const double Fs = contact_state(h) == SINTERING ? pair_driving_force(p.constants, g.reff, h[HIST_NECK]) : 0.0;
      (starting[k] ? carried : others) += p.share * (p.ri + p.rj) * (weight * (F + Fs) - Fs);
    }
    const double lambda = carried > 0.0 ? std::max(0.0, (target - others) / carried) : 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      if (!starting[k]) continue;
      const UnitCellPair &p = sys_.pairs[k];
      const ContactGeometry g = geometry(p, s.u[k]);
      double kn;
      const double Fc = compaction_force(g, kn);
      s.u[k] = adhesive_overlap(p.constants, hertz_prefactor(p.E, g.reff), g.reff, g.rmin, s.u[k], lambda * Fc, weight);
    }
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
    const double janssen = janssen_pressure_factor(fx_.janssen_beta);
    const double p = p_program.value(t1) * janssen;
    const double rho = density(s.eps);
    const double Vc = 2.0 * sys_.particle_volume / (coordination(rho) * rho);   // V / N_c
    // contacts that start sintering this step, and their driving forces (die condition, A74)
    std::vector<bool> starting(sys_.pairs.size());
    double start_drive = 0.0;
    for (size_t k = 0; k < sys_.pairs.size(); ++k) {
      starting[k] = rates[k].sintering && contact_state(&s.h[k * N_HISTORY]) == COMPACTION;
      if (starting[k]) start_drive += starting_drive(k, s.u[k]);
    }
    const bool die_held = p > 0.0 && 3.0 * p * Vc >= 2.0 * (driving_sum(s) + start_drive);
    const double sigma = die_held ? p : p / 3.0;
    if (start_drive > 0.0) start_without_strain(s, starting, die_held, p_program.value(s.t) * janssen, rho);

    std::vector<double> h;
    const double eps1 = solve(s, dt, rates, passive, cooling, sigma, rho, die_held, h);
    if (!accept && std::fabs(eps1 - s.eps) > ctl_.max_strain_step) return 1;
    for (size_t k = 0; k < sys_.pairs.size() && !accept; ++k) {
      // a neck that starts this step is measured from the neck it starts with (Eq. 12, A1)
      const UnitCellPair &p = sys_.pairs[k];
      const int before = contact_state(&s.h[k * N_HISTORY]), after = contact_state(&h[k * N_HISTORY]);
      if (after == COMPACTION || (before != SINTERING && before != COMPACTION)) continue;
      const double rmin = min_radius(p.ri, p.rj), a_start = std::max(initial_neck(rmin, s.u[k]), p.constants.neck_floor * rmin);
      const double a0 = before == SINTERING ? s.h[k * N_HISTORY + HIST_NECK] : a_start;
      const double a1 = h[k * N_HISTORY + HIST_NECK];
      if (a0 > 0.0 && std::fabs(a1 - a0) > ctl_.max_neck_change * a0) return 1;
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
    // full density: a dense body carries whatever load the porous balance leaves (A73)
    const double eps_full = 1.0 - std::cbrt(sys_.green_density);
    double d = 1e-12, hi = lo, fhi = flo;
    for (int it = 0; it < 200; ++it) {
      hi = s.eps + dir * d;
      if (hi >= eps_full) hi = std::max(eps_full, s.eps);
      fhi = residual(s, hi, dt, rates, passive, cooling, sigma, rho, die_held, h);
      if (fhi == 0.0 || (hi == eps_full && fhi < 0.0)) return hi;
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
