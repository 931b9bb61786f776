// The adaptive time scale (A70, adaptive_time_scale.h), the rescaling of a piece of the time map
// (piecewise_program.h: ProcessClock::rescale) and the rest of a schedule at its largest scales (the
// ETA), against hand calculations.
#include "adaptive_time_scale.h"
#include "check.h"
#include "piecewise_program.h"

using namespace SinterLaw;

namespace {

// 300 K hold 100 s | ramp to 1300 K at 1 K/s (1000 s; T_on 800 K: cold 500 s, hot 500 s) | hold 200 s
PiecewiseLinearProgram schedule()
{
  PiecewiseLinearProgram p("temperature", "K", true, 5000.0);
  p.start(300.0);
  p.hold(100.0);
  p.ramp_rate(1300.0, 1.0);
  p.hold(200.0);
  return p;
}

void controller()
{
  AdaptiveTimeScale a;
  a.rate_target = 0.2;
  a.ceiling = 20000.0;
  a.ceiling_cold = 50000.0;
  a.growth = 1.1;
  CHECK(check_adaptive_time_scale(a, 1000.0).empty());
  CHECK(!check_adaptive_time_scale(a, 30000.0).empty());          // ceiling below the floor
  AdaptiveTimeScale low_cold = a;
  low_cold.ceiling_cold = 10000.0;                                 // the cold ceiling below the hot one
  CHECK(check_adaptive_time_scale(low_cold, 1000.0).find("cold_max") != std::string::npos);
  AdaptiveTimeScale bad = a;
  bad.rate_target = 0.0;
  CHECK(check_adaptive_time_scale(bad, 1000.0).find("target strain rate") != std::string::npos);
  AdaptiveTimeScale band = a;
  CHECK(band.servo_band == 0.05);                                  // the default: the servo's integral band
  band.servo_band = 0.0;
  CHECK(check_adaptive_time_scale(band, 1000.0).find("servo_band") != std::string::npos);
  band.servo_band = 1.0;
  CHECK(check_adaptive_time_scale(band, 1000.0).empty());

  // the rate: the larger of |ln(0.99) - ln(1)| / 50 s = 2.01e-4 and 3 * 1.5e-5 * 0.5 K/s = 2.25e-5
  const double r = specimen_strain_rate(std::log(0.99), 0.0, 50.0, 1.5e-5, -0.5);
  CHECK(check::close(r, -std::log(0.99) / 50.0, 1e-14, 0.0));
  // a box that follows the thermal strain (1e-5 1/s) under a thermal rate of 2.25e-5: the thermal one
  CHECK(check::close(specimen_strain_rate(5e-4, 0.0, 50.0, 1.5e-5, 0.5), 2.25e-5, 1e-14, 0.0));
  CHECK(specimen_strain_rate(0.0, 0.0, 0.0, 0.0, 0.0) == 0.0);

  // a rate of 1e-4: wanted 2000 -> from 1000 it rises by 1.1 per decision, never past 2000
  CHECK(check::close(next_time_scale(a, true, 1000.0, 1e-4, 1000.0, 1e30), 1100.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 1900.0, 1e-4, 1000.0, 1e30), 2000.0, 1e-14, 0.0));
  // falls at once, not below the floor
  CHECK(check::close(next_time_scale(a, true, 5000.0, 1e-4, 1000.0, 1e30), 2000.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 5000.0, 1.0, 1000.0, 1e30), 1000.0, 1e-14, 0.0));
  // no motion: toward the ceiling; the cap (the run's end) stops a rise but never forces a fall
  CHECK(check::close(next_time_scale(a, true, 19000.0, 0.0, 1000.0, 1e30), 20000.0, 1e-14, 0.0));
  // a cold piece: its own ceiling (the thermal strain only, A13): 0.2 / 5e-6 = 40000 wanted, reached
  CHECK(check::close(next_time_scale(a, false, 19000.0, 0.0, 1000.0, 1e30), 20900.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, false, 39000.0, 5e-6, 1000.0, 1e30), 40000.0, 1e-12, 0.0));
  CHECK(check::close(next_time_scale(a, false, 49000.0, 0.0, 1000.0, 1e30), 50000.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 39000.0, 5e-6, 1000.0, 1e30), 20000.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 1000.0, 1e-5, 1000.0, 1050.0), 1050.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 1500.0, 1e-5, 1000.0, 900.0), 1500.0, 1e-14, 0.0));
  // a lagging servo: down by 1.1 per decision whatever the rate asks, not below the floor
  CHECK(check::close(next_time_scale(a, true, 1500.0, 1e-5, 1000.0, 1e30, false), 1500.0 / 1.1, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 1050.0, 0.0, 1000.0, 1e30, false), 1000.0, 1e-14, 0.0));
  CHECK(check::close(next_time_scale(a, true, 5000.0, 1e-4, 1000.0, 1e30, false), 2000.0, 1e-14, 0.0));
}

