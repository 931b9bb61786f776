/* ----------------------------------------------------------------------
   liggghts-sinter: C ABI of the reduced model (unit_cell_model.h) for Python (ctypes,
   liggghts_sinter/loop/reduced.py). Built as build/lib/libsinter_kernel.so next to the liggghts
   binary (CMake target sinter_kernel). Arrays are row-major doubles; SI units.
------------------------------------------------------------------------- */

#include "input_bounds.h"
#include "unit_cell_model.h"
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace SinterLaw;

namespace {
int fail(char *message, int len, const std::string &what)
{
  if (message && len > 0) {
    strncpy(message, what.c_str(), len - 1);
    message[len - 1] = '\0';
  }
  return 1;
}

std::string program(const char *quantity, const char *unit, bool positive, double max_value, int n, const double *t,
                    const double *x, PiecewiseLinearProgram &prog)
{
  prog = PiecewiseLinearProgram(quantity, unit, positive, max_value);
  for (int k = 0; k < n; ++k) {
    const std::string e = prog.add_point(t[k], x[k]);
    if (!e.empty()) return std::string(quantity) + " program: " + e;
  }
  const std::string e = prog.finish();
  return e.empty() ? e : std::string(quantity) + " program: " + e;
}
}  // namespace

extern "C" {

// the order of the per-pair material constants expected in `constants` (sinter_pair_constants.h)
int sinter_kernel_n_constants() { return N_CONSTANTS; }
// the final stage's default closure density (pore_closure.h, A73)
double sinter_kernel_default_closure_density() { return DEFAULT_CLOSURE_DENSITY; }
const char *sinter_kernel_constant_name(int k) { return k >= 0 && k < N_CONSTANTS ? CONSTANTS[k].name : ""; }

// Runs the reduced model. constants: n_pairs x N_CONSTANTS (CONSTANTS order, psi in degrees);
// pairs: n_pairs x 5 (r_i, r_j [m], E [Pa], share, pair code); closure_density: rho_c of the final
// stage (A73); effects: 8 (grain growth on (0/1),
// n, k0 [m^n/s], Q [J/mol], G0 [m], m; thermal lag tau [s] (0 off); Janssen beta (0 off));
// control: 3 (max step [s], max relative neck change, max strain step); out: n_times x 6 (t [s],
// furnace T [K], specimen T [K], rho_rel, Z, grain size [m]). Returns 0, or 1 with the message.
int sinter_kernel_run(int n_T, const double *T_t, const double *T_K, int n_p, const double *p_t, const double *p_Pa,
                      int n_pairs, const double *constants, const double *pairs, double particle_volume,
                      double green_density, double green_coordination, double closure_density,
                      const double *effects, const double *control,
                      int n_times, const double *times, double *out, char *message, int message_len)
{
  PiecewiseLinearProgram Tp("temperature", "K", true, MAX_TEMPERATURE_K), pp("pressure", "Pa", false, MAX_PRESSURE_PA);
  std::string e = program("temperature", "K", true, MAX_TEMPERATURE_K, n_T, T_t, T_K, Tp);
  if (e.empty()) e = program("pressure", "Pa", false, MAX_PRESSURE_PA, n_p, p_t, p_Pa, pp);
  if (!e.empty()) return fail(message, message_len, e);
  UnitCellSystem sys;
  for (int k = 0; k < n_pairs; ++k) {
    for (int c = 0; c < N_CONSTANTS; ++c) {
      const double *row = constants + k * N_CONSTANTS;
      const std::string m = check_constant(c, static_cast<int>(pairs[5 * k + 4]) / 100, static_cast<int>(pairs[5 * k + 4]) % 100, row[c]);
      if (!m.empty()) return fail(message, message_len, m);
    }
    UnitCellPair p;
    p.constants = fold_constants(constants + k * N_CONSTANTS);
    p.ri = pairs[5 * k];
    p.rj = pairs[5 * k + 1];
    p.E = pairs[5 * k + 2];
    p.share = pairs[5 * k + 3];
    p.code = static_cast<int>(pairs[5 * k + 4]);
    sys.pairs.push_back(p);
  }
  sys.particle_volume = particle_volume;
  sys.green_density = green_density;
  sys.green_coordination = green_coordination;
  sys.closure_density = closure_density;
  UnitCellEffects fx;
  fx.grain_growth = effects[0] != 0.0;
  fx.grain.n = effects[1];
  fx.grain.k0 = effects[2];
  fx.grain.Q = effects[3];
  fx.grain.G0 = effects[4];
  fx.grain.m = effects[5];
  fx.lag_time = effects[6];
  fx.janssen_beta = effects[7];
  UnitCellControl ctl;
  ctl.max_step = control[0];
  ctl.max_neck_change = control[1];
  ctl.max_strain_step = control[2];
  UnitCellModel model(sys, fx, ctl);
  std::vector<double> t(times, times + n_times);
  std::vector<UnitCellSample> samples;
  e = model.run(Tp, pp, t, samples);
  if (!e.empty()) return fail(message, message_len, e);
  for (int k = 0; k < n_times; ++k) {
    const UnitCellSample &s = samples[k];
    const double row[6] = {s.t, s.T_furnace, s.T, s.rho, s.Z, s.G};
    for (int c = 0; c < 6; ++c) out[6 * k + c] = row[c];
  }
  return 0;
}

}  // extern "C"
