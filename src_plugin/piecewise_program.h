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
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PIECEWISE_PROGRAM_H
#define LIGGGHTS_SINTER_PIECEWISE_PROGRAM_H

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace SinterLaw {

class PiecewiseLinearProgram {
public:
  // quantity/unit name the values in messages; values must be > 0 (strictly_positive) or >= 0
  PiecewiseLinearProgram(const char *quantity, const char *unit, bool strictly_positive)
    : quantity_(quantity), unit_(unit), strictly_positive_(strictly_positive) {}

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
  double breakpoint_time(int k) const { return times_[k]; }
  double breakpoint_value(int k) const { return values_[k]; }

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
  std::vector<double> times_, values_;
};

// Program time of a fix that follows a program: t = t_base + (step - step_base) dt, exact
// multiples of dt, re-based at each run's start (dt may change between runs).
struct ProgramClock {
  double t, t_base;
  long long step_base;
  ProgramClock() : t(0.0), t_base(0.0), step_base(0) {}
  void rebase(long long step) { t_base = t; step_base = step; }
  double advance(long long step, double dt) { return t = t_base + (step - step_base) * dt; }
};

} // namespace SinterLaw

#endif
