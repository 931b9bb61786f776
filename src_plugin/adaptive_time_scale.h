/* ----------------------------------------------------------------------
   liggghts-sinter: a time scale that follows the densification (A70).

   Time scaling is quasi-static while the strain rate in simulated time, S * (strain rate in
   process time), stays small against the elastic wave transit (A19). A fixed hot scale must be
   chosen for the fastest densification of the cycle (NiAl-Al2O3 at 1400 degC: 2e-4 1/s at the end
   of heating), while the rate is ~15x lower at the start of the hot heating and at the end of the
   hold. This controller keeps the simulated strain rate near a target instead, in every piece of
   the schedule but the holds below T_on after sintering (unloading: ProcessClock::adaptive):
       S* = rate_target / max(|d ln V/dt|, 3 alpha_max |dT/dt|)      (process time, 1/s)
   V the specimen volume (the periodic box, A8), the second term the thermal strain rate that
   the contacts carry even where the box does not move (where it follows them, as in the cold
   ramps under the punch, the two are one strain: the larger, not the sum); S = clamp(S*, floor, ceiling), rising by
   at most `growth` per decision, falling at once, and falling by `growth` per decision while the
   punch servo lags its target (its error after the last step above servo_band). The
   cold pieces (elastic ramps, A13, and the loading's holds below T_on) have a ceiling of their
   own: no contact sinters there, while in the hot pieces sintering events come S times faster.
   Plain C++, no LIGGGHTS types.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_ADAPTIVE_TIME_SCALE_H
#define LIGGGHTS_SINTER_ADAPTIVE_TIME_SCALE_H

#include <algorithm>
#include <cmath>
#include <string>

namespace SinterLaw {

// fix sinter/press integrates its error only within this band of gain * P (A66); the default servo_band
const double PUNCH_INTEGRAL_BAND = 0.05;

struct AdaptiveTimeScale {
  double rate_target;   // strain rate in simulated time [1/s]
  double ceiling;       // largest scale of the hot pieces [process s per simulated s]
  double ceiling_cold;  // largest scale of the cold pieces
  double growth;        // largest factor of one rise
  double servo_band;    // the scale falls while the punch servo's error exceeds this [fraction of gain * P]
  AdaptiveTimeScale() : rate_target(0.0), ceiling(0.0), ceiling_cold(0.0), growth(1.1), servo_band(PUNCH_INTEGRAL_BAND) {}
  double ceiling_of(bool hot) const { return hot ? ceiling : ceiling_cold; }
};

// the samples of the measured volume: a window of WINDOW decisions, one every EVERY steps
enum { ADAPT_EVERY = 125, ADAPT_WINDOW = 8, ADAPT_CHUNK = 10000 };

// "" or the reason the parameters are out of range (floor: the largest scale of an adaptive piece)
inline std::string check_adaptive_time_scale(const AdaptiveTimeScale &a, double floor)
{
  char msg[200];
  if (!(a.rate_target > 0.0) || !std::isfinite(a.rate_target)) {
    snprintf(msg, sizeof(msg), "adapt: target strain rate must be > 0 1/s (simulated time), got %g", a.rate_target);
    return msg;
  }
  if (!(a.ceiling >= floor) || !std::isfinite(a.ceiling)) {
    snprintf(msg, sizeof(msg), "adapt: largest scale SMAX must be >= the time_scale, cold and hot scales (%g), got %g", floor, a.ceiling);
    return msg;
  }
  if (!(a.ceiling_cold >= a.ceiling) || !std::isfinite(a.ceiling_cold)) {
    snprintf(msg, sizeof(msg), "adapt: largest scale of the cold pieces (cold_max) must be >= SMAX (%g), got %g", a.ceiling,
             a.ceiling_cold);
    return msg;
  }
  if (!(a.servo_band > 0.0 && a.servo_band <= 1.0)) {
    snprintf(msg, sizeof(msg), "adapt: servo_band must be in (0, 1] (punch error / (gain * P)), got %g", a.servo_band);
    return msg;
  }
  return "";
}

// the strain rate the contacts see [1/s of process time]: the volume's or the thermal one, the larger
inline double specimen_strain_rate(double lnV_now, double lnV_then, double dt_process, double alpha_max, double dTdt)
{
  const double box = dt_process > 0.0 ? std::fabs(lnV_now - lnV_then) / dt_process : 0.0;
  return std::max(box, 3.0 * alpha_max * std::fabs(dTdt));
}

// the largest scale an adaptive piece may take: its ceiling, or less where the thermal strain rate
// alone reaches the target (next_time_scale's rate at least 3 alpha |dT/dt|); never below its built scale
inline double largest_time_scale(const AdaptiveTimeScale &a, bool hot, double built, double alpha_max, double dTdt)
{
  const double thermal = 3.0 * alpha_max * std::fabs(dTdt);
  const double s = thermal > 0.0 ? std::min(a.ceiling_of(hot), a.rate_target / thermal) : a.ceiling_of(hot);
  return std::max(s, built);
}

// the next scale from the current one and the measured rate [1/s of process time]; floor <= result
// <= min(ceiling of the piece, cap), cap the largest scale that keeps the stage's end after the run's end. While
// the punch servo lags its target (servo_holds false: its error after the last step above
// servo_band) the scale falls by `growth` per decision: the servo's constants are in simulated time
// (its integral is frozen outside its band, A66), so only a slower process in simulated time lets it
// catch up.
inline double next_time_scale(const AdaptiveTimeScale &a, bool hot, double scale, double rate, double floor, double cap,
                              bool servo_holds = true)
{
  const double ceiling = a.ceiling_of(hot);
  const double wanted = rate > 0.0 ? a.rate_target / rate : ceiling;
  double s = std::min(wanted, ceiling);
  if (!servo_holds) s = std::min(s, scale / a.growth);
  else if (s > scale) s = std::min(s, std::max(scale, std::min(scale * a.growth, cap)));   // rise slowly, within the run
  return std::max(s, floor);
}

}  // namespace SinterLaw

#endif