void rescale_a_hot_piece()
{
  ProcessClock c;
  const PiecewiseLinearProgram p = schedule();
  c.build(p, 10.0, 100.0, 800.0, 20.0);
  // pieces: hold 100 s / 10 = 10 | cold 500 s / 100 = 5 | hot 500 s / 20 = 25 | hot hold 200 s / 20 = 10
  CHECK(check::close(c.stage_end(2), 40.0, 1e-14, 0.0));
  CHECK(check::close(c.end_time(), 50.0, 1e-14, 0.0));
  // every piece may change its scale (the room-temperature hold before the hot pieces too), none after the end
  CHECK(c.adaptive(5.0) && c.adaptive(12.0) && c.adaptive(20.0) && c.adaptive(45.0) && !c.adaptive(60.0));
  CHECK(c.built_scale(5.0) == 10.0 && !c.hot(5.0));
  // a hold below T_on after the hot pieces (the unloading) keeps its scale; a cooling ramp adapts
  PiecewiseLinearProgram q("temperature", "K", true, 5000.0);
  q.start(300.0);
  q.hold(100.0);
  q.ramp_rate(1300.0, 1.0);
  q.ramp_rate(300.0, 1.0);
  q.hold(100.0);
  ProcessClock u;
  u.build(q, 10.0, 100.0, 800.0, 20.0);
  // pieces: hold 100 / 10 = 10 | cold 500 / 100 = 5 | hot 500 / 20 = 25 | cooling 1000 / 100 = 10 | hold 100 / 10 = 10
  CHECK(u.adaptive(5.0) && u.adaptive(12.0) && u.adaptive(20.0) && u.adaptive(45.0) && !u.adaptive(55.0));
  CHECK(!u.hot(45.0) && !u.hot(55.0) && u.built_scale(55.0) == 10.0);
  CHECK(c.built_scale(12.0) == 100.0 && c.built_scale(20.0) == 20.0 && c.largest_adaptive_scale() == 100.0);
  // the cold ramp below T_on is no hot piece; the ramp above it and the hold at 1300 K are
  CHECK(!c.hot(12.0) && c.hot(20.0) && c.hot(45.0));
  // at tau 20 (process 600 + 5 * 20 = 700 s) the heating's hot rest (1100 - 700 = 400 s) goes at 40
  CHECK(check::close(c.process_time(20.0), 700.0, 1e-14, 0.0));
  CHECK(check::close(c.piece_end_process_time(20.0), 1100.0, 1e-14, 0.0));
  c.rescale(20.0, 40.0);
  CHECK(check::close(c.process_time(20.0), 700.0, 1e-14, 0.0));      // continuous
  CHECK(check::close(c.scale(20.0), 40.0, 1e-14, 0.0));
  CHECK(check::close(c.stage_end(2), 30.0, 1e-14, 0.0));             // 20 + 400 / 40
  CHECK(check::close(c.process_time(25.0), 900.0, 1e-14, 0.0));
  CHECK(check::close(c.stage_end(3), 40.0, 1e-14, 0.0));             // the hold moved with it, still 200 / 20
  CHECK(check::close(c.process_time(35.0), 1200.0, 1e-14, 0.0));
  CHECK(c.stage(29.9) == 2 && c.stage(30.0) == 3);
  CHECK(c.built_scale(20.0) == 20.0);                                // the floor stays
  // a second change in the same piece; the pieces stay as many
  c.rescale(25.0, 10.0);
  CHECK(check::close(c.stage_end(2), 45.0, 1e-14, 0.0));             // 25 + 200 / 10
  CHECK(check::close(c.end_time(), 55.0, 1e-14, 0.0));
  CHECK(c.n_pieces() == 4);
  // the pieces as numbers, back into a map built from the same schedule: the same clock
  std::vector<double> v(ProcessClock::PIECE_VALUES * c.n_pieces());
  c.pieces_to(&v[0]);
  ProcessClock d;
  d.build(p, 10.0, 100.0, 800.0, 20.0);
  d.pieces_from(&v[0]);
  for (double tau = 0.0; tau < 55.0; tau += 0.7) CHECK(d.process_time(tau) == c.process_time(tau) || tau < 25.0);
  CHECK(d.stage_end(2) == c.stage_end(2) && d.end_time() == c.end_time());

  // a restart of this map (process time 900 s at tau 30, hot scale 10 there) read by a fix built
  // with other scales: the adapted map keeps the built scales of an adapting fix, not of a fixed one
  ProcessClock built;
  built.build(p, 10.0, 100.0, 800.0, 20.0);
  CHECK(built.has_scales_of(d, true) == false);                 // 10 < the hot floor 20
  CHECK(built.has_scales_of(built, false) && built.has_scales_of(built, true));
  ProcessClock lower;
  lower.build(p, 10.0, 100.0, 800.0, 5.0);                       // hot 5: 10 and 40 are above its floor
  CHECK(lower.has_scales_of(c, true) && !lower.has_scales_of(c, false));
  // other scales (base 20, cold 200, hot 40): tau 25 is process 900 s in the written map (the hot piece
  // from 25 at 10); then the hot rest (1100 - 900 = 200 s) at 40 (5 tau), the hold 200 s at 40 (5 tau)
  ProcessClock other;
  other.build(p, 20.0, 200.0, 800.0, 40.0);
  CHECK(check::close(c.process_time(25.0), 900.0, 1e-13, 0.0));
  other.continue_from(25.0, c.process_time(25.0));
  CHECK(check::close(other.process_time(25.0), 900.0, 1e-13, 0.0));
  CHECK(check::close(other.scale(25.0), 40.0, 1e-14, 0.0));
  CHECK(check::close(other.stage_end(2), 30.0, 1e-13, 0.0));
  CHECK(check::close(other.end_time(), 35.0, 1e-13, 0.0));
  CHECK(other.stage(29.9) == 2 && other.stage(30.1) == 3);
  CHECK(check::close(other.process_time(27.5), 1000.0, 1e-12, 0.0));
  CHECK(check::close(other.process_time(32.5), 1200.0, 1e-12, 0.0));
}

}  // namespace

