"""fix sinter/temperature (src_plugin/fix_sinter_temperature.*): the prescribed program T(t), its
outputs f_ID[1..17], programs from files, process units, the time map of time_scale (cold/hot,
split at T_on), stages and their last steps, mass scaling, restarts and the thermal expansion of
the radii, each against a hand calculation (breakpoints written out below, r = r_ref (1 + alpha
(T - Tref)))."""
import math

import numpy as np
import pandas as pd
import pytest

import liggghts_sinter
from harness import header, material_table, materials, patch, run_liggghts

# start 293.15 | heat 0.5 K/s | hold 600 s | cool in 400 s | reheat 2 K/s | cool 1.5 K/s
PROGRAM = ("start 293.15 ramp 1673.15 rate 0.5 hold 600 ramp 1273.15 time 400 "
           "ramp 1473.15 rate 2 ramp 293.15 rate 1.5")
# its breakpoints (t [s], T [K]) by hand: 1380/0.5 = 2760, +600, +400, 200/2 = 100, 1180/1.5
BREAKPOINTS = [(0.0, 293.15), (2760.0, 1673.15), (3360.0, 1673.15), (3760.0, 1273.15),
               (3860.0, 1473.15), (3860.0 + 1180.0 / 1.5, 293.15)]
SLOPES = [0.5, 0.0, -1.0, 2.0, -1.5]      # dT/dt of segments 1..5 [K/s]
# the same program as a file: comments, a blank line, inline comments
PROGRAM_FILE = """# liggghts-sinter temperature program: time_s temperature_K
0      293.15    # room temperature

2760   1673.15   # heated at 0.5 K/s
3360   1673.15   # held 600 s
3760   1273.15
3860   1473.15
4646.666666666667 293.15
"""
TABLE = material_table()                  # types 1 NiAl, 2 Al2O3, 3 wall
ALPHA = dict(enumerate(TABLE.per_type("expansion"), start=1))   # 1/K, 0 for the wall type
EXPANSION = "expansion " + " ".join(f"{a!r}" for a in ALPHA.values())
RHO = TABLE.type("NiAl").values["density"]
# (type, x, radius) of free, well separated particles
ATOMS = ((1, -6e-6, 2e-6), (2, 0.0, 1.5e-6), (3, 6e-6, 1e-6))


def program_T(t, bp=BREAKPOINTS):
    times, temps = np.array(bp).T
    return np.interp(t, times, temps)          # linear between breakpoints, last value after


def program_segment(t, bp=BREAKPOINTS):
    """1-based segment of t, segment k = [t_{k-1}, t_k); n_segments + 1 after the end."""
    return np.searchsorted(np.array(bp)[:, 0], t, side="right")


def common(atoms=ATOMS[:1]) -> str:
    s = header() + materials() + "pair_style gran model hertz tangential history\npair_coeff * *\n"
    for i, (typ, x, r) in enumerate(atoms, 1):
        s += f"create_atoms {typ} single {x} 0 0 units box\nset atom {i} diameter {2 * r} density {RHO}\n"
    return s


def outputs(fix="temp", dt=0.25, every=1, dump=0, n=5) -> str:
    cols = " ".join([f"f_{fix}"] + [f"f_{fix}[{k}]" for k in range(1, n + 1)])
    s = f"timestep {dt}\nthermo_style custom step {cols}\nthermo_modify format float %.16g\nthermo {every}\n"
    if dump:
        s += (f"dump d all custom {dump} particles.dump id type radius mass density\n"
              'dump_modify d sort id format "%d %d %.16g %.16g %.16g"\n')
    return s


def frames(folder):
    return {step: atoms.set_index("id") for step, _, atoms in liggghts_sinter.read_dump(folder / "particles.dump")}


# ------------------------------------------------------------------------------ the program


