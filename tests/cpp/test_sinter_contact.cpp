// sinter_contact.h: the contact's life (states, transitions) on a history array, with hand
// calculations of what each state and transition must give.
#include "check.h"
#include "contact_safety.h"
#include "sinter_contact.h"

#include <cmath>
#include <limits>
#include <vector>

using namespace SinterLaw;

namespace {

// NiAl-NiAl (Table 2), A1 floor 0.01
PairConstants nial()
{
  double v[N_CONSTANTS];
  v[OMEGA] = 1.2e-29; v[D0GB] = 2.55e-5; v[DHGB] = 185e3; v[DELTA] = 0.5e-9; v[GAMMA_S] = 1.57;
  v[PSI] = 147.0; v[T_ACT] = 956.15; v[DRIVE] = 1.0; v[NECK_FLOOR] = 0.01;
  return fold_constants(v);
}

ContactGeometry geometry(double u)
{
  ContactGeometry g;
  g.reff = 1e-6; g.rmin = 2e-6; g.u = u; g.E = 103.5e9;
  return g;
}

std::vector<double> fresh() { return std::vector<double>(N_HISTORY, 0.0); }

// the time step of each advance_contact call: consecutive, as in a run
double next_step() { static double step = 0.0; return step += 1.0; }

void test_compaction()
{
  const PairConstants p = nial();
  const PairRates cold = pair_rates(p, 900.0, false, 1.0);
  CHECK(!cold.sintering);
  std::vector<double> h = fresh();
  const ContactGeometry g = geometry(4e-9);
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, next_step());
  CHECK(contact_state(&h[0]) == COMPACTION);
  CHECK(h[HIST_PAIR] == 101.0);
  CHECK_CLOSE(h[HIST_NECK], std::sqrt(0.5 * 2e-6 * 4e-9), 1e-14);            // Eq. (12), for the dumps
  double kn;
  const double F = contact_force(&h[0], p, g, kn);
  CHECK_CLOSE(F, 4.0 / 3.0 * 103.5e9 * std::sqrt(1e-6) * std::pow(4e-9, 1.5), 1e-12);   // Eq. (1)
  CHECK_CLOSE(kn, 2 * 103.5e9 * std::sqrt(1e-6 * 4e-9), 1e-12);
  CHECK(contact_is_damped(&h[0]));
  CHECK_CLOSE(contact_elastic_energy(&h[0], g), 0.4 * F * 4e-9, 1e-12);      // 2/5 F u for Hertz
  // cooling never turns a compaction contact into a bond (A13)
  advance_contact(&h[0], 101, p, pair_rates(p, 900.0, true, 1.0), true, g, 1e-6, next_step());
  CHECK(contact_state(&h[0]) == COMPACTION);
}

void test_start_and_sinter()
{
  const PairConstants p = nial();
  const PairRates hot = pair_rates(p, 1673.15, false, 1000.0);
  CHECK(hot.sintering);
  // a grazing contact starts at the floor (A1); the spring takes the whole overlap at first
  std::vector<double> h = fresh();
  ContactGeometry g = geometry(1e-13);
  start_sintering(&h[0], p, g);
  CHECK(contact_state(&h[0]) == SINTERING);
  CHECK_CLOSE(h[HIST_NECK], 0.01 * 2e-6, 1e-14);
  CHECK(h[HIST_VISCOUS_OVERLAP] == 0.0 && h[HIST_OVERLAP_PREV] == 1e-13);

  // one step from compaction at T >= T_act: starts (Eq. 12) and takes its first Maxwell step
  h = fresh();
  g = geometry(4e-9);
  const double dt = 1e-6;
  advance_contact(&h[0], 101, p, hot, false, g, dt, next_step());
  CHECK(contact_state(&h[0]) == SINTERING);
  const double a0 = std::sqrt(0.5 * 2e-6 * 4e-9);
  CHECK_CLOSE(h[HIST_NECK], a0, 1e-14);                                         // du = 0 on that step
  const double K = hertz_prefactor(g.E, g.reff);
  // Eq. (8)-(10) typed out, with diffusion 1000x faster (the time scaling's speed-up)
  const double T = 1673.15, Deff = 1000.0 * 2.55e-5 * std::exp(-185e3 / (8.314462618 * T)) * 0.5e-9 * 1.2e-29 /
                                   (1.380649e-23 * T);
  const double eta = PI * std::pow(a0, 4) / (8 * Deff);
  const double ue = maxwell_elastic_overlap(K, eta, dt, 4e-9, 0.0);
  CHECK_CLOSE(h[HIST_VISCOUS_OVERLAP], 4e-9 - ue, 1e-12);
  CHECK(!contact_is_damped(&h[0]));                                             // Eq. (6): no c_n (A4)
  double kn;
  CHECK_CLOSE(contact_force(&h[0], p, g, kn), hertz_force(K, ue) - driving_force(1.57, 1e-6, a0, 147.0 * PI / 180), 1e-12);

  // the neck follows the overlap, Eq. (13), and pauses (fixed) when T falls below T_act without cooling
  g.u = 5e-9;
  advance_contact(&h[0], 101, p, hot, false, g, dt, next_step());
  CHECK_CLOSE(h[HIST_NECK] * h[HIST_NECK], a0 * a0 + 2 * 2e-6 * 1e-9, 1e-12);
  const double a1 = h[HIST_NECK], uv1 = h[HIST_VISCOUS_OVERLAP];
  g.u = 6e-9;
  advance_contact(&h[0], 101, p, pair_rates(p, 900.0, false, 1000.0), false, g, dt, next_step());
  CHECK(contact_state(&h[0]) == SINTERING && h[HIST_NECK] == a1 && h[HIST_VISCOUS_OVERLAP] == uv1);
  CHECK(h[HIST_OVERLAP_PREV] == 6e-9);
}

