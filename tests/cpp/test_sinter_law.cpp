// sinter_law.h against hand values, independent numerical calculations (derivatives, integrals,
// bisection, the analytic relaxation of a Hertz-Maxwell element), and folded forms against the
// plain equations.
#include "check.h"
#include "sinter_law.h"

#include <cmath>

using namespace SinterLaw;

namespace {

// Simpson's rule, independent of the law's closed forms
template <class F>
double integrate(F f, double a, double b, int n = 2000)
{
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int k = 1; k < n; ++k) s += f(a + k * h) * (k % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

void test_elastic()
{
  // Eq. (2) for NiAl-Al2O3 (Table 2: 183 GPa / 0.34, 404 GPa / 0.232): 139.38 GPa (A10; the paper's
  // Table 3 gives twice that). Hand: E1 E2 / (E2 (1 - nu1^2) + E1 (1 - nu2^2)).
  const double E12 = 183e9 * 404e9 / (404e9 * (1 - 0.34 * 0.34) + 183e9 * (1 - 0.232 * 0.232));
  CHECK_CLOSE(effective_modulus(183e9, 0.34, 404e9, 0.232), E12, 1e-14);
  CHECK_CLOSE(effective_modulus(183e9, 0.34, 404e9, 0.232), 139.376577e9, 1e-8);
  CHECK_CLOSE(effective_modulus(183e9, 0.34, 183e9, 0.34), 183e9 / (2 * (1 - 0.34 * 0.34)), 1e-14);
  CHECK_CLOSE(effective_radius(1e-6, 3e-6), 0.75e-6, 1e-14);
  CHECK(min_radius(1e-6, 3e-6) == 1e-6 && min_radius(3e-6, 1e-6) == 1e-6);

  // Eq. (1): E = 1e11 Pa, r = 1e-6 m, u = 1e-8 m: 4/3 * 1e11 * 1e-3 * 1e-12 = 1.3333e-4 N
  const double K = hertz_prefactor(1e11, 1e-6);
  CHECK_CLOSE(hertz_force(K, 1e-8), 4.0 / 3.0 * 1e-4, 1e-12);
  CHECK_CLOSE(hertz_force(K, -1e-8), -hertz_force(K, 1e-8), 1e-15);   // odd continuation (A11)
  CHECK(hertz_force(K, 0.0) == 0.0);
  for (double u = 1e-10; u < 1e-7; u *= 3.1) {
    const double a_h = hertz_contact_radius(1e-6, u);
    CHECK_CLOSE(a_h, std::sqrt(1e-6 * u), 1e-15);
    CHECK_CLOSE(hertz_force_folded(1e11, a_h, u), hertz_force(K, u), 1e-13);       // folded == plain
    CHECK_CLOSE(contact_stiffness(1e11, a_h), hertz_stiffness(K, u), 1e-13);
    const double h = 1e-6 * u;                                                   // central difference
    CHECK_CLOSE(hertz_stiffness(K, u), (hertz_force(K, u + h) - hertz_force(K, u - h)) / (2 * h), 1e-8);
    CHECK_CLOSE(hertz_stiffness(K, -u), (hertz_force(K, -u + h) - hertz_force(K, -u - h)) / (2 * h), 1e-8);
    // stored energy = work of the spring force, compressed and (A11) stretched
    CHECK_CLOSE(hertz_energy(K, u), integrate([&](double s) { return hertz_force(K, s); }, 0.0, u), 1e-9);
    CHECK_CLOSE(hertz_energy(K, -u), integrate([&](double s) { return -hertz_force(K, s); }, -u, 0.0), 1e-9);
  }
}

void test_damping_and_friction()
{
  // gamma_n = -2 sqrt(5/6) beta sqrt(S m) with beta = ln(0.5) / sqrt(ln(0.5)^2 + pi^2) = -0.2154538 (e = 0.5)
  const double beta = -0.21545376196624680;
  CHECK_CLOSE(damping_coefficient(beta, 2e4, 1e-3), 2 * 0.91287092917527686 * 0.21545376196624680 * std::sqrt(20.0), 1e-14);
  CHECK(damping_coefficient(0.0, 2e4, 1e-3) == 0.0);
  CHECK_CLOSE(tangential_stiffness(7e10, 1e-7), 8 * 7e10 * 1e-7, 1e-15);
}

void test_diffusion_and_neck()
{
  // Eq. (10), (9) for NiAl-NiAl at 1400 degC (Table 2), values from a separate calculation
  const double T = 1673.15;
  const double Dgb = grain_boundary_diffusivity(2.55e-5, 185e3, T);
  CHECK_CLOSE(Dgb, 4.2763663830869e-11, 1e-10);
  const double Deff = effective_diffusivity(Dgb, 0.5e-9, 1.2e-29, T);
  CHECK_CLOSE(Deff, 1.1107287079514457e-29, 1e-10);
  // Eq. (8): eta = pi a^4 / (8 D_eff); folded mobility form equal
  CHECK_CLOSE(neck_viscosity(2e-7, Deff), PI * 1.6e-27 / (8 * 1.1107287079514457e-29), 1e-10);
  CHECK_CLOSE(neck_mobility(Deff), 2.828447428872749e-29, 1e-10);
  for (double a = 1e-9; a < 1e-5; a *= 4.7)
    CHECK_CLOSE(neck_viscosity_folded(a, neck_mobility(Deff)), neck_viscosity(a, Deff), 1e-13);

  // Eq. (11), NiAl: gamma 1.57 J/m^2, Psi 147 deg, r 1 um, a 0.2 um: 1.50716432e-5 N
  const double psi = 147.0 * PI / 180.0;
  CHECK_CLOSE(driving_force(1.57, 1e-6, 2e-7, psi), 1.5071643201298341e-05, 1e-10);
  for (double a = 0.0; a < 1e-6; a += 1.3e-7)
    CHECK_CLOSE(driving_force_folded(PI * 1.57, 1 - std::cos(0.5 * psi), std::sin(0.5 * psi), 1e-6, a),
                driving_force(1.57, 1e-6, a, psi), 1e-13);
  CHECK(driving_force_folded(0.0, 0.3, 0.9, 1e-6, 1e-7) == 0.0);   // the mixed pair's switch off (A2)

  // Eq. (12): sqrt(r u / 2) = sqrt(2e-6 * 4e-9 / 2) = 6.32456e-8; no overlap -> 0
  CHECK_CLOSE(initial_neck(2e-6, 4e-9), std::sqrt(4e-15), 1e-14);
  CHECK(initial_neck(2e-6, -1e-9) == 0.0 && initial_neck(2e-6, 0.0) == 0.0);
  // Eq. (14): a_max = r sin(Psi / 2) = 0.958820 r for 147 deg
  CHECK_CLOSE(max_neck(1e-6, psi), 0.9588197348681929e-6, 1e-12);
  // Eq. (13) over one step: a^2 + 2 r du exactly; never below the floor (A1)
  CHECK_CLOSE(grow_neck(1e-7, 2e-6, 1e-10, 1e-8), std::sqrt(1e-14 + 4e-16), 1e-14);
  CHECK(grow_neck(1e-7, 2e-6, -1e-8, 2e-8) == 2e-8);
  // many small steps of Eq. (13) add up to the same a^2 = a0^2 + 2 r (u1 - u0) as one
  double a = 5e-8;
  for (int k = 0; k < 1000; ++k) a = grow_neck(a, 2e-6, 1e-12, 1e-9);
  CHECK_CLOSE(a * a, 25e-16 + 2 * 2e-6 * 1e-9, 1e-10);
}

// Root of u_e + c s(u_e) = b with s(x) = sign(x) |x|^{3/2}, by bisection (independent of the Newton solve)
double bisect_elastic_overlap(double c, double b)
{
  double lo = std::min(0.0, b), hi = std::max(0.0, b);
  for (int k = 0; k < 200; ++k) {
    const double m = 0.5 * (lo + hi);
    const double s = m >= 0 ? m * std::sqrt(m) : -(-m) * std::sqrt(-m);
    if (m + c * s > b) hi = m; else lo = m;
  }
  return 0.5 * (lo + hi);
}

void test_maxwell()
{
  const double K = hertz_prefactor(1e11, 1e-6);   // 1.333e8 N/m^1.5
  const double u = 3e-9, uv_old = 1e-9, dt = 1e-6;
  for (double eta = 1e-6; eta < 1e12; eta *= 10.0) {   // relaxation time from << dt to >> dt
    const double c = dt * K / eta;
    const double ue = maxwell_elastic_overlap(K, eta, dt, u, uv_old);
    CHECK_CLOSE(ue, bisect_elastic_overlap(c, u - uv_old), 1e-10);
    CHECK_CLOSE(maxwell_elastic_overlap(K, eta, dt, -u, -uv_old), -ue, 1e-14);   // tension mirrors
    // backward Euler: the dashpot carries the spring force over the step, Eq. (5), (7):
    // eta (u_v,new - u_v,old) / dt = K s(u_e)  <=>  u_e + c s(u_e) = u - u_v,old
    CHECK_NEAR(ue + c * hertz_force(1.0, ue), u - uv_old, 0.0, 1e-11 * (u - uv_old));
    // a guess (the last step's u_e) changes the start of Newton, not the root: far below, near,
    // above the bounds, of the other sign
    const double guesses[] = {1e-6 * ue, 0.999 * ue, ue, 1.001 * ue, 10.0 * (u - uv_old), -ue};
    for (double guess : guesses) {
      CHECK_CLOSE(maxwell_elastic_overlap(K, eta, dt, u, uv_old, guess), ue, 1e-11);
      CHECK_CLOSE(maxwell_elastic_overlap(K, eta, dt, -u, -uv_old, -guess), -ue, 1e-11);
    }
  }
  CHECK(maxwell_elastic_overlap(K, 1.0, dt, 1e-9, 1e-9) == 0.0);

  // Relaxation at fixed overlap: du_e/dt = -(K / eta) u_e^{3/2} has u_e(t) = (u0^{-1/2} + K t / (2 eta))^{-2}.
  // Backward Euler converges to it at first order: 1e4 steps over one relaxation time -> < 1e-3.
  const double eta = 1e-2, u0 = 4e-9;
  const double tau = 2 * eta / (K * std::sqrt(u0));    // time for u0^{-1/2} to double
  const int n = 10000;
  double uv = 0.0;
  for (int k = 0; k < n; ++k) uv = u0 - maxwell_elastic_overlap(K, eta, tau / n, u0, uv);
  const double exact = 1.0 / std::pow(1.0 / std::sqrt(u0) + K * tau / (2 * eta), 2.0);
  CHECK_CLOSE(u0 - uv, exact, 1e-3);
  CHECK_CLOSE(exact, u0 / 4.0, 1e-12);
}

void test_bond()
{
  const double k = bond_stiffness(1e11, 1e-7);
  CHECK_CLOSE(k, 2e4, 1e-15);                               // 2 E a
  CHECK_CLOSE(bond_force(k, 3e-9, 1e-9), 4e-5, 1e-14);
  CHECK_CLOSE(bond_force(k, 0.0, 1e-9), -2e-5, 1e-14);       // tension
  // the rest overlap reproduces a given force at u (continuity at the switch, A12)
  CHECK_CLOSE(bond_force(k, 3e-9, bond_rest_overlap(k, 3e-9, -7e-6)), -7e-6, 1e-12);
  const double h = 1e-12;
  CHECK_CLOSE((bond_energy(k, 2e-9 + h) - bond_energy(k, 2e-9 - h)) / (2 * h), bond_force(k, 3e-9, 1e-9), 1e-6);
  CHECK(pair_code(1, 2) == 102 && pair_code(2, 1) == 102 && pair_code(2, 2) == 202 && pair_code(3, 1) == 103);
}

}  // namespace

int main()
{
  test_elastic();
  test_damping_and_friction();
  test_diffusion_and_neck();
  test_maxwell();
  test_bond();
  return check::report("test_sinter_law");
}
