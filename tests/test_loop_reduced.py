"""The reduced model (liggghts_sinter.loop.reduced on src_plugin/unit_cell_model.h): its C++
integration against an independent scipy solve_ivp of the same equations, the closures by hand,
the effects' direction, and the API's errors."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from liggghts_sinter import materials
from liggghts_sinter.loop.reduced import ReducedSystem, simulate_reduced
from liggghts_sinter.loop.schedule import Schedule

from harness import REPO

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"
COMPOSITE = REPO / "examples" / "materials" / "nial_al2o3.toml"
KB, RGAS = 1.380649e-23, 8.314462618



def reference_curve(schedule, d_um, rho_g, times, pressure_held):
    """One monosized alumina pair, written from the paper's equations and the model's closures
    (not from the C++): viscous overlap u_v as the state, spring Eq. (1) and the stress balance
    l (c F_el - F_s) = 6 v_p sigma / (Z rho) solved for the total overlap u at every time,
    neck a^2 = a0^2 + 2 r_min (u - u0) (Eq. 12-13), du_v/dt = F_el / eta(a) (Eq. 7-10)."""
    tab = materials.load(ALUMINA)
    R = d_um * 1e-6 / 2
    reff, rmin, l = R / 2, R, 2 * R
    E = tab.effective_modulus(1, 1)
    K = 4 / 3 * E * math.sqrt(reff)
    Om, D0, dH, delta = (tab.pair(k, 1, 1) for k in ("Omega", "D0", "dH", "delta"))
    gam, psi = tab.pair("gamma", 1, 1), math.radians(tab.pair("psi", 1, 1))
    floor = tab.neck_floor * rmin
    vp = 4 / 3 * math.pi * R ** 3
    Zg = 2 + 11 * rho_g ** 2
    c = 9 / 5 if pressure_held else 1.0

    def rho_of(u):
        return rho_g / (1 - u / l) ** 3

    def F_el(t, a, u):
        rho = rho_of(u)
        Z = Zg + 11 * (rho ** 2 - rho_g ** 2)
        sigma = schedule.pressure_MPa(t) * 1e6 * (1.0 if pressure_held else 1 / 3)
        Fs = math.pi * gam * (4 * reff * (1 - math.cos(psi / 2)) + a * math.sin(psi / 2))
        return (6 * vp * sigma / (Z * rho) / l + Fs) / c

    def ue(t, a, u):
        return (F_el(t, a, u) / K) ** (2 / 3)

    u0 = brentq(lambda u: u - ue(0.0, max(math.sqrt(0.5 * rmin * u), floor), u), 1e-16, 0.1 * l, xtol=1e-22)
    a0 = max(math.sqrt(0.5 * rmin * u0), floor)

    def neck(u):
        return math.sqrt(max(a0 ** 2 + 2 * rmin * (u - u0), floor ** 2))   # never below the floor (A1)

    def total_overlap(t, uv):
        return brentq(lambda u: u - uv - ue(t, neck(u), u), uv, uv + 0.1 * l, xtol=1e-22)

    def rhs(t, y):
        u = total_overlap(t, y[0])
        a = neck(u)
        T = schedule.temperature_C(t) + 273.15
        Deff = D0 * math.exp(-dH / (RGAS * T)) * delta * Om / (KB * T)
        eta = math.pi * a ** 4 / (8 * Deff)
        return [F_el(t, a, u) / eta]

    sol = solve_ivp(rhs, (0, times[-1]), [0.0], method="LSODA", t_eval=times, rtol=1e-9, atol=1e-16)
    assert sol.success
    return np.array([rho_of(total_overlap(t, uv)) for t, uv in zip(sol.t, sol.y[0])])


@pytest.mark.parametrize("pressure", [0.0, 30.0])
def test_kernel_integration_matches_scipy(pressure):
    schedule = Schedule.constant_rate(1000, 1450, 10, hold_min=10, pressure_MPa=pressure)
    times = np.linspace(0, schedule.end_s, 41)
    system = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[2.48], green_density=0.62)
    ours = simulate_reduced(schedule, system, times_s=times)["relative_density"].to_numpy()
    ref = reference_curve(schedule, 2.48, 0.62, times, pressure_held=pressure > 0)
    assert ref[-1] - ref[0] > 0.1                      # it densifies: the comparison means something
    # t = 0 is reported before the first step (the green density, no elastic overlap yet)
    assert ours[0] == 0.62
    assert np.max(np.abs(ours - ref)[1:]) < 2e-3
    fine = simulate_reduced(schedule, system, times_s=times, max_step_s=0.5, max_neck_change=0.002,
                            max_strain_step=1e-4)["relative_density"].to_numpy()
    assert np.max(np.abs(fine - ref)[1:]) < 1e-4       # and converges to it


def test_system_closures_by_hand():
    s = ReducedSystem.from_material_table(COMPOSITE, types=(1, 2), green_density=0.6)
    # Table 1 number means 3.97 / 2.48 um, 80/20 vol: surface fractions 0.8/3.97 : 0.2/2.48
    x1, x2 = 0.8 / 3.97, 0.2 / 2.48
    s1, s2 = x1 / (x1 + x2), x2 / (x1 + x2)
    shares = {(i, j): w for i, j, w in s.pairs()}
    assert shares[(1, 1)] == pytest.approx(s1 ** 2) and shares[(2, 2)] == pytest.approx(s2 ** 2)
    assert shares[(1, 2)] == pytest.approx(2 * s1 * s2)
    v1, v2 = math.pi / 6 * 3.97e-6 ** 3, math.pi / 6 * 2.48e-6 ** 3
    n1, n2 = 0.8 / v1, 0.2 / v2
    assert s.particle_volume() == pytest.approx((n1 * v1 + n2 * v2) / (n1 + n2))
    assert s.green_coordination == pytest.approx(2 + 11 * 0.36)


def test_effects_act_in_the_expected_direction():
    schedule = Schedule.constant_rate(1000, 1525, 10)
    system = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[2.48])
    base = simulate_reduced(schedule, system)
    lag = simulate_reduced(schedule, system, effects={"thermal_lag": {"tau_s": 300}})
    grain = simulate_reduced(schedule, system, effects={"grain_growth": {}})
    assert lag["relative_density"].iloc[-1] < base["relative_density"].iloc[-1] - 1e-3
    # lagged specimen: 10 K/min x 300 s = 50 K behind the furnace once steady (exact first-order lag)
    assert lag["specimen_C"].iloc[-1] == pytest.approx(1525 - 50 * (1 - math.exp(-3150 / 300)), abs=1e-6)
    assert grain["relative_density"].iloc[-1] < base["relative_density"].iloc[-1] - 1e-3
    assert grain["grain_size_um"].iloc[-1] > 1.0
    # die friction only lowers a pressure
    assert np.allclose(simulate_reduced(schedule, system, effects={"die_friction": {"beta": 1.0}})["relative_density"],
                       base["relative_density"])
    hp = Schedule.constant_rate(1000, 1400, 10, pressure_MPa=30)
    assert simulate_reduced(hp, system, effects={"die_friction": {"beta": 1.0}})["relative_density"].iloc[-1] < \
        simulate_reduced(hp, system)["relative_density"].iloc[-1] - 1e-3


def test_params_move_the_curve_and_bad_input_is_named():
    schedule = Schedule.constant_rate(1000, 1525, 10)
    system = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[2.48])
    tab = materials.load(ALUMINA)
    T_ref = 1673.15
    same = math.log10(tab.pair("delta", 1, 1) * tab.pair("D0", 1, 1) * math.exp(-tab.pair("dH", 1, 1) / (RGAS * T_ref)))
    base = simulate_reduced(schedule, system)
    again = simulate_reduced(schedule, system, params={"log10_dD0_ref_11": same, "T_ref_K": T_ref})
    assert np.allclose(again["relative_density"], base["relative_density"], rtol=0, atol=1e-9)
    faster = simulate_reduced(schedule, system, params={"log10_dD0_ref_11": same + 0.5, "T_ref_K": T_ref})
    assert faster["relative_density"].iloc[-1] > base["relative_density"].iloc[-1] + 0.01
    denser = simulate_reduced(schedule, system, params={"green_density": 0.65})
    assert denser["relative_density"].iloc[0] == pytest.approx(0.65)
    with pytest.raises(ValueError, match="unknown parameter 'dH_gb_12'"):
        simulate_reduced(schedule, system, params={"dH_gb_12": 3e5})
    with pytest.raises(ValueError, match="needs T_ref_K"):
        simulate_reduced(schedule, system, params={"log10_dD0_ref_11": -30})
    with pytest.raises(ValueError, match="unknown effect 'plasticity'"):
        simulate_reduced(schedule, system, effects={"plasticity": {}})
    with pytest.raises(ValueError, match="tau_s = -1.0"):
        simulate_reduced(schedule, system, effects={"thermal_lag": {"tau_s": -1}})
    with pytest.raises(ValueError, match="is a wall"):
        ReducedSystem.from_material_table(ALUMINA, types=(2,), diameters_um=[2.0])


def test_milliseconds_per_curve():
    import time
    schedule = Schedule.constant_rate(1000, 1525, 10)
    system = ReducedSystem.from_material_table(COMPOSITE, types=(1, 2))
    t0 = time.perf_counter()
    simulate_reduced(schedule, system)
    assert time.perf_counter() - t0 < 0.5