// the net normal force is continuous at the switch to the bond, and the bond is 2 E a about u_ref (A12)
void check_switch(std::vector<double> h, const PairConstants &p, const PairRates &r, bool cooling, ContactGeometry g)
{
  double kn;
  h[HIST_LAST_STEP] = next_step();          // updated on the step before (not a separated contact)
  std::vector<double> before = h;
  advance_contact(&h[0], 101, p, r, cooling, g, 1e-6, next_step());
  CHECK(contact_state(&h[0]) == BOND);
  // force the sintering state would have had with the same updated neck and viscous overlap
  before[HIST_NECK] = h[HIST_NECK];
  before[HIST_VISCOUS_OVERLAP] = h[HIST_VISCOUS_OVERLAP];
  before[HIST_STATE] = SINTERING;
  const double F_sinter = sintering_force(&before[0], p, g, kn);
  CHECK_NEAR(contact_force(&h[0], p, g, kn), F_sinter, 1e-9, 1e-18);
  CHECK_CLOSE(kn, 2 * g.E * h[HIST_NECK], 1e-14);
  CHECK(contact_is_damped(&h[0]));
  // afterwards nothing evolves, and the force is linear about u_ref
  const std::vector<double> bonded = h;
  g.u += 1e-9;
  advance_contact(&h[0], 101, p, r, cooling, g, 1e-6, next_step());
  CHECK(h[HIST_LAST_STEP] == bonded[HIST_LAST_STEP] + 1.0);
  h[HIST_LAST_STEP] = bonded[HIST_LAST_STEP];
  CHECK(h == bonded);
  CHECK_NEAR(contact_force(&h[0], p, g, kn), F_sinter + 2 * g.E * h[HIST_NECK] * 1e-9, 1e-9, 1e-18);
  CHECK_CLOSE(contact_elastic_energy(&h[0], g), 0.5 * kn * std::pow(g.u - h[HIST_BOND_REST_OVERLAP] * g.reff, 2), 1e-12);
  // a bond follows its particles' thermal expansion (A12): radii and overlap scaled by s (a homothety
  // of the pair) scale the spring's stretch by s, so F(s) = 2 E a s (u - u_rest) = s F(1)
  for (double s : {0.985, 1.02}) {
    ContactGeometry gs = g;
    gs.reff *= s; gs.rmin *= s; gs.u *= s;
    double kns;
    CHECK_CLOSE(contact_force(&h[0], p, gs, kns), s * contact_force(&h[0], p, g, kn), 1e-12);
    CHECK_CLOSE(kns, kn, 1e-14);
  }
}