// the simulated time the rest needs at the largest scales: by hand, piece by piece
void time_left_at_the_largest_scales()
{
  AdaptiveTimeScale a;
  a.rate_target = 0.2;
  a.ceiling = 20000.0;
  a.ceiling_cold = 50000.0;
  // the thermal strain rate 3 alpha |dT/dt| = 3e-5 * 1 K/s bounds the ramps at 0.2 / 3e-5 = 6667 < both ceilings
  CHECK(check::close(largest_time_scale(a, true, 20.0, 1e-5, 1.0), 0.2 / 3e-5, 1e-14, 0.0));
  CHECK(check::close(largest_time_scale(a, false, 20.0, 1e-5, -1.0), 0.2 / 3e-5, 1e-14, 0.0));
  CHECK(largest_time_scale(a, true, 20.0, 1e-5, 0.0) == 20000.0 && largest_time_scale(a, false, 20.0, 0.0, 1.0) == 50000.0);
  CHECK(largest_time_scale(a, true, 30000.0, 1e-5, 1.0) == 30000.0);      // never below the built scale
  ProcessClock c;
  const PiecewiseLinearProgram p = schedule();
  c.build(p, 10.0, 100.0, 800.0, 20.0);
  const auto largest = [&](bool hot, double built, double dTdt) { return largest_time_scale(a, hot, built, 1e-5, dTdt); };
  // not adapting: the built pieces, 10 + 5 + 25 + 10 = 50 s from the start, 50 - 20 from tau 20
  CHECK(check::close(c.simulated_time_left(0.0, p, false, largest), 50.0, 1e-14, 0.0));
  CHECK(check::close(c.simulated_time_left(20.0, p, false, largest), 30.0, 1e-14, 0.0));
  // adapting: hold 100 s at the cold ceiling (no slope), ramps 500 + 500 s at 6667, hot hold 200 s at 20000
  const double all = 100.0 / 50000.0 + 1000.0 / (0.2 / 3e-5) + 200.0 / 20000.0;
  CHECK(check::close(c.simulated_time_left(0.0, p, true, largest), all, 1e-13, 0.0));
  // from tau 20 (process 700 s): 400 s of the hot ramp and the hold
  CHECK(check::close(c.simulated_time_left(20.0, p, true, largest), 400.0 / (0.2 / 3e-5) + 200.0 / 20000.0, 1e-13, 0.0));
  CHECK(c.simulated_time_left(c.end_time(), p, true, largest) == 0.0);
  // the hot pieces alone: the ramp above T_on (500 s at 6667) and the hold
  CHECK(check::close(c.simulated_time_left(0.0, p, true, largest, true), 500.0 / (0.2 / 3e-5) + 200.0 / 20000.0, 1e-13, 0.0));
}

int main()
{
  controller();
  rescale_a_hot_piece();
  time_left_at_the_largest_scales();
  return check::report("test_adaptive_time_scale");
}
