/* ----------------------------------------------------------------------
   liggghts-sinter: a prescribed, uniform, piecewise-linear temperature
   program T(t) (Section 2: "the temperature evolution in the whole specimen
   is prescribed"). Plain C++, no LIGGGHTS types. SI units: s, K, K/s.

   Built from segments appended to a start temperature:
     ramp_rate(T_end, rate)     ramp at |rate| K/s to T_end
     ramp_time(T_end, duration) ramp to T_end in `duration` s
     hold(duration)             constant T for `duration` s
   or from breakpoints (t_k, T_k) with strictly increasing t_k. After the last
   breakpoint T stays at its last value. Segment k (1-based) spans
   [t_{k-1}, t_k); `segment(t)` is n_segments()+1 past the end.
   Errors are returned as text (empty string = fine), for the caller to raise.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_TEMPERATURE_PROGRAM_H
#define LIGGGHTS_SINTER_TEMPERATURE_PROGRAM_H

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace SinterLaw {

class TemperatureProgram {
public:
  std::string start(double T0)
  {
    times_.assign(1, 0.0);
    temps_.assign(1, T0);
    return positive_temperature(T0, "start temperature");
  }

  std::string ramp_rate(double T_end, double rate)
  {
    if (!(rate > 0.0) || !std::isfinite(rate)) return say("ramp rate must be > 0 K/s, got %g", rate);
    if (T_end == temps_.back()) return say("ramp to %g K: already at that temperature (use hold)", T_end);
    return append(std::fabs(T_end - temps_.back()) / rate, T_end, "ramp");
  }

  std::string ramp_time(double T_end, double duration) { return append(duration, T_end, "ramp"); }

  std::string hold(double duration) { return append(duration, temps_.back(), "hold"); }

  // breakpoint form; t must increase strictly
  std::string add_point(double t, double T)
  {
    if (times_.empty()) {
      if (t != 0.0) return say("the first breakpoint must be at time 0, got %g s", t);
      return start(T);
    }
    return append(t - times_.back(), T, "breakpoint");
  }

  std::string finish() const
  {
    if (times_.size() < 2) return "empty temperature program: give at least one ramp or hold segment";
    return "";
  }

  int n_segments() const { return static_cast<int>(times_.size()) - 1; }
  double end_time() const { return times_.back(); }
  double max_temperature() const { double m = temps_[0]; for (size_t k = 1; k < temps_.size(); ++k) if (temps_[k] > m) m = temps_[k]; return m; }
  double min_temperature() const { double m = temps_[0]; for (size_t k = 1; k < temps_.size(); ++k) if (temps_[k] < m) m = temps_[k]; return m; }
  double breakpoint_time(int k) const { return times_[k]; }
  double breakpoint_temperature(int k) const { return temps_[k]; }

  // 1-based segment containing t (n_segments()+1 after the end)
  int segment(double t) const
  {
    int k = 1;
    while (k < static_cast<int>(times_.size()) && t >= times_[k]) ++k;
    return k;
  }

  double temperature(double t) const
  {
    const int k = segment(t);
    if (k > n_segments()) return temps_.back();
    const double t0 = times_[k - 1], t1 = times_[k];
    const double w = (t - t0) / (t1 - t0);
    return w <= 0.0 ? temps_[k - 1] : temps_[k - 1] + w * (temps_[k] - temps_[k - 1]);
  }

  // dT/dt of the segment containing t (0 after the end)
  double slope(double t) const
  {
    const int k = segment(t);
    if (k > n_segments()) return 0.0;
    return (temps_[k] - temps_[k - 1]) / (times_[k] - times_[k - 1]);
  }

private:
  std::string append(double duration, double T_end, const char *what)
  {
    if (times_.empty()) return "the temperature program must begin with a start temperature";
    if (!(duration > 0.0) || !std::isfinite(duration))
      return say2(what, "time must increase: segment duration %g s is not > 0", duration);
    std::string e = positive_temperature(T_end, what);
    if (!e.empty()) return e;
    times_.push_back(times_.back() + duration);
    temps_.push_back(T_end);
    return "";
  }

  static std::string positive_temperature(double T, const char *what)
  {
    if (!(T > 0.0) || !std::isfinite(T)) return say2(what, "temperature must be > 0 K, got %g K", T);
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

  std::vector<double> times_, temps_;
};

} // namespace SinterLaw

#endif
