/* ----------------------------------------------------------------------
   liggghts-sinter: a prescribed piecewise-linear process program X(t): the
   uniform temperature T(t) (Section 2: "the temperature evolution in the
   whole specimen is prescribed") and the punch pressure p(t). Plain C++, no
   LIGGGHTS types. SI units: s and the quantity's unit (K, Pa).

   Built from segments appended to a start value:
     ramp_rate(X_end, rate)     ramp at |rate| per s to X_end
     ramp_time(X_end, duration) ramp to X_end in `duration` s
     hold(duration)             constant X for `duration` s
   or from breakpoints (t_k, X_k) with strictly increasing t_k. After the last
   breakpoint X stays at its last value. Segment k (1-based) spans
   [t_{k-1}, t_k); `segment(t)` is n_segments()+1 past the end.
   Errors are returned as text (empty string = fine), for the caller to raise.
   ProcessClock maps simulated time to process time (time scaling, A28-A29, A65, A70).
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PIECEWISE_PROGRAM_H
#define LIGGGHTS_SINTER_PIECEWISE_PROGRAM_H

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace SinterLaw {

class PiecewiseLinearProgram {
public:
  // quantity/unit name the values in messages; values must be > 0 (strictly_positive) or >= 0,
  // and <= max_value (input_bounds.h)
  PiecewiseLinearProgram(const char *quantity, const char *unit, bool strictly_positive, double max_value)
    : quantity_(quantity), unit_(unit), strictly_positive_(strictly_positive), max_value_(max_value) {}

  std::string start(double x0)
  {
    times_.assign(1, 0.0);
    values_.assign(1, x0);
    return check_value(x0, "start");
  }

  std::string ramp_rate(double x_end, double rate)
  {
    if (times_.empty()) return no_start();
    if (!(rate > 0.0) || !std::isfinite(rate)) return say2("ramp", ("rate must be > 0 " + unit_ + "/s, got %g").c_str(), rate);
    if (x_end == values_.back()) return say2("ramp", ("already at %g " + unit_ + " (use hold)").c_str(), x_end);
    return append(std::fabs(x_end - values_.back()) / rate, x_end, "ramp");
  }

  std::string ramp_time(double x_end, double duration) { return append(duration, x_end, "ramp"); }

  std::string hold(double duration) { return times_.empty() ? no_start() : append(duration, values_.back(), "hold"); }

  // breakpoint form; t must increase strictly
  std::string add_point(double t, double x)
  {
    if (times_.empty()) {
      if (t != 0.0) return say("the first breakpoint must be at time 0, got %g s", t);
      return start(x);
    }
    return append(t - times_.back(), x, "breakpoint");
  }

  std::string finish() const
  {
    if (times_.size() < 2) return "empty " + quantity_ + " program: give at least one ramp or hold segment";
    return "";
  }

  int n_segments() const { return static_cast<int>(times_.size()) - 1; }
  double end_time() const { return times_.back(); }
  double max_value() const { double m = values_[0]; for (size_t k = 1; k < values_.size(); ++k) if (values_[k] > m) m = values_[k]; return m; }
  double min_value() const { double m = values_[0]; for (size_t k = 1; k < values_.size(); ++k) if (values_[k] < m) m = values_[k]; return m; }
  // start/end time and value of segment k (1-based): the schedule's stages (ProcessClock)
  double segment_start_time(int k) const { return times_[k - 1]; }
  double segment_end_time(int k) const { return times_[k]; }
  double segment_start_value(int k) const { return values_[k - 1]; }
  double segment_end_value(int k) const { return values_[k]; }

  // 1-based segment containing t (n_segments()+1 after the end)
  int segment(double t) const
  {
    int k = 1;
    while (k < static_cast<int>(times_.size()) && t >= times_[k]) ++k;
    return k;
  }

  double value(double t) const
  {
    const int k = segment(t);
    if (k > n_segments()) return values_.back();
    const double t0 = times_[k - 1], t1 = times_[k];
    const double w = (t - t0) / (t1 - t0);
    return w <= 0.0 ? values_[k - 1] : values_[k - 1] + w * (values_[k] - values_[k - 1]);
  }

  // dT/dt of the segment containing t (0 after the end)
  double slope(double t) const
  {
    const int k = segment(t);
    if (k > n_segments()) return 0.0;
    return (values_[k] - values_[k - 1]) / (times_[k] - times_[k - 1]);
  }

private:
  std::string append(double duration, double x_end, const char *what)
  {
    if (times_.empty()) return no_start();
    if (!(duration > 0.0) || !std::isfinite(duration))
      return say2(what, "time must increase: segment duration %g s is not > 0", duration);
    std::string e = check_value(x_end, what);
    if (!e.empty()) return e;
    times_.push_back(times_.back() + duration);
    values_.push_back(x_end);
    return "";
  }

  std::string no_start() const { return "the " + quantity_ + " program must begin with 'start VALUE'"; }

  std::string check_value(double v, const char *what) const
  {
    const bool ok = std::isfinite(v) && (strictly_positive_ ? v > 0.0 : v >= 0.0);
    if (!ok) return say2(what, (quantity_ + (strictly_positive_ ? " must be > 0 " : " must be >= 0 ") + unit_ +
                               ", got %g " + unit_).c_str(), v);
    if (v > max_value_)
      return say2(what, (quantity_ + " must be <= " + say("%g", max_value_) + " " + unit_ + ", got %g " + unit_).c_str(), v);
    return "";
  }

  static std::string say(const char *fmt, double v)
  {
    char buf[256];
    snprintf(buf, sizeof(buf), fmt, v);
    return buf;
  }
  static std::string say2(const char *what, const char *fmt, double v)
  {
    return std::string(what) + ": " + say(fmt, v);
  }

  std::string quantity_, unit_;
  bool strictly_positive_;
  double max_value_;
  std::vector<double> times_, values_;
};

// Program time of a fix that follows a program: t = t_base + (step - step_base) dt, exact
// multiples of dt. At a run's start the base moves only where the formula would not continue the
// time there is (dt changed, reset_timestep, a restart of a run that had moved it): a run resumed
// from a restart then computes its times from the base of the run that wrote it (0, 0), to the
// last bit (A67; the adaptive scale's decisions read them, A70).
struct ProgramClock {
  double t, t_base;
  long long step_base;
  ProgramClock() : t(0.0), t_base(0.0), step_base(0) {}
  void continue_at(long long step, double dt)
  {
    const bool continues = step >= step_base && std::fabs(t_base + (step - step_base) * dt - t) <= 1e-9 * dt;
    if (!continues) { t_base = t; step_base = step; }
  }
  double advance(long long step, double dt) { return t = t_base + (step - step_base) * dt; }
};


// Simulated time tau -> process time t of a temperature schedule (A28, A29, A65): t advances `base`
// process seconds per simulated second, `cold` in the segments with no time-dependent physics:
// heating ramps at or below T_on (the lowest activation temperature; none sinters) and cooling
// ramps (every contact is elastic, A13), and `hot` where contacts sinter: heating ramps above T_on
// and holds at or above T_on (the densification is viscous there, A65). Holds below T_on run at
// `base` (the pressure program loads and unloads in them). A heating ramp across T_on is split
// there into a cold and a hot piece of the same stage. Stage k = segment k of the schedule as
// written; n_stages()+1 after the end.
class ProcessClock {
public:
  ProcessClock() : identity_(true), n_stages_(0) {}

  // from a finished program (>= 1 segment); no T_on (T_on <= 0): every segment at `base`
  void build(const PiecewiseLinearProgram &program, double base, double cold, double T_on, double hot)
  {
    pieces_.clear();
    identity_ = base == 1.0 && cold == 1.0 && hot == 1.0;   // unscaled: process time = simulated time, exactly
    double tau = 0.0;
    bool sintered = false;   // a hot piece came before: the holds below T_on after it keep their scale
    for (int k = 1; k <= program.n_segments(); ++k) {
      const double t0 = program.segment_start_time(k), t1 = program.segment_end_time(k);
      const double x0 = program.segment_start_value(k), x1 = program.segment_end_value(k);
      if (x1 > x0 && T_on > 0.0 && x0 < T_on && T_on < x1) {
        const double ts = t0 + (T_on - x0) / (x1 - x0) * (t1 - t0);
        add(tau, t0, ts, cold, k, true, false);
        add(tau, ts, t1, hot, k, true, true);
      } else if (x1 < x0 || (x1 > x0 && T_on > 0.0 && x1 <= T_on)) {
        add(tau, t0, t1, cold, k, T_on > 0.0, false);
      } else {
        const bool sinters = T_on > 0.0 && (x1 > x0 || x0 >= T_on);   // a ramp above T_on, a hot hold
        add(tau, t0, t1, sinters ? hot : base, k, T_on > 0.0 && (sinters || !sintered), sinters);
      }
      sintered = sintered || pieces_.back().hot;
    }
    n_stages_ = program.n_segments();
  }

  double process_time(double tau) const
  {
    if (identity_) return tau;
    const Piece &p = piece(tau);
    return p.t0 + (tau - p.tau0) * p.scale;
  }
  // process seconds per simulated second at tau (after the end: the last piece's)
  double scale(double tau) const { return piece(tau).scale; }
  // stage of tau: segment [start, end) of the schedule, n_stages()+1 from its end on
  int stage(double tau) const { return tau >= end_time() ? n_stages_ + 1 : piece(tau).stage; }
  int n_stages() const { return n_stages_; }
  // simulated time at which stage k (1-based) ends
  double stage_end(int k) const
  {
    double e = 0.0;
    for (size_t i = 0; i < pieces_.size(); ++i) if (pieces_[i].stage <= k) e = pieces_[i].tau1;
    return e;
  }
  double end_time() const { return pieces_.empty() ? 0.0 : pieces_.back().tau1; }

  // Every piece of a map with T_on (the cold ramps, the hot pieces, the holds below T_on at `base`
  // before the first hot piece, where the press loads) may change its scale as it goes (A70); the
  // holds below T_on after a hot piece (unloading and ejection, where the die's lateral servo, with
  // no integral, must bring the stresses to zero and the residual stresses are read) keep theirs.
  // The rest of the piece from tau runs at `scale`, the later pieces move with its end. The past of the piece is not kept (the clock
  // only moves forward), so the pieces stay as many as the schedule's.
  bool adaptive(double tau) const { return tau < end_time() && piece(tau).adaptive; }
  // the scale the piece of tau was built with (the least an adaptive scale takes)
  double built_scale(double tau) const { return piece(tau).built; }
  // a hot piece (contacts sinter: heating above T_on, a hold at or above it), not a cold ramp or hold
  bool hot(double tau) const { return piece(tau).hot; }
  // the largest built scale of the adaptive pieces (0: none)
  double largest_adaptive_scale() const
  {
    double m = 0.0;
    for (size_t i = 0; i < pieces_.size(); ++i) if (pieces_[i].adaptive && pieces_[i].built > m) m = pieces_[i].built;
    return m;
  }
  // Simulated time the schedule needs from tau on when (adapting) every adaptive piece runs at
  // largest(hot, built, dT/dt), the largest scale it may take (the ETA, A70); the others at theirs.
  // hot_only: that of the hot pieces alone
  template <class Largest>
  double simulated_time_left(double tau, const PiecewiseLinearProgram &program, bool adapting, Largest largest,
                             bool hot_only = false) const
  {
    double left = 0.0;
    for (size_t i = 0; i < pieces_.size(); ++i) {
      const Piece &p = pieces_[i];
      if (tau >= p.tau1 || (hot_only && !p.hot)) continue;
      const double from = std::max(tau, p.tau0);
      const double t0 = p.t0 + (from - p.tau0) * p.scale, t1 = end_process_time(p);
      const double s = adapting && p.adaptive ? largest(p.hot, p.built, program.slope(0.5 * (t0 + t1))) : p.scale;
      left += (t1 - t0) / s;
    }
    return left;
  }
  // process time at which the piece of tau ends [s]
  double piece_end_process_time(double tau) const { return end_process_time(piece(tau)); }
  void rescale(double tau, double scale)
  {
    size_t i = 0;
    while (i + 1 < pieces_.size() && tau >= pieces_[i].tau1) ++i;
    Piece &p = pieces_[i];
    if (scale == p.scale || !(tau < p.tau1)) return;
    const double t = p.t0 + (tau - p.tau0) * p.scale, t_end = p.t0 + (p.tau1 - p.tau0) * p.scale;
    const double shift = tau + (t_end - t) / scale - p.tau1;
    p.tau0 = tau; p.t0 = t; p.scale = scale; p.tau1 += shift;
    for (size_t j = i + 1; j < pieces_.size(); ++j) { pieces_[j].tau0 += shift; pieces_[j].tau1 += shift; }
    identity_ = false;
  }
  // A restart whose time map was built with other scales (or adapted, and this map does not adapt):
  // tau is to be process time t (the saved state's), the rest of the schedule at this map's scales.
  // The piece that holds t passes through (tau, t); the later pieces follow it, the earlier ones
  // end at tau (the clock only moves forward).
  void continue_from(double tau, double t)
  {
    if (pieces_.empty()) return;
    size_t i = 0;
    while (i + 1 < pieces_.size() && t >= end_process_time(pieces_[i])) ++i;
    const double shift = tau - (pieces_[i].tau0 + (t - pieces_[i].t0) / pieces_[i].scale);
    for (size_t j = 0; j < pieces_.size(); ++j) { pieces_[j].tau0 += shift; pieces_[j].tau1 += shift; }
    identity_ = false;
  }
  // whether `other` (from a restart file, same schedule) has this map's scales: every piece at its
  // built scale, or with `adapting` the adaptive ones at or above it (then `other` goes on as is)
  bool has_scales_of(const ProcessClock &other, bool adapting) const
  {
    if (other.pieces_.size() != pieces_.size()) return false;
    for (size_t i = 0; i < pieces_.size(); ++i) {
      const double s = other.pieces_[i].scale, b = pieces_[i].built;
      if (adapting && pieces_[i].adaptive ? !(s >= b * (1.0 - 1e-12)) : std::fabs(s - b) > 1e-12 * b) return false;
    }
    return true;
  }
  // the pieces as numbers (restart files): PIECE_VALUES per piece
  enum { PIECE_VALUES = 4 };
  int n_pieces() const { return static_cast<int>(pieces_.size()); }
  void pieces_to(double *v) const
  {
    for (size_t i = 0; i < pieces_.size(); ++i) {
      v[4 * i] = pieces_[i].tau0; v[4 * i + 1] = pieces_[i].tau1; v[4 * i + 2] = pieces_[i].t0; v[4 * i + 3] = pieces_[i].scale;
    }
  }
  void pieces_from(const double *v)
  {
    for (size_t i = 0; i < pieces_.size(); ++i) {
      pieces_[i].tau0 = v[4 * i]; pieces_[i].tau1 = v[4 * i + 1]; pieces_[i].t0 = v[4 * i + 2]; pieces_[i].scale = v[4 * i + 3];
      if (pieces_[i].scale != 1.0) identity_ = false;
    }
  }

private:
  struct Piece { double tau0, tau1, t0, scale, built; int stage; bool adaptive, hot; };

  void add(double &tau, double t0, double t1, double scale, int stage, bool adaptive, bool hot)
  {
    Piece p = {tau, tau + (t1 - t0) / scale, t0, scale, scale, stage, adaptive, hot};
    pieces_.push_back(p);
    tau = p.tau1;
  }

  static double end_process_time(const Piece &p) { return p.t0 + (p.tau1 - p.tau0) * p.scale; }

  const Piece &piece(double tau) const
  {
    size_t i = 0;
    while (i + 1 < pieces_.size() && tau >= pieces_[i].tau1) ++i;
    return pieces_[i];
  }

  std::vector<Piece> pieces_;
  bool identity_;
  int n_stages_;
};

// Last step of the stage in progress (that of step+1) under the stage end rule of the cycle: the
// last step strictly before the stage's end in simulated time (nearest step to the end, minus
// one), the final stage's end step included. tau: simulated time at `step`.
inline long long last_step_before(long long step, double tau, double tau_end, double dt, bool final_stage)
{
  return step + static_cast<long long>(std::ceil((tau_end - tau) / dt - 0.5)) - (final_stage ? 0 : 1);
}

} // namespace SinterLaw

#endif
