// unit_cell_model.h: the reduced model's statics and kinematics by hand (elastic compaction of a
// monosized packing in the die below T_act), its effects, and its input checks. The integration
// of sintering is checked against an independent scipy solve_ivp in tests/test_loop_reduced.py.
#include "check.h"
#include "unit_cell_model.h"

using namespace SinterLaw;

namespace {

const double R = 1.24e-6, E = 213.5e9, RHO_G = 0.6;

UnitCellSystem alumina()
{
  // Al2O3 like pair (Table 2), T_act 1172.15 K
  const double v[N_CONSTANTS] = {8.47e-30, 9.751, 389e3, 0.5e-9, 1.28, 127.0, 1172.15, 1.0, 0.01};
  UnitCellPair p;
  p.constants = fold_constants(v);
  p.ri = p.rj = R;
  p.E = E;
  p.share = 1.0;
  p.code = 101;
  UnitCellSystem s;
  s.pairs.push_back(p);
  s.particle_volume = 4.0 / 3.0 * PI * R * R * R;
  s.green_density = RHO_G;
  s.green_coordination = 2.0 + 11.0 * RHO_G * RHO_G;
  return s;
}

PiecewiseLinearProgram program(const char *q, const char *unit, bool positive, double t1, double x0, double x1)
{
  PiecewiseLinearProgram p(q, unit, positive, 1e12);   // no upper bound of interest here
  p.add_point(0.0, x0);
  p.add_point(t1, x1);
  return p;
}

// fixed point of the balance for the density reached elastically under axial p in the die
double hand_compaction(double p)
{
  const double K = 4.0 / 3.0 * E * std::sqrt(R / 2);
  double u = 0.0;
  for (int it = 0; it < 50; ++it) {
    const double rho = RHO_G / std::pow(1.0 - u / (2 * R), 3), Z = 2.0 + 11.0 * rho * rho;
    const double F = 5.0 / 9.0 * 4.0 * PI * R * R * p / (Z * rho);
    u = std::pow(F / K, 2.0 / 3.0);
  }
  return RHO_G / std::pow(1.0 - u / (2 * R), 3);
}

void test_elastic_compaction_by_hand()
{
  // 30 MPa at room temperature: die held, (9/5) l F = 6 v_p p / (Z rho) = 4 pi R^2 p 2R / (Z rho),
  // Hertz F = 4/3 E sqrt(R/2) u^1.5, rho = rho_g / (1 - u/2R)^3, Z = Z_g + 11 (rho^2 - rho_g^2)
  const double p = 30e6;
  const double rho_hand = hand_compaction(p);
  UnitCellModel m(alumina(), UnitCellEffects(), UnitCellControl());
  std::vector<double> t(1, 600.0);
  std::vector<UnitCellSample> out;
  CHECK(m.run(program("temperature", "K", true, 600.0, 293.15, 293.15), program("pressure", "Pa", false, 600.0, p, p), t, out).empty());
  CHECK(out.size() == 1);
  CHECK(rho_hand > RHO_G + 1e-4);
  // Z and rho of the step's start enter the balance: relative error of order the strain itself
  CHECK_NEAR(out[0].rho, rho_hand, 0.0, 2e-5);
  CHECK_CLOSE(out[0].Z, 2.0 + 11.0 * out[0].rho * out[0].rho, 1e-12);

  // die friction beta = 1: the elastic overlap follows p (1 - e^-1)
  UnitCellEffects fx;
  fx.janssen_beta = 1.0;
  UnitCellModel mf(alumina(), fx, UnitCellControl());
  std::vector<UnitCellSample> outf;
  CHECK(mf.run(program("temperature", "K", true, 600.0, 293.15, 293.15), program("pressure", "Pa", false, 600.0, p, p), t, outf).empty());
  CHECK_NEAR(outf[0].rho, hand_compaction(p * (1.0 - std::exp(-1.0))), 0.0, 2e-5);
  CHECK(outf[0].rho < out[0].rho - 1e-4);
}

void test_pressureless_below_activation_stays_green()
{
  UnitCellModel m(alumina(), UnitCellEffects(), UnitCellControl());
  std::vector<double> t(2, 0.0);
  t[1] = 3000.0;
  std::vector<UnitCellSample> out;
  CHECK(m.run(program("temperature", "K", true, 3000.0, 293.15, 1100.0), program("pressure", "Pa", false, 3000.0, 0, 0), t, out).empty());
  CHECK(out[1].rho == RHO_G);
  CHECK_CLOSE(out[1].T, 1100.0, 1e-14);
}

void test_lag_and_grain_samples()
{
  UnitCellEffects fx;
  fx.lag_time = 120.0;
  fx.grain_growth = true;
  GrainGrowth g = {3.0, 1e-18, 0.0, 1e-6, 1.0};    // Q = 0: G^3 = G0^3 + k0 t
  fx.grain = g;
  UnitCellModel m(alumina(), fx, UnitCellControl());
  std::vector<double> t(1, 1000.0);
  std::vector<UnitCellSample> out;
  CHECK(m.run(program("temperature", "K", true, 1000.0, 300.0, 300.0), program("pressure", "Pa", false, 1000.0, 0, 0), t, out).empty());
  CHECK_CLOSE(out[0].G, std::cbrt(1e-18 + 1e-18 * 1000.0), 1e-10);
  CHECK_CLOSE(out[0].T, 300.0, 1e-14);
  std::vector<UnitCellSample> out2;
  CHECK(m.run(program("temperature", "K", true, 1000.0, 300.0, 1300.0), program("pressure", "Pa", false, 1000.0, 0, 0), t, out2).empty());
  const double b = 1.0;   // K/s: lag b tau (1 - exp(-t/tau)) behind
  CHECK_CLOSE(out2[0].T, 1300.0 - b * 120.0 * (1.0 - std::exp(-1000.0 / 120.0)), 1e-10);
}

// the final stage by hand: 1 up to rho_c, linear to 0 at full density, 0 beyond (A73)
void test_pore_closure_factor()
{
  CHECK(pore_closure_factor(0.5, 0.92) == 1.0);
  CHECK(pore_closure_factor(0.92, 0.92) == 1.0);
  CHECK_CLOSE(pore_closure_factor(0.96, 0.92), 0.5, 1e-12);
  CHECK(pore_closure_factor(1.0, 0.92) == 0.0);
  CHECK(pore_closure_factor(1.2, 0.92) == 0.0);
  CHECK(*check_closure_density(1.0) != 0 && *check_closure_density(0.0) != 0 && *check_closure_density(0.9) == 0);
}

// the adhesive overlap carries F_c + F_s at the neck it gives (A74), by hand for a 10 nm pair
void test_adhesive_overlap_by_hand()
{
  const double v[N_CONSTANTS] = {1.327e-29, 2.6e4, 500e3, 0.5e-9, 1.0, 150.0, 1073.15, 1.0, 0.01};
  const PairConstants p = fold_constants(v);
  const double r = 5e-9, reff = r / 2, K = 4.0 / 3.0 * 1.1e11 * std::sqrt(reff);
  for (int k = 0; k < 3; ++k) {
    const double u = k == 0 ? 0.0 : k == 1 ? 1e-11 : 1e-10;
    const double weight = k == 2 ? 1.8 : 1.0;
    const double w = adhesive_overlap(p, K, reff, r, u, u > 0 ? K * std::pow(u, 1.5) : 0.0, weight);
    const double a = std::max(std::sqrt(0.5 * r * w), 0.01 * r);
    const double Fs = PI * 1.0 * (4 * reff * (1 - std::cos(75 * PI / 180)) + a * std::sin(75 * PI / 180));
    CHECK_CLOSE(K * std::pow(w, 1.5), K * std::pow(u, 1.5) + Fs / weight, 1e-10);
  }
}

// a start of sintering adds no strain: the density right after T_act is the density before (A74)
void test_no_jump_at_activation()
{
  // a 10 nm powder: the driving force's Hertz indentation (F_s/K)^(2/3) / l ~ 1.3 % strain, +0.024
  // in density; D0gb 1e-12 m^2/s: the necks' flow in 1 ms is below 1e-4 in density
  UnitCellSystem s = alumina();
  const double v[N_CONSTANTS] = {8.47e-30, 1e-12, 389e3, 0.5e-9, 1.28, 127.0, 1172.15, 1.0, 0.01};
  s.pairs[0].constants = fold_constants(v);
  s.pairs[0].ri = s.pairs[0].rj = 5e-9;
  s.particle_volume = 4.0 / 3.0 * PI * 1.25e-25;
  UnitCellModel m(s, UnitCellEffects(), UnitCellControl());
  // 1172.15 K reached at t = 1000 s (1 K/s from 172.15 K); samples 1 ms either side
  std::vector<double> t;
  t.push_back(999.999);
  t.push_back(1000.001);
  std::vector<UnitCellSample> out;
  CHECK(m.run(program("temperature", "K", true, 2000.0, 172.15, 2172.15), program("pressure", "Pa", false, 2000.0, 0, 0), t, out).empty());
  CHECK(out[0].rho == RHO_G);
  CHECK_NEAR(out[1].rho, RHO_G, 0.0, 2e-3);
}

// a run that cannot finish stops after MAX_STEPS with the time and each pair's state
void test_bounded_run()
{
  UnitCellControl c;
  c.max_step = 1e-6;                              // 3000 s in steps of 1 us: far beyond MAX_STEPS
  UnitCellModel m(alumina(), UnitCellEffects(), c);
  std::vector<double> t(1, 3000.0);
  std::vector<UnitCellSample> out;
  const std::string e = m.run(program("temperature", "K", true, 3000.0, 1200.0, 1300.0), program("pressure", "Pa", false, 3000.0, 0, 0), t, out);
  CHECK_CONTAINS(e, "did not finish in 400000 steps");
  CHECK_CONTAINS(e, "pair 1-1: sintering");
}

void test_checks()
{
  UnitCellSystem s = alumina();
  s.pairs[0].share = 0.5;
  CHECK_CONTAINS(UnitCellModel(s, UnitCellEffects(), UnitCellControl()).check(), "shares do not sum to 1");
  s = alumina();
  s.green_density = 1.2;
  CHECK_CONTAINS(UnitCellModel(s, UnitCellEffects(), UnitCellControl()).check(), "green_density");
  UnitCellEffects fx;
  fx.lag_time = -1.0;
  CHECK_CONTAINS(UnitCellModel(alumina(), fx, UnitCellControl()).check(), "thermal_lag");
}

}  // namespace

int main()
{
  test_elastic_compaction_by_hand();
  test_pressureless_below_activation_stays_green();
  test_lag_and_grain_samples();
  test_checks();
  test_pore_closure_factor();
  test_adhesive_overlap_by_hand();
  test_no_jump_at_activation();
  test_bounded_run();
  return check::report("test_unit_cell_model");
}
