"""The reduced model (liggghts_sinter.loop.reduced on src_plugin/unit_cell_model.h): its C++
integration against an independent scipy solve_ivp of the same equations, the closures by hand,
the effects' direction, and the API's errors."""
import math
from pathlib import Path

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
    neck a^2 = a0^2 + 2 r_min (u - u0) (Eq. 12-13), du_v/dt = F_el / eta(a) (Eq. 7-10) with the
    final stage's eta / ((1 - rho)/(1 - 0.92)) above rho 0.92 (A73); the strain counts from the
    overlap u_s that carries F_s / c alone at the start (the green state's adhesion, A74)."""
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
        return rho_g / (1 - (u - u_s) / l) ** 3

    def F_el(t, a, u):
        rho = rho_of(u)
        Z = Zg + 11 * (rho ** 2 - rho_g ** 2)
        sigma = schedule.pressure_MPa(t) * 1e6 * (1.0 if pressure_held else 1 / 3)
        Fs = math.pi * gam * (4 * reff * (1 - math.cos(psi / 2)) + a * math.sin(psi / 2))
        return (6 * vp * sigma / (Z * rho) / l + Fs) / c

    def ue(t, a, u):
        return (F_el(t, a, u) / K) ** (2 / 3)

    def adhesion(u):          # Hertz overlap of F_s / c alone at the neck of that overlap (Eq. 11-12)
        Fs = math.pi * gam * (4 * reff * (1 - math.cos(psi / 2)) + max(math.sqrt(0.5 * rmin * u), floor) * math.sin(psi / 2))
        return u - (Fs / c / K) ** (2 / 3)

    u_s = brentq(adhesion, 1e-16, 0.1 * l, xtol=1e-22)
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
        rho = rho_of(u)
        closure = 1.0 if rho <= 0.92 else (1 - rho) / (1 - 0.92)
        eta = math.pi * a ** 4 / (8 * Deff)
        return [F_el(t, a, u) / eta * closure]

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


# --- physical by construction, and never a hang (A73, A74) -----------------------------------------

ONE_TYPE = """[sintering]
mixing = "none"
neck_floor = 0.01
[contact]
restitution = 0.5
friction = 0.3
wall_friction = 0.1
[types.X]
id = 1
E = {E}
nu = 0.33
density = 7220.0
expansion = 12.5e-6
Omega = 1.327e-29
D0 = {D0}
dH = {dH}
delta = 0.5e-9
gamma = {gamma}
psi = {psi}
Tact = {Tact}
drive = 1
"""


def one_type_table(folder, E=200e9, D0=2.6e4, dH=500e3, gamma=1.0, psi=150.0, Tact=1073.15):
    path = Path(folder) / "table.toml"
    path.write_text(ONE_TYPE.format(E=E, D0=D0, dH=dH, gamma=gamma, psi=psi, Tact=Tact))
    return path


def test_the_hang_reproducer_returns_at_once(tmp_path):
    """A 10 nm powder whose sampled time sits 0.13 s after T_act: the step was halved below the
    time's resolution and never advanced (30 min in a loop run). Now it returns at once."""
    import time
    system = ReducedSystem.from_material_table(one_type_table(tmp_path), types=(1,), diameters_um=[0.01],
                                               green_density=0.601)
    schedule = Schedule.constant_rate(50, 1350, 10.482)
    params = {"dH_gb_11": 500e3, "log10_dD0_ref_11": -25.0, "T_ref_K": 1430.0}
    for t_out in (4293.07, 4293.2, 4294.0):
        t0 = time.perf_counter()
        rho = simulate_reduced(schedule, system, params, times_s=[0.0, t_out]).relative_density
        assert time.perf_counter() - t0 < 1.0
        assert 0.601 <= rho.iloc[1] < 0.61


@pytest.mark.parametrize("table", [dict(), dict(D0=9.751, dH=389e3, gamma=1.28, psi=127.0, Tact=1172.15),
                                   dict(E=400e9, psi=100.0, Tact=900.0), dict(gamma=2.5, psi=179.0)],
                         ids=["nano-steel-like", "alumina-constants", "stiff-low-psi", "high-gamma-psi-179"])
def test_density_stays_physical_over_a_grid(tmp_path, table):
    """Over particle sizes 10 nm - 3 um, heating rates 1 - 50 K/min, 0 and 100 MPa: the density
    never passes 1 (the final stage, A73); where sintering starts it has no step: with the
    table's diffusion slowed so that no neck flows near T_act, the density within 1e-4 s of T_act
    moves by less than a tenth of the driving force's elastic indentation (the old jump, A74); with
    the table's own diffusion it moves less the closer the samples are (continuous, however steep)."""
    Tact_C = table.get("Tact", 1073.15) - 273.15
    for d_um in (0.01, 0.3, 3.0):
        for rate in (1.0, 50.0):
            for p in (0.0, 100.0):
                s = Schedule.constant_rate(20, 1700, rate, hold_min=60, pressure_MPa=p)
                t_act = (Tact_C - 20) / rate * 60
                near = [t_act - 1e-2, t_act - 1e-4, t_act - 1e-6, t_act + 1e-6, t_act + 1e-4, t_act + 1e-2]
                times = np.sort(np.concatenate([np.linspace(0, s.end_s, 200), near]))
                k = [int(np.searchsorted(times, x)) for x in near]
                for slow in (False, True):
                    path = one_type_table(tmp_path, **dict(table, D0=table.get("D0", 2.6e4) * (1e-12 if slow else 1.0)))
                    system = ReducedSystem.from_material_table(path, types=(1,), diameters_um=[d_um], green_density=0.6)
                    rho = simulate_reduced(s, system, times_s=times).relative_density.to_numpy()
                    case = (d_um, rate, p, slow, rho[k])
                    assert np.all(np.isfinite(rho)) and rho.max() <= 1.0 + 1e-12, case
                    if slow:
                        tab = materials.load(path)
                        r = d_um * 1e-6 / 2
                        K = 4 / 3 * tab.effective_modulus(1, 1) * math.sqrt(r / 2)
                        Fs = math.pi * tab.pair("gamma", 1, 1) * 4 * (r / 2) * (1 - math.cos(math.radians(tab.pair("psi", 1, 1)) / 2))
                        jump = 3 * 0.6 * (Fs / K) ** (2 / 3) / (2 * r)      # strain (F_s/K)^(2/3) / l of the density
                        assert abs(rho[k[4]] - rho[k[1]]) < max(0.1 * jump, 1e-5), (case, jump)
                    else:
                        wide, narrow = rho[k[5]] - rho[k[0]], rho[k[3]] - rho[k[2]]
                        assert narrow <= max(0.5 * wide, 1e-5), case


hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings, strategies as st   # noqa: E402


@st.composite
def programs(draw):
    """A furnace program of 1-5 segments (ramps up or down at 0.5-100 K/min, holds) from 20-1400 C,
    each with a punch pressure of 0-100 MPa stepped at its start."""
    T, t, p = [draw(st.floats(20.0, 1400.0))], [0.0], [draw(st.sampled_from([0.0, 0.0, 30.0, 100.0]))]
    for _ in range(draw(st.integers(1, 5))):
        if draw(st.booleans()):
            T_next = draw(st.floats(20.0, 1700.0))
            rate = draw(st.floats(0.5, 100.0))
            dt = max(abs(T_next - T[-1]) / rate * 60.0, 1.0)
        else:
            T_next, dt = T[-1], draw(st.floats(1.0, 7200.0))
        t.append(t[-1] + dt)
        T.append(T_next)
        p.append(draw(st.sampled_from([p[-1], 0.0, 30.0])))
    return Schedule(t, T, p)


@st.composite
def tables(draw):
    return dict(E=draw(st.floats(50e9, 500e9)), D0=10 ** draw(st.floats(-8.0, 8.0)), dH=draw(st.floats(150e3, 700e3)),
                gamma=draw(st.floats(0.2, 3.0)), psi=draw(st.floats(60.0, 180.0)), Tact=draw(st.floats(600.0, 1700.0)))


@pytest.mark.timeout(600, method="thread")      # a hang fails the test instead of the suite
@settings(max_examples=60, deadline=None, derandomize=True)
@given(schedule=programs(), table=tables(), d_um=st.floats(0.005, 50.0), green=st.floats(0.3, 0.9),
       offsets=st.lists(st.sampled_from([-1e-3, -1e-9, 0.0, 1e-9, 1e-6, 1e-3]), min_size=1, max_size=3))
def test_every_program_returns_in_a_second(tmp_path_factory, schedule, table, d_um, green, offsets):
    """Random programs, tables within their bounds and output times at and near every breakpoint:
    every prediction returns (or raises ValueError naming the problem) within a second, finite
    and at most full density."""
    import time
    folder = tmp_path_factory.mktemp("t")
    system = ReducedSystem.from_material_table(one_type_table(folder, **table), types=(1,), diameters_um=[d_um],
                                               green_density=green)
    bends = np.concatenate([seg_times for seg_times in (schedule.temperature_points[0], schedule.pressure_points[0])])
    times = np.unique(np.clip(np.concatenate([bends + o for o in offsets] + [np.linspace(0, schedule.end_s, 20)]),
                              0.0, schedule.end_s))
    t0 = time.perf_counter()
    try:
        rho = simulate_reduced(schedule, system, times_s=times).relative_density.to_numpy()
    except ValueError as exc:
        assert str(exc).startswith("reduced model:"), exc
        rho = None
    assert time.perf_counter() - t0 < 1.0, (schedule, table, d_um, green)
    if rho is not None:
        assert np.all(np.isfinite(rho)) and rho.max() <= 1.0 + 1e-12 and rho.min() > 0