void test_bond_transitions()
{
  const PairConstants p = nial();
  // a >= a_max = r_min sin(Psi/2) (Eq. 14) while sintering
  std::vector<double> h = fresh();
  h[HIST_STATE] = SINTERING;
  h[HIST_NECK] = 0.9588 * 2e-6;            // just below a_max = 0.958820 r_min
  h[HIST_OVERLAP_PREV] = 4e-9;
  h[HIST_VISCOUS_OVERLAP] = 3e-9;
  ContactGeometry g = geometry(4.2e-9);     // the approach grows it past a_max on this step
  check_switch(h, p, pair_rates(p, 1673.15, false, 1000.0), false, g);
  // cooling (A13) switches at any neck
  h[HIST_NECK] = 3e-7;
  check_switch(h, p, pair_rates(p, 1500.0, true, 1000.0), true, geometry(4e-9));
}

// a sintered contact not updated on the step before was beyond the bond range: it starts again as a
// new contact (A40); updated on every step it keeps its neck
void test_separated_contact_starts_new()
{
  const PairConstants p = nial();
  const PairRates hot = pair_rates(p, 1673.15, false, 1000.0), cold = pair_rates(p, 900.0, false, 1.0);
  std::vector<double> h = fresh();
  h[HIST_STATE] = BOND;
  h[HIST_NECK] = 1e-6;
  h[HIST_BOND_REST_OVERLAP] = 3e-9;
  h[HIST_PAIR] = 101;
  h[HIST_LAST_STEP] = 41;
  const ContactGeometry g = geometry(4e-9);
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, 42);          // the next step: kept
  CHECK(contact_state(&h[0]) == BOND && h[HIST_NECK] == 1e-6 && h[HIST_LAST_STEP] == 42);
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, 44);          // step 43 missed: new contact
  CHECK(contact_state(&h[0]) == COMPACTION);
  CHECK_CLOSE(h[HIST_NECK], std::sqrt(0.5 * 2e-6 * 4e-9), 1e-14);     // Eq. (12) of the present overlap
  CHECK(h[HIST_BOND_REST_OVERLAP] == 0.0 && h[HIST_PAIR] == 101 && h[HIST_LAST_STEP] == 44);
  // hot: a separated sintering contact starts sintering again from Eq. (12), not from its old neck
  h[HIST_STATE] = SINTERING;
  h[HIST_NECK] = 1e-6;
  h[HIST_VISCOUS_OVERLAP] = 2e-9;
  advance_contact(&h[0], 101, p, hot, false, g, 1e-6, 50);
  CHECK(contact_state(&h[0]) == SINTERING);
  CHECK_CLOSE(h[HIST_NECK], std::sqrt(0.5 * 2e-6 * 4e-9), 1e-14);
  // the first step of a process (read_restart): no previous step known, a stamp one step older than
  // the step before (LIGGGHTS' periodic restart files) keeps the contact
  h[HIST_STATE] = BOND;
  h[HIST_NECK] = 1e-6;
  h[HIST_LAST_STEP] = 64999;
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, 65001, -1.0);
  CHECK(contact_state(&h[0]) == BOND && h[HIST_NECK] == 1e-6 && h[HIST_LAST_STEP] == 65001);
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, 65003, 65002);  // missed the pass at 65002
  CHECK(contact_state(&h[0]) == COMPACTION);
  // a compaction contact has nothing to revive: its step is only recorded
  h = fresh();
  advance_contact(&h[0], 101, p, cold, false, g, 1e-6, 60);
  CHECK(contact_state(&h[0]) == COMPACTION && h[HIST_LAST_STEP] == 60);
}

// A41: stable while dt <= sqrt(m_eff / k_n) (omega dt <= 1), and the force must be finite
void test_contact_safety()
{
  const double k = 4e4, m = 1e-13, tc = std::sqrt(m / k);        // 1.58e-9 s
  CHECK_CLOSE(critical_time_step(k, m), tc, 1e-15);
  CHECK(contact_is_safe(1e-3, k, m, 0.99 * tc));
  CHECK(!contact_is_safe(1e-3, k, m, 1.01 * tc));
  CHECK(contact_is_safe(1e-3, 0.0, m, 1.0));                      // no stiffness (separated): no limit
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CHECK(!contact_is_safe(nan, k, m, 0.5 * tc));
  CHECK(!contact_is_safe(inf, k, m, 0.5 * tc));
  CHECK(!contact_is_safe(-inf, k, m, 0.5 * tc));
  CHECK(!contact_is_safe(1e-3, nan, m, 0.5 * tc));
}

}  // namespace

int main()
{
  test_compaction();
  test_start_and_sinter();
  test_bond_transitions();
  test_separated_contact_starts_new();
  test_contact_safety();
  return check::report("test_sinter_contact");
}