def test_program_exact_at_breakpoints_and_linear_between(tmp_path):
    """dt = 0.25 s is exact in binary, so the program time must be n*dt exactly and every
    breakpoint (but the last, 4646.67 s) falls on a step."""
    dt, steps = 0.25, 20000                       # 5000 s: past the end at 4646.67 s
    run = run_liggghts(common() + f"fix temp all sinter/temperature {PROGRAM}\n" + outputs(dt=dt)
                       + f"run {steps}\n", tmp_path)
    th = run.thermo[0]
    assert th.Step.tolist() == list(range(steps + 1))
    t = th.Step.to_numpy() * dt
    T = program_T(t)
    seg = program_segment(t)
    np.testing.assert_allclose(th["temp[3]"], t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(th["temp"], T, rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["temp[1]"], T, rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["temp[5]"], T - 273.15, rtol=0, atol=1e-9)
    assert (th["temp[2]"].to_numpy() == seg).all()
    np.testing.assert_allclose(th["temp[4]"], np.append(SLOPES, 0.0)[seg - 1], rtol=0, atol=1e-12)
    # spot values by hand: mid-ramp, each breakpoint on the grid, mid-cooling, after the end
    by_t = th.set_index(t)
    for time, T_hand, k in [(1000.0, 793.15, 1), (2760.0, 1673.15, 2), (3360.0, 1673.15, 3),
                            (3560.0, 1473.15, 3), (3760.0, 1273.15, 4), (3810.0, 1373.15, 4),
                            (3860.0, 1473.15, 5), (4000.0, 1263.15, 5), (4646.5, 293.4, 5),
                            (4646.75, 293.15, 6), (5000.0, 293.15, 6)]:
        assert by_t.loc[time, "temp"] == pytest.approx(T_hand, abs=1e-9), time
        assert by_t.loc[time, "temp[2]"] == k, time
    assert len(set(np.diff(th["temp"][t <= 2760]).round(9))) == 1     # one straight line
    assert (th["temp"][t > 4646.7] == 293.15).all()


def test_program_time_is_n_dt_for_decimal_timestep(tmp_path):
    dt = 0.1
    run = run_liggghts(common() + "fix temp all sinter/temperature start 293.15 ramp 294.15 rate 0.5 "
                       "ramp 295.15 time 1 hold 1 ramp 293.15 rate 2\n" + outputs(dt=dt) + "run 70\n", tmp_path)
    th = run.thermo[0].set_index("Step")
    bp = [(0.0, 293.15), (2.0, 294.15), (3.0, 295.15), (4.0, 295.15), (5.0, 293.15)]
    for step, k, slope in [(20, 2, 1.0), (30, 3, 0.0), (40, 4, -2.0), (50, 5, 0.0)]:
        assert program_segment(step * dt, bp) == k          # the reference itself
        assert (th.loc[step, "temp[2]"], th.loc[step, "temp[4]"]) == (k, slope), step
    np.testing.assert_allclose(th["temp[3]"], th.index * dt, rtol=0, atol=1e-15)


def test_program_file_equals_inline_program(tmp_path):
    (tmp_path / "program.txt").write_text(PROGRAM_FILE)
    dt, steps = 0.25, 20000
    script = (common() + f"fix temp all sinter/temperature {PROGRAM}\n"
              "fix tfile all sinter/temperature file program.txt\n" + patch(outputs(dt=dt),
                  "thermo_style custom step", "thermo_style custom step f_tfile f_tfile[2] f_tfile[4]")
              + f"run {steps}\n")
    th = run_liggghts(script, tmp_path).thermo[0]
    t = th.Step.to_numpy() * dt
    np.testing.assert_allclose(th["tfile"], th["temp"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["tfile"], program_T(t), rtol=0, atol=1e-9)
    assert (th["tfile[2]"] == th["temp[2]"]).all() and (th["tfile[4]"] == th["temp[4]"]).all()
    assert th["tfile"].max() == pytest.approx(1673.15, abs=1e-9)


# ------------------------------------------------------------------------------ restart


def restart_script(program: str, dt: float, n2: int) -> str:
    """Second half: what a restart file does not hold has to be given again."""
    return (f"read_restart state.restart\ncommunicate single vel yes\nnewton off\nneigh_modify delay 0\n"
            + materials() + "pair_style gran model hertz tangential history\npair_coeff * *\n"
            + f"fix temp all sinter/temperature {program}\n" + outputs(dt=dt, dump=10) + f"run {n2}\n")


@pytest.mark.parametrize("n1", [pytest.param(1234, id="mid-heating"),
                                pytest.param(27605, id="mid-hold", marks=pytest.mark.slow)])
def test_restart_continues_program_and_radii(tmp_path, n1):
    dt, n2 = 0.1, 500
    prog = f"{PROGRAM} {EXPANSION}"
    first = common(ATOMS) + f"fix temp all sinter/temperature {prog}\n" + outputs(dt=dt, dump=10)
    whole = run_liggghts(first + f"run {n1 + n2}\n", tmp_path / "whole")
    run_liggghts(first + f"run {n1}\nwrite_restart state.restart\n", tmp_path / "split")
    cont = run_liggghts(restart_script(prog, dt, n2), tmp_path / "split")

    th = cont.thermo[0].set_index("Step")
    ref = whole.thermo[0].set_index("Step").loc[th.index]
    assert th.index[0] == n1 and th.index[-1] == n1 + n2
    np.testing.assert_allclose(th["temp"], ref["temp"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["temp[3]"], ref["temp[3]"], rtol=0, atol=1e-9)
    # 1e-8 s: the summed program time drifts from n*dt by 1.5e-9 s after 28000 steps of 0.1 s
    np.testing.assert_allclose(th["temp[3]"], th.index * dt, rtol=0, atol=1e-8)
    np.testing.assert_allclose(th["temp"], program_T(th.index * dt), rtol=0, atol=1e-9)
    assert (th["temp[2]"] == ref["temp[2]"]).all()

    f_whole, f_cont = frames(tmp_path / "whole"), frames(tmp_path / "split")
    assert len(f_cont) == n2 // 10 and n1 < min(f_cont) <= n1 + 10     # dumps on multiples of 10
    for step, atoms in f_cont.items():
        T = th.loc[step, "temp"]
        for i, (typ, _, r) in enumerate(ATOMS, 1):
            assert atoms.radius[i] == pytest.approx(r * (1 + ALPHA[typ] * (T - 293.15)), rel=1e-12), (step, i)
            assert atoms.radius[i] == pytest.approx(f_whole[step].radius[i], rel=1e-12)
    assert f_cont[min(f_cont)].radius[1] / ATOMS[0][2] - 1 > 5e-4          # it did expand


def test_thermal_lag_and_grain_growth_by_hand_and_across_a_restart(tmp_path):
    """Specimen T: the exact first-order response to the 0.5 K/s ramp; grain size: an independent
    quadrature of G^3 - G0^3 = k0 int exp(-Q/RT) dt over it; both carried by the restart file."""
    from scipy.integrate import quad
    dt, n1, n2, tau = 0.1, 1234, 500, 40.0
    n, k0, Q, G0 = 3.0, 3e-12, 5e4, 1e-6      # G about doubles in the 173 s
    prog = f"{PROGRAM} thermal_lag {tau} grain_growth {n} {k0} {Q} {G0} 1"
    first = common() + f"fix temp all sinter/temperature {prog}\n" + outputs(dt=dt, n=14)
    whole = run_liggghts(first + f"run {n1 + n2}\n", tmp_path / "whole")
    run_liggghts(first + f"run {n1}\nwrite_restart state.restart\n", tmp_path / "split")
    cont = run_liggghts(restart_script(prog, dt, n2).replace(outputs(dt=dt, dump=10), outputs(dt=dt, dump=10, n=14)),
                        tmp_path / "split")
    ref = whole.thermo[0].set_index("Step")
    t = ref.index.to_numpy() * dt
    b = 0.5
    np.testing.assert_allclose(ref["temp[13]"], 293.15 + b * t, rtol=0, atol=1e-9)        # the program
    np.testing.assert_allclose(ref["temp"], 293.15 + b * t - b * tau * (1 - np.exp(-t / tau)), rtol=0, atol=1e-7)
    T_of = lambda x: 293.15 + b * x - b * tau * (1 - math.exp(-x / tau))   # noqa: E731
    I, _ = quad(lambda x: math.exp(-Q / (8.314462618 * T_of(x))), 0, t[-1], epsabs=0, epsrel=1e-11, limit=200)
    G_end = (G0 ** 3 + k0 * I) ** (1 / 3)
    assert G_end > 1.5 * G0                                     # it grew
    assert ref["temp[14]"].iloc[-1] == pytest.approx(G_end, rel=1e-7)
    th = cont.thermo[0].set_index("Step")
    np.testing.assert_allclose(th["temp"], ref.loc[th.index, "temp"], rtol=1e-13, atol=0)
    np.testing.assert_allclose(th["temp[14]"], ref.loc[th.index, "temp[14]"], rtol=1e-12, atol=0)


def test_restart_with_changed_program_warns_and_keeps_time(tmp_path):
    dt, n1 = 0.1, 1000
    run_liggghts(common() + f"fix temp all sinter/temperature {PROGRAM}\n" + outputs(dt=dt)
                 + f"run {n1}\nwrite_restart state.restart\n", tmp_path)
    cont = run_liggghts(restart_script("start 1000 hold 50 ramp 1100 rate 1", dt, 100), tmp_path)
    assert any("program differs from the one in the restart file" in line for line in cont.stdout.splitlines()
               if line.startswith("WARNING"))
    th = cont.thermo[0].set_index("Step")
    t = th.index * dt                                              # 100 .. 110 s: in the new ramp
    np.testing.assert_allclose(th["temp[3]"], t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["temp"], 1000 + (t - 50) * 1.0, rtol=0, atol=1e-9)


# ------------------------------------------------------------------------------ expansion


@pytest.mark.parametrize("tref", [None, 1273.15], ids=["Tref-default", "Tref-1273K"])
def test_expansion_radius_mass_density(tmp_path, tref):
    dt = 0.25
    prog = "start 293.15 ramp 1673.15 time 100 hold 10 ramp 1273.15 rate 4 " + EXPANSION
    prog += f" reference {tref}" if tref else ""
    run_liggghts(common(ATOMS) + f"fix temp all sinter/temperature {prog}\n"
                 + outputs(dt=dt, every=40, dump=20) + "run 1000\n", tmp_path)
    bp = [(0.0, 293.15), (100.0, 1673.15), (110.0, 1673.15), (210.0, 1273.15)]
    T_ref = tref or 293.15
    fr = frames(tmp_path)
    assert len(fr) == 51
    for step, atoms in fr.items():
        T = program_T(step * dt, bp)
        for i, (typ, _, r) in enumerate(ATOMS, 1):
            a = atoms.loc[i]
            m = RHO * 4 / 3 * math.pi * r ** 3                # set by `set density` at r_ref
            assert a.radius == pytest.approx(r * (1 + ALPHA[typ] * (T - T_ref)), rel=1e-12), (step, i)
            assert a.mass == pytest.approx(m, rel=1e-12), (step, i)
            assert a.density * 4 / 3 * math.pi * a.radius ** 3 == pytest.approx(m, rel=1e-12), (step, i)
        assert atoms.mass.sum() == pytest.approx(fr[0].mass.sum(), rel=1e-14)
    # the test means something: at the hold type 1 and 2 differ by (11.5 - 7.4)e-6 * (1673.15 - Tref)
    hot = fr[400]
    assert hot.radius[1] / 2e-6 - hot.radius[2] / 1.5e-6 == pytest.approx(4.1e-6 * (1673.15 - T_ref), rel=1e-9)
    assert hot.radius[3] == 1e-6


# ------------------------------------------------------------------------------ process units

# PROGRAM above in process units by hand: 20 degC = 293.15 K, 0.5 K/s = 30 K/min, 600 s = 10 min,
# 400 s = 20/3 min (as a rate instead: 400 K in 400 s = 60 K/min), 2 K/s = 120, 1.5 K/s = 90 K/min
PROCESS_PROGRAM = ("units process start 20 ramp 1400 rate 30 hold 10 ramp 1000 rate 60 "
                   "ramp 1200 rate 120 ramp 20 rate 90")
PROCESS_FILE = "# time_min T_C\n0 20\n46 1400\n56 1400\n62.5 1000   # 62.5 min = 3750 s\n"
PROCESS_FILE_SI = "start 293.15 ramp 1673.15 time 2760 hold 600 ramp 1273.15 time 390"


def test_process_units_equal_hand_converted_si(tmp_path):
    """units process (degC, K/min, min) and a process-unit file (time_min T_C) give the SI
    programs converted by hand, at every step."""
    (tmp_path / "program.txt").write_text(PROCESS_FILE)
    dt, steps = 0.25, 20000
    script = (common() + f"fix temp all sinter/temperature {PROGRAM}\n"
              f"fix tproc all sinter/temperature {PROCESS_PROGRAM}\n"
              "fix tfile all sinter/temperature units process file program.txt\n"
              f"fix tsi all sinter/temperature {PROCESS_FILE_SI}\n"
              + patch(outputs(dt=dt), "thermo_style custom step", "thermo_style custom step f_tproc f_tproc[2] "
                                       "f_tproc[4] f_tfile f_tfile[2] f_tsi f_tsi[2]") + f"run {steps}\n")
    th = run_liggghts(script, tmp_path).thermo[0]
    np.testing.assert_allclose(th["tproc"], th["temp"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(th["tproc"], program_T(th.Step.to_numpy() * dt), rtol=0, atol=1e-9)
    assert (th["tproc[2]"] == th["temp[2]"]).all()
    np.testing.assert_allclose(th["tproc[4]"], th["temp[4]"], rtol=0, atol=1e-12)   # K/s either way
    np.testing.assert_allclose(th["tfile"], th["tsi"], rtol=0, atol=1e-9)
    assert (th["tfile[2]"] == th["tsi[2]"]).all()
    assert th["tfile"].max() == pytest.approx(1673.15, abs=1e-9)


# ------------------------------------------------------------------------------ time scaling

# lowest sinterActivationTemperature over the type pairs of the table [K] (683 degC for NiAl-Al2O3)
T_ON = min(TABLE.pair("Tact", a.id, b.id) for a in TABLE.types for b in TABLE.types)
SCALED = ("units process start 20 hold 1 ramp 1100 rate 20 hold 5 ramp 20 rate 20 hold 1 "
          "time_scale 1000 cold 10000")
# by hand, process time [s] and simulated time [s] at the pieces' ends (S = 1000, Sc = 10000):
#   hold 60 s (hot) | 20 -> 683 degC: 663/20 min = 1989 s (cold) | 683 -> 1100: 417/20 min = 1251 s
#   (hot) | hold 300 s (hot) | 1100 -> 20: 54 min = 3240 s (cold) | hold 60 s (hot)
PROCESS_BREAKS = [0, 60, 2049, 3300, 3600, 6840, 6900]
SIM_BREAKS = [0, 0.06, 0.06 + 0.1989, 0.06 + 0.1989 + 1.251, 1.8099, 1.8099 + 0.324, 2.1939]
SCALES = [1000, 10000, 1000, 1000, 10000, 1000]
STAGE_ENDS = [0.06, 1.5099, 1.8099, 2.1339, 2.1939]          # simulated end of stages 1..5 [s]
# dt = 1e-3 s: the last step strictly before each end, the nearest step minus one (the final
# stage's end step included): 60 - 1, 1510 - 1, 1810 - 1, 2134 - 1, 2194
LAST_STEPS = [59, 1509, 1809, 2133, 2194]


def test_time_map_cold_hot_split_at_T_on(tmp_path):
    dt, steps = 1e-3, 2300
    run = run_liggghts(common() + f"fix temp all sinter/temperature {SCALED}\n"
                       + outputs(dt=dt, n=12) + f"run {steps}\n", tmp_path)
    th = run.thermo[0].set_index("Step")
    tau = th.index.to_numpy() * dt
    t_hand = np.interp(tau, SIM_BREAKS, PROCESS_BREAKS)
    inside = tau <= SIM_BREAKS[-1]
    np.testing.assert_allclose(th["temp[6]"][inside], t_hand[inside], rtol=1e-12, atol=1e-9)
    T_hand = np.interp(t_hand, PROCESS_BREAKS, [293.15, 293.15, T_ON, 1373.15, 1373.15, 293.15, 293.15])
    np.testing.assert_allclose(th["temp"][inside], T_hand[inside], rtol=0, atol=1e-8)
    # the scale of the piece each step is in (segments [start, end))
    piece = np.searchsorted(SIM_BREAKS, tau, side="right") - 1
    ok = inside & (np.abs(tau[:, None] - np.array(SIM_BREAKS)[None, :]).min(axis=1) > 1e-9)
    np.testing.assert_array_equal(th["temp[11]"][ok], np.array(SCALES)[np.minimum(piece, 5)][ok])
    # spot values by hand: T_on reached at 0.2589 s simulated = 2049 s process; 683 degC there
    assert th.loc[259, "temp[6]"] == pytest.approx(2049 + 0.1e-3 * 1000, rel=1e-12)
    assert th.loc[100, "temp[6]"] == pytest.approx(60 + 0.04 * 10000, rel=1e-12)   # cold heating
    assert th.loc[100, "temp[5]"] == pytest.approx(20 + 400 / 60 * 20, rel=1e-12)
    # the split ramp stays one stage (2); stage end steps and steps left, counted by hand
    stage_hand = np.searchsorted(LAST_STEPS, th.index.to_numpy(), side="left") + 1
    np.testing.assert_array_equal(th["temp[7]"][1:], np.minimum(stage_hand, 5)[1:])
    assert th.loc[0, "temp[7]"] == 1 and th.loc[59, "temp[7]"] == 1 and th.loc[60, "temp[7]"] == 2
    for step, last in [(0, 59), (58, 59), (59, 1509), (60, 1509), (1509, 1809), (2133, 2194), (2193, 2194)]:
        assert th.loc[step, "temp[8]"] == last, step
        assert th.loc[step, "temp[9]"] == last - step, step
    assert th.loc[2194, "temp[9]"] == 0 and th.loc[2300, "temp[8]"] == 2300
    assert (th["temp[12]"] == 2194).all()
    np.testing.assert_allclose(th["temp[10]"][inside], tau[inside] / 2.1939, rtol=1e-12)


# the same schedule with a hot scale (A65): where contacts sinter (the heating ramp above T_on and
# the hold at 1100 degC) the time runs at Sh = 4000; the room-temperature holds stay at S = 1000
HOT = SCALED + " hot 4000"
#   hold 60 s: 0.06 | cold ramp 1989 s / 1e4: 0.1989 | hot ramp 1251 s / 4000: 0.31275 |
#   hot hold 300 s / 4000: 0.075 | cooling 3240 s / 1e4: 0.324 | hold 60 s / 1000: 0.06
SIM_BREAKS_HOT = list(np.cumsum([0, 0.06, 0.1989, 0.31275, 0.075, 0.324, 0.06]))
SCALES_HOT = [1000, 10000, 4000, 4000, 10000, 1000]


def test_time_map_hot_scale_where_contacts_sinter(tmp_path):
    dt = 1e-3
    run = run_liggghts(common() + f"fix temp all sinter/temperature {HOT}\n"
                       + outputs(dt=dt, n=12) + "run 1100\n", tmp_path)
    th = run.thermo[0].set_index("Step")
    tau = th.index.to_numpy() * dt
    inside = tau <= SIM_BREAKS_HOT[-1]
    t_hand = np.interp(tau, SIM_BREAKS_HOT, PROCESS_BREAKS)
    np.testing.assert_allclose(th["temp[6]"][inside], t_hand[inside], rtol=1e-12, atol=1e-9)
    piece = np.searchsorted(SIM_BREAKS_HOT, tau, side="right") - 1
    ok = inside & (np.abs(tau[:, None] - np.array(SIM_BREAKS_HOT)[None, :]).min(axis=1) > 1e-9)
    np.testing.assert_array_equal(th["temp[11]"][ok], np.array(SCALES_HOT)[np.minimum(piece, 5)][ok])
    # 1030.65 steps to the end: the final stage's end step ceil(1030.65 - 0.5) = 1031
    assert (th["temp[12]"] == 1031).all()
    # the hot hold starts at 0.57165 s simulated = 3300 s process and runs at 4000
    assert th.loc[600, "temp[6]"] == pytest.approx(3300 + (0.6 - 0.57165) * 4000, rel=1e-12)


def test_runs_of_steps_left_end_on_the_stage_ends(tmp_path):
    """`run ${n}` with n = f_ID[9] between runs: each run ends on the stage's last step, and the
    thermo at a run's start shows the stage it begins (as the cycle script's stage column)."""
    script = (common() + f"fix temp all sinter/temperature {SCALED}\n" + outputs(dt=1e-3, every=1000, n=12)
              + "variable steps equal f_temp[9]\n" + "run ${steps}\n" * 5)
    run = run_liggghts(script, tmp_path)
    assert [int(b.Step.iloc[-1]) for b in run.thermo] == LAST_STEPS
    assert [int(b["temp[7]"].iloc[0]) for b in run.thermo] == [1, 2, 3, 4, 5]
    assert [int(b["temp[7]"].iloc[-1]) for b in run.thermo] == [1, 2, 3, 4, 5]


# adapt (A70): one particle in a fixed box, so the only strain rate is the thermal one, 3 alpha |dT/dt|
# = alpha/s at 20 K/min (alpha the largest coefficient); the scale it aims at is RATE / that
ADAPT_RATE, ADAPT_MAX = 0.3, 50000.0
ADAPT = SCALED + f" hot 1000 adapt {ADAPT_RATE} {ADAPT_MAX:g} " + EXPANSION   # hot: 1251 + 300 s at >= 1000
# runs of f_ID[15] steps until the program is done (5 stages)
RUN_TO_END = ("variable next_run equal f_temp[15]\nvariable next_stage equal f_temp[16]\nlabel again\n"
              'run ${next_run}\nif "${next_stage} <= 5" then "jump SELF again"\n')
ADAPT_OUT = ("timestep 1e-5\nthermo_style custom step f_temp[6] f_temp[5] f_temp[7] f_temp[11] f_temp[15] f_temp[16] "
             "f_temp[17]\n"
             "thermo_modify format float %.16g\nthermo 1\n")


def test_adaptive_time_scale_follows_the_strain_rate_and_keeps_the_stages(tmp_path):
    """One particle in a fixed box: the only strain rate is the thermal one, 3 alpha |dT/dt| =
    alpha/s at 20 K/min (alpha the largest coefficient). By hand: the ramps aim at RATE / that from
    their built scale (10000 cold, 1000 hot), rising by at most 1.1 every 125 steps; the hold at
    1100 degC (no strain) rises until its end meets the chunk's; the room-temperature holds keep 1000 (the first is
    shorter than a chunk, test_adaptive_time_scale_in_a_room_temperature_hold; the last, after the hot pieces, does not
    adapt). Every stage still
    ends on its programmed process time, and the process time advances by scale x dt each step. A
    run resumed from a restart written mid-chunk takes the same steps, exactly (A67, A70); resumed
    with other scales, it goes on from the saved process time at the new ones, with a warning."""
    dt = 1e-5
    aim = ADAPT_RATE / (3 * max(ALPHA.values()) * 20 / 60)
    script = common() + f"fix temp all sinter/temperature {ADAPT}\n" + ADAPT_OUT
    run = run_liggghts(script + "restart 25000 tf.*.restart\n" + RUN_TO_END, tmp_path)
    th = pd.concat(run.thermo).drop_duplicates("Step").set_index("Step")
    t, T, stage, S = th["temp[6]"], th["temp[5]"], th["temp[7]"], th["temp[11]"]
    assert len(run.thermo) > 5                                   # the stages ran in chunks
    # a step advances the process time by the scale the last step left (f_ID[11] is the scale
    # after the step's decision), but on the 5 steps that cross from one piece of the map to the next
    step_dt, s_prev = np.diff(t.to_numpy()), S.to_numpy()[:-1]
    off = ~np.isclose(step_dt, s_prev * dt, rtol=1e-6, atol=0)
    assert off.sum() <= 5, th.index[1:][off]
    # the last step of stage k: the nearest step to its programmed end, minus one (the stage end rule)
    last = [int(th.index[stage == k][-1]) for k in range(1, 6)]
    for k, step in enumerate(last[:-1]):
        end = PROCESS_BREAKS[[1, 3, 4, 5][k]]
        assert 0.5 * S[step] * dt <= end - t[step] <= 1.5 * S[step] * dt * (1 + 1e-9), (k + 1, step, t[step], end)
    assert t[last[-1]] == pytest.approx(PROCESS_BREAKS[-1], abs=1000 * dt)
    assert T[last[2]] == pytest.approx(1100.0, abs=1e-9)
    assert (th["temp[17]"] == PROCESS_BREAKS[-1]).all()
    # the scales by hand
    # the room-temperature holds keep their scale (the first: 6000 steps, one run shorter than a chunk; the last
    # follows the hot pieces)
    assert (S[stage == 1] == 1000).all() and (S[stage == 5].iloc[2:] == 1000).all()   # from its 2nd step on
    cold = (stage == 2) & (T < T_ON - 273.15 - 1)
    hot_ramp = (stage == 2) & (T > T_ON - 273.15 + 1)
    assert 10000 <= S[cold].min() <= 11000 and S[cold].max() == pytest.approx(aim, rel=1e-12)
    assert S[hot_ramp].min() >= 1000 and S[hot_ramp].iloc[-1] == pytest.approx(aim, rel=1e-12)
    assert S[stage == 4].max() == pytest.approx(aim, rel=1e-12)
    # within a piece (same stage as the step before and after, same side of T_on: a piece ends up
    # to 1.5 steps after its stage's last step) a rise is at most 1.1
    st, Tc = stage.to_numpy(), T.to_numpy() > T_ON - 273.15
    same = (st[1:] == st[:-1]) & (np.roll(st, 1)[:-1] == st[:-1]) & (Tc[1:] == Tc[:-1])
    assert (S.to_numpy()[1:] / S.to_numpy()[:-1])[same].max() <= 1.1 * (1 + 1e-12)
    # no strain in the hold: its scale rises until its end meets the end of the chunk in progress
    # (the cap) less one step: its last step is one after the chunk's (a multiple of 10000), so that
    # the next run's setup schedules the outputs of the stage's end
    assert S[stage == 3].max() > 3 * 1000 and (last[2] - 1) % 10000 == 0
    assert last[-1] < 0.3 * SIM_BREAKS[-1] / dt                  # at the built scales: 219 390 steps
    # resumed from the restart of step 25000 (in the hot heating, mid-chunk): the same steps
    resume = (f"read_restart tf.25000.restart\ncommunicate single vel yes\nnewton off\nneigh_modify delay 0\n"
              + materials() + "pair_style gran model hertz tangential history\npair_coeff * *\n"
              + f"fix temp all sinter/temperature {ADAPT}\n" + ADAPT_OUT + RUN_TO_END)
    cont = run_liggghts(resume, tmp_path)
    tc = pd.concat(cont.thermo).drop_duplicates("Step").set_index("Step")
    assert tc.index[0] == 25000 and tc.index[-1] == last[-1]
    ref = th.loc[tc.index]
    # exactly: the clock keeps the base of the run that wrote the restart (t_base + n dt)
    np.testing.assert_array_equal(tc["temp[11]"], ref["temp[11]"])
    np.testing.assert_array_equal(tc["temp[6]"], ref["temp[6]"])
    assert (tc["temp[7]"] == ref["temp[7]"]).all()
    # the same file continued without adapt, or with another hot scale: one warning, and the run goes
    # on from the saved process time at the new fix's scales (the hot heating at its built 1000, or
    # at the new floor 30000 above the aim)
    for new_fix, scale in [(ADAPT.replace(f" adapt {ADAPT_RATE} {ADAPT_MAX:g}", ""), 1000.0),
                           (ADAPT.replace(" hot 1000 ", " hot 30000 "), 30000.0)]:
        other = run_liggghts(resume.replace(ADAPT, new_fix).replace(RUN_TO_END, "run 10\n"), tmp_path)
        assert any("time scales differ from those of the run that wrote the restart file" in line
                   for line in other.stdout.splitlines() if line.startswith("WARNING")), new_fix
        to = other.thermo[0].set_index("Step")
        assert to.loc[25000, "temp[6]"] == pytest.approx(th.loc[25000, "temp[6]"], rel=1e-12)
        assert to.loc[25010, "temp[6]"] - to.loc[25000, "temp[6]"] == pytest.approx(10 * scale * dt, rel=1e-6)
        assert to.loc[25010, "temp[11]"] == scale


def test_adaptive_time_scale_in_a_room_temperature_hold(tmp_path):
    """The holds below T_on before the hot pieces (where in.cycle's press loads) adapt too, with the
    ceiling of the cold pieces (those after them, the unloading, keep their scale: the last hold of
    test_adaptive_time_scale_follows_the_strain_rate_and_keeps_the_stages). One particle in a fixed box, no strain: by hand, a 300 s hold at S = 1000 is
    30 000 steps of 1e-5 s, so its first run is a chunk of 10 000; the scale stays 1000 until the
    window is full (8 samples, the decision at step 1000), then rises by 1.1 per decision (125 steps) until the
    hold's end meets the chunk's: its last step is 10 001 (one after the chunk's), and the stage ends
    on its programmed 300 s."""
    dt = 1e-5
    program = f"units process start 20 hold 5 ramp 30 rate 20 time_scale 1000 adapt {ADAPT_RATE} 2000 cold_max 1e6 " + EXPANSION
    run = run_liggghts(common() + f"fix temp all sinter/temperature {program}\n" + ADAPT_OUT
                       + RUN_TO_END.replace("<= 5", "<= 2"), tmp_path)
    th = pd.concat(run.thermo).drop_duplicates("Step").set_index("Step")
    t, stage, S = th["temp[6]"], th["temp[7]"], th["temp[11]"]
    s1 = S[stage == 1]
    assert (s1[s1.index < 1000] == 1000).all()
    decisions = s1.index[(s1.index >= 1000) & ((s1.index - 1000) % 125 == 0)]
    early = decisions[1000 * 1.1 ** (1 + (decisions - 1000) / 125) < 3000]          # before the cap binds
    assert len(early) == 11                                      # 1000 x 1.1^11 = 2853
    np.testing.assert_allclose(s1[early], 1000 * 1.1 ** (1 + (early - 1000) / 125), rtol=1e-12)
    assert s1.max() > 3000                                       # above the hot ceiling (2000): the cold one
    # then the cap: the rest of the hold at one scale, (300 s - t) / ((10 001 - step) dt)
    steady = s1.index[s1.index > 3000]
    np.testing.assert_allclose(s1[steady], s1[steady].iloc[0], rtol=1e-9)
    last = int(s1.index[-1])
    assert last == 10001, last
    assert 0.5 * S[last] * dt <= 300.0 - t[last] <= 1.5 * S[last] * dt * (1 + 1e-9)


def test_no_time_scale_keeps_simulated_time(tmp_path):
    """Without time_scale the process time is the simulated time and the scale is 1."""
    run = run_liggghts(common() + f"fix temp all sinter/temperature {PROGRAM}\n" + outputs(dt=0.25, n=12)
                       + "run 100\n", tmp_path)
    th = run.thermo[0]
    np.testing.assert_array_equal(th["temp[6]"], th["temp[3]"])
    assert (th["temp[11]"] == 1).all()


def test_time_scale_speeds_up_the_necks_as_D0_times_S(tmp_path):
    """Two NiAl particles sintering at 1400 degC: time_scale S makes the model's mobility S times
    larger, i.e. the same contact history as D0gb x S typed in by hand (unscaled program)."""
    from two_particle import TwoParticle
    S = 1e4
    kw = dict(steps=40000, every=2000, dt=2.5e-6)
    scaled = TwoParticle(program=f"start 1673.15 hold 1e12 time_scale {S}", **kw).run(tmp_path / "scaled")
    by_hand = TwoParticle(program="start 1673.15 hold 1e9", **kw).run(tmp_path / "hand",
                                                                       variables={"D0_11": 2.55e-5 * S})
    assert len(scaled) == len(by_hand) > 10
    assert (scaled.state == by_hand.state).all()
    np.testing.assert_allclose(scaled.neck, by_hand.neck, rtol=1e-9)
    np.testing.assert_allclose(scaled.u, by_hand.u, rtol=1e-9)
    assert scaled.neck.iloc[-1] > 1.5 * scaled.neck[scaled.state == 1].iloc[0]     # the necks did grow
    unscaled = TwoParticle(program="start 1673.15 hold 1e9", **kw).run(tmp_path / "unscaled")
    assert unscaled.neck.iloc[-1] < 0.8 * scaled.neck.iloc[-1]                      # and S mattered


# ------------------------------------------------------------------------------ mass scaling


def test_mass_scale_sets_masses_once_and_survives_restart(tmp_path):
    """rmass = M rho_type 4/3 pi r^3 whatever the data said, the step dt_real sqrt(M); again after a
    restart (no second scaling), with the expansion on."""
    M, rho = 1e4, {1: 5910.0, 2: 3970.0, 3: 7850.0}
    fix = (f"fix temp all sinter/temperature start 293.15 ramp 1293.15 rate 1 mass_scale {M} density 5910 3970 7850 "
           f"timestep 2e-3 {EXPANSION}\n")
    thermo = "thermo_style custom step dt f_temp\nthermo_modify format float %.16g\nthermo 10\n"
    dump = ("dump d all custom 10 particles.dump id type radius mass density\n"
            'dump_modify d sort id format "%d %d %.16g %.16g %.16g"\n')
    first = common(ATOMS) + fix + thermo + dump + "run 50\nwrite_restart state.restart\n"
    r1 = run_liggghts(first, tmp_path)
    second = (f"read_restart state.restart\ncommunicate single vel yes\nnewton off\nneigh_modify delay 0\n"
              + materials() + "pair_style gran model hertz tangential history\npair_coeff * *\n" + fix + thermo
              + patch(dump, "particles.dump", "again.dump") + "run 50\n")
    r2 = run_liggghts(second, tmp_path)
    assert r1.thermo[0].Dt.iloc[0] == pytest.approx(2e-3 * 100, rel=1e-15)
    assert r2.thermo[0].Dt.iloc[0] == pytest.approx(2e-3 * 100, rel=1e-15)
    f1 = frames(tmp_path)
    f2 = {s: a.set_index("id") for s, _, a in liggghts_sinter.read_dump(tmp_path / "again.dump")}
    assert min(f2) == 50 and max(f2) == 100
    for fr in (f1, f2):
        for step, atoms in fr.items():
            for i, (typ, _, r) in enumerate(ATOMS, 1):
                m = 4 / 3 * math.pi * r ** 3 * M * rho[typ]            # the data said 5910 for all
                assert atoms.mass[i] == pytest.approx(m, rel=1e-12), (step, i)
                assert atoms.density[i] * 4 / 3 * math.pi * atoms.radius[i] ** 3 == pytest.approx(m, rel=1e-12)


# ------------------------------------------------------------------------------ invalid input

BAD_FILE_TIMES = "# time temperature\n0 293.15\n100 1293.15\n\n100 1393.15  # same time\n"


def case(name, program, words, file_text=None, bug=None):
    marks = [pytest.mark.xfail(strict=True, reason="BUG: " + bug)] if bug else []
    return pytest.param(program, file_text, words, id=name, marks=marks)


ERRORS = [
    case("no-program", "", ["empty", "program", "'start"]),
    case("start-only", "start 293.15", ["empty temperature program", "ramp or hold"]),
    case("segment-before-start", "ramp 1000 rate 1", ["must begin with 'start"]),
    case("start-0K", "start 0 hold 10", ["start", "temperature must be > 0 K", "got 0 K"]),
    case("ramp-to-negative", "start 293.15 ramp -5 rate 1", ["ramp", "temperature must be > 0 K", "got -5 K"]),
    case("rate-0", "start 293.15 ramp 1000 rate 0", ["ramp", "rate must be > 0 K/s", "got 0"]),
    case("rate-negative", "start 293.15 ramp 1000 rate -2", ["ramp", "rate must be > 0 K/s", "got -2"]),
    case("ramp-time-0", "start 293.15 ramp 1000 time 0", ["ramp", "duration 0 s is not > 0"]),
    case("ramp-to-same-T", "start 293.15 ramp 293.15 rate 1", ["ramp", "already at", "use hold"]),
    case("ramp-bad-mode", "start 293.15 ramp 1000 speed 1", ["ramp", "needs 'rate R'", "or 'time t'"]),
    case("hold-0", "start 293.15 hold 0", ["hold", "duration 0 s is not > 0"]),
    case("hold-negative", "start 293.15 hold -10", ["hold", "duration -10 s is not > 0"]),
    case("unknown-keyword", "start 293.15 hold 10 cool 5", ["unknown", "keyword 'cool'"]),
    case("incomplete-ramp", "start 293.15 hold 10 ramp 1000 rate", ["incomplete keyword 'ramp'"]),
    case("not-a-number", "start 293.15 hold 1O", ["hold expects a number", "'1O'"]),
    case("expansion-too-few", "start 293.15 hold 10 expansion 1e-5 1e-5",
         ["expansion needs one coefficient", "per atom type"]),
    case("expansion-too-few-then-keyword", "start 293.15 hold 10 expansion 1e-5 1e-5 reference 300",
         ["expansion expects a number", "'reference'"]),
    case("expansion-too-many", "start 293.15 hold 10 expansion 1e-5 1e-5 0 1e-5",
         ["expansion takes exactly 3 coefficients", "'1e-5'"]),
    case("expansion-negative", "start 293.15 hold 10 expansion 1e-5 -1e-5 0",
         ["expansion coefficient of type 2", "[0, 1e-3]"]),
    case("reference-0", "start 293.15 hold 10 reference 0", ["reference temperature must be > 0 K"]),
    case("file-missing", "file missing.txt", ["cannot open program file", "missing.txt"]),
    case("file-same-time", "file program.txt", ["program.txt line 5", "time must increase"], BAD_FILE_TIMES),
    case("file-time-decreases", "file program.txt", ["program.txt line 3", "time must increase", "-50 s"],
         "0 293.15\n100 1293.15\n50 1393.15\n"),
    case("file-first-not-at-0", "file program.txt", ["program.txt line 2", "first breakpoint must be at time 0"],
         "# comment\n10 293.15\n20 393.15\n"),
    case("file-three-columns", "file program.txt", ["program.txt line 2", "two numbers"], "0 293.15\n10 393.15 K\n"),
    case("file-negative-T", "file program.txt", ["program.txt line 2", "must be > 0 K"], "0 293.15\n10 -5\n"),
    case("file-one-point", "file program.txt", ["empty temperature program"], "# only a start\n0 293.15\n"),
    case("unknown-unit", "units celsius start 20 hold 1", ["units must be si or process", "'celsius'"]),
    case("process-file-malformed", "units process file program.txt",
         ["program.txt line 3", "expected two numbers 'time_min T_C'"], "# time_min T_C\n0 20\n5 1000 degC\n"),
    case("process-file-time-decreases", "units process file program.txt",
         ["program.txt line 3", "time must increase", "-60 s"], "0 20\n2 1000\n1 500\n"),
    case("process-below-0K", "units process start -300 hold 1", ["temperature must be > 0 K", "got -26.85 K"]),
    case("time-scale-0", "start 293.15 hold 10 time_scale 0", ["time_scale must be > 0", "got 0"]),
    case("time-scale-negative", "start 293.15 hold 10 time_scale -5", ["time_scale must be > 0", "got -5"]),
    case("cold-scale-0", "start 293.15 hold 10 time_scale 10 cold 0", ["time_scale cold must be > 0"]),
    case("hot-scale-0", "start 293.15 hold 10 time_scale 10 hot -1", ["time_scale hot must be > 0"]),
    case("cold-without-T_on", "UNFIX start 293.15 hold 10 time_scale 10 cold 100",
         ["cold/hot needs the activation temperatures", "sinterActivationTemperature"]),
    case("hot-without-T_on", "UNFIX start 293.15 hold 10 time_scale 10 hot 100",
         ["cold/hot needs the activation temperatures", "sinterActivationTemperature"]),
    case("adapt-too-few", "start 1673.15 hold 10 time_scale 10 adapt 0.2",
         ["syntax is 'time_scale S [cold Sc] [hot Sh] adapt RATE SMAX [cold_max SMAXc] [servo_band B]'"]),
    case("adapt-negative", "start 1673.15 hold 10 time_scale 10 adapt -1 100", ["target strain rate must be > 0", "got -1"]),
    case("adapt-not-a-number", "start 1673.15 hold 10 time_scale 10 adapt fast 100", ["adapt RATE expects a number", "'fast'"]),
    case("adapt-ceiling-below-hot", "start 1673.15 hold 10 time_scale 10 hot 100 adapt 0.2 50",
         ["largest scale SMAX must be >= the time_scale, cold and hot scales (100)", "got 50"]),
    case("adapt-cold-max-below-smax", "start 1673.15 hold 10 time_scale 10 adapt 0.2 100 cold_max 50",
         ["largest scale of the cold pieces (cold_max) must be >= SMAX (100)", "got 50"]),
    case("adapt-cold-max-missing", "start 1673.15 hold 10 time_scale 10 adapt 0.2 100 cold_max",
         ["cold_max needs a value"]),
    case("adapt-servo-band-0", "start 1673.15 hold 10 time_scale 10 adapt 0.2 100 cold_max 200 servo_band 0",
         ["servo_band must be in (0, 1]", "got 0"]),
    case("adapt-servo-band-above-1", "start 1673.15 hold 10 time_scale 10 adapt 0.2 100 servo_band 1.5",
         ["servo_band must be in (0, 1]", "got 1.5"]),
    case("adapt-servo-band-missing", "start 1673.15 hold 10 time_scale 10 adapt 0.2 100 servo_band",
         ["servo_band needs a value"]),
    case("adapt-without-T_on", "UNFIX start 293.15 hold 10 time_scale 10 adapt 0.2 100",
         ["needs the activation temperatures", "sinterActivationTemperature"]),
    case("mass-scale-0", "start 293.15 hold 10 mass_scale 0 density 1 1 1", ["mass_scale must be > 0"]),
    case("mass-scale-no-density", "start 293.15 hold 10 mass_scale 10 5910 3970 0",
         ["syntax is 'mass_scale M density rho1 .. rho3'"]),
    case("mass-scale-too-few", "start 293.15 hold 10 mass_scale 10 density 5910 3970",
         ["syntax is 'mass_scale M density rho1 .. rho3'"]),
    case("mass-scale-density-0", "start 293.15 hold 10 mass_scale 10 density 5910 0 1",
         ["mass_scale density must be > 0", "got 0"]),
    case("timestep-negative", "start 293.15 hold 10 timestep -1", ["timestep must be > 0"]),
    case("hold-stage-without-clock", "start 293.15 hold 10 hold stage 2", ["hold stage K needs a schedule"]),
    case("thermal-lag-0", "start 293.15 hold 10 thermal_lag 0", ["thermal_lag tau", "must be > 0", "got 0"]),
    case("grain-growth-too-few", "start 293.15 hold 10 grain_growth 3 1e-18 5e5", ["syntax is 'grain_growth n k0 Q G0 m'"]),
    case("grain-growth-bad-n", "start 293.15 hold 10 grain_growth 0.5 1e-18 5e5 1e-6 1", ["grain_growth n", "[1, 10]"]),
    case("grain-growth-G0-0", "start 293.15 hold 10 grain_growth 3 1e-18 5e5 0 1", ["grain_growth G0", "(0, 1e-2)"]),
]


@pytest.mark.parametrize("program,file_text,words", ERRORS)
def test_invalid_input_fails_with_one_clear_error(tmp_path, program, file_text, words):
    if file_text is not None:
        (tmp_path / "program.txt").write_text(file_text)
    unfix = "unfix s_Tact\n" if program.startswith("UNFIX ") else ""     # no activation temperatures
    program = program.replace("UNFIX ", "")       # a marker, in some programs only
    run = run_liggghts(common() + unfix + f"fix temp all sinter/temperature {program}\n" + outputs() + "run 10\n",
                       tmp_path, expect_fail=True)
    errors = run.error_lines()
    assert len(errors) == 1, errors                               # one rank: one ERROR line
    assert "fix sinter/temperature" in errors[0], errors[0]
    for w in words:
        assert w in errors[0], (w, errors[0])
