// piecewise_program.h: values, segments and slopes of a program against hand-written breakpoints,
// its errors, and the program clock over runs and restarts.
#include "check.h"
#include "piecewise_program.h"

using namespace SinterLaw;

namespace {

void test_segments()
{
  // 293.15 K, hold 60 s, ramp to 1673.15 K at 2 K/s (690 s), hold 100 s, ramp to 293.15 K in 1380 s
  PiecewiseLinearProgram p("temperature", "K", true, 5000.0);
  CHECK(p.start(293.15).empty());
  CHECK(p.hold(60.0).empty());
  CHECK(p.ramp_rate(1673.15, 2.0).empty());
  CHECK(p.hold(100.0).empty());
  CHECK(p.ramp_time(293.15, 1380.0).empty());
  CHECK(p.finish().empty());
  CHECK(p.n_segments() == 4);
  CHECK_CLOSE(p.end_time(), 60.0 + 690.0 + 100.0 + 1380.0, 1e-15);
  CHECK(p.max_value() == 1673.15 && p.min_value() == 293.15);
  // hand values: segment k spans [t_{k-1}, t_k)
  CHECK(p.segment(0.0) == 1 && p.segment(59.999) == 1 && p.segment(60.0) == 2 && p.segment(750.0) == 3);
  CHECK(p.segment(2230.0) == 5);                                      // past the end
  CHECK_CLOSE(p.value(30.0), 293.15, 1e-15);
  CHECK_CLOSE(p.value(60.0 + 345.0), 293.15 + 690.0, 1e-14);          // halfway up the ramp
  CHECK_CLOSE(p.value(800.0), 1673.15, 1e-15);
  CHECK_CLOSE(p.value(850.0 + 690.0), 983.15, 1e-13);                  // halfway down
  CHECK_CLOSE(p.value(1e6), 293.15, 1e-15);
  CHECK(p.slope(30.0) == 0.0);
  CHECK_CLOSE(p.slope(100.0), 2.0, 1e-13);
  CHECK_CLOSE(p.slope(1000.0), -1380.0 / 1380.0, 1e-13);
  CHECK(p.slope(1e6) == 0.0);
}

void test_breakpoints_and_errors()
{
  PiecewiseLinearProgram p("pressure", "Pa", false, 1e10);
  CHECK(p.add_point(0.0, 0.0).empty());
  CHECK(p.add_point(10.0, 3e7).empty());
  CHECK(p.add_point(20.0, 3e7).empty());
  CHECK_CLOSE(p.value(2.5), 7.5e6, 1e-14);
  CHECK(!p.add_point(20.0, 1.0).empty());                 // time must increase
  CHECK_CONTAINS(p.add_point(15.0, 1.0), "time must increase");
  CHECK_CONTAINS(p.add_point(30.0, 2e10), "pressure must be <= 1e+10 Pa, got 2e+10 Pa");   // the upper bound
  CHECK(p.add_point(30.0, 1e10).empty());                                                 // inclusive

  PiecewiseLinearProgram q("temperature", "K", true, 5000.0);
  CHECK_CONTAINS(q.hold(10.0), "must begin with 'start VALUE'");
  CHECK_CONTAINS(q.start(-5.0), "temperature must be > 0 K");
  CHECK_CONTAINS(q.start(5273.15), "temperature must be <= 5000 K, got 5273.15 K");
  CHECK(q.start(300.0).empty());
  CHECK_CONTAINS(q.finish(), "empty temperature program");
  CHECK_CONTAINS(q.ramp_rate(400.0, 0.0), "rate must be > 0");
  CHECK_CONTAINS(q.ramp_rate(300.0, 1.0), "already at 300");
  CHECK_CONTAINS(q.hold(-1.0), "not > 0");
  PiecewiseLinearProgram r("temperature", "K", true, 5000.0);
  CHECK_CONTAINS(r.add_point(1.0, 300.0), "first breakpoint must be at time 0");
}

}  // namespace

// the program clock keeps its base over the runs of a cycle and after a restart (t restored, base
// from the constructor), and moves it where the formula would not continue: another dt, reset_timestep
void test_clock_continues_exactly()
{
  const double dt = 5e-6;
  ProgramClock c;
  c.continue_at(0, dt);
  for (long long step = 1; step <= 155000; ++step) {
    c.advance(step, dt);
    if (step % 10000 == 0) c.continue_at(step, dt);              // a run's start (in.cycle's chunks)
  }
  CHECK(c.t_base == 0.0 && c.step_base == 0 && c.t == 155000 * dt);
  ProgramClock resumed;                                          // the fix made again, t from the restart
  resumed.t = c.t;
  resumed.continue_at(155000, dt);
  CHECK(resumed.step_base == 0);
  bool same = true;
  for (long long step = 155001; step <= 213601; ++step) same = same && resumed.advance(step, dt) == c.advance(step, dt);
  CHECK(same);
  CHECK(resumed.t == c.t);
  // another dt: re-based where it is, the time continuous
  const double t = c.t;
  c.continue_at(213601, 2 * dt);
  CHECK(c.step_base == 213601 && c.t_base == t);
  CHECK(check::close(c.advance(213611, 2 * dt), t + 20 * dt, 1e-15, 0.0));
  // reset_timestep 0: the formula would jump back; re-based
  c.continue_at(0, 2 * dt);
  CHECK(c.step_base == 0 && c.t_base == c.t);
  CHECK(check::close(c.advance(5, 2 * dt), t + 30 * dt, 1e-15, 0.0));
}

int main()
{
  test_segments();
  test_breakpoints_and_errors();
  test_clock_continues_exactly();
  return check::report("test_piecewise_program");
}
