"""compute sinter/density (Eq. 15-16) and fix sinter/press, against hand calculations."""
import math
import re

import numpy as np
import pytest

from harness import MATERIALS, liggghts_binary, material_table, materials, patch, preamble, run_liggghts

TABLE = material_table()       # examples/materials/nial_al2o3.toml: types 1 NiAl, 2 Al2O3, 3 wall
RHO_NIAL, RHO_AL2O3 = (TABLE.type(n).values["density"] for n in ("NiAl", "Al2O3"))
ALPHA_NIAL, ALPHA_AL2O3 = (TABLE.type(n).values["expansion"] for n in ("NiAl", "Al2O3"))
A = 4e-6          # lattice spacing [m]
R = 1.9e-6        # particle radius at 20 degC [m]: spheres do not touch


def lattice_script(T_kelvin: float) -> str:
    """5x5x5 simple cubic lattice, atoms 1-100 NiAl, 101-125 Al2O3: exactly 80/20 by volume."""
    return f"""{preamble()}lattice sc {A} origin 0.5 0.5 0.5
region box block 0 {5 * A} 0 {5 * A} 0 {5 * A} units box volume_limit 1e-20
create_box 3 box
create_atoms 1 box
group al2o3 id > 100
set group al2o3 type 2
set type 1 diameter {2 * R} density {RHO_NIAL}
set type 2 diameter {2 * R} density {RHO_AL2O3}
neighbor 2e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start {T_kelvin} hold 1 expansion {ALPHA_NIAL} {ALPHA_AL2O3} 0 reference 293.15
compute rho all sinter/density temp density {RHO_NIAL} {RHO_AL2O3} 0
thermo_style custom step atoms c_rho[1] c_rho[2] c_rho[3] c_rho[4] c_rho[5]
thermo_modify format float %.15g
timestep 1e-10
run 0
variable r equal c_rho
print "RHO_REL ${{r}}"
"""


@pytest.mark.parametrize("T_celsius", [20.0, 1400.0])
def test_density_eq15_eq16_on_lattice(tmp_path, T_celsius):
    run = run_liggghts(lattice_script(T_celsius + 273.15), tmp_path)
    row = run.thermo[-1].iloc[-1]
    dT = T_celsius - 20.0
    g1, g2 = 1 + ALPHA_NIAL * dT, 1 + ALPHA_AL2O3 * dT
    rho_theo = 0.8 * RHO_NIAL / g1 ** 3 + 0.2 * RHO_AL2O3 / g2 ** 3          # Eq. (16) by hand
    v0 = 4 / 3 * math.pi * R ** 3
    V_box = (5 * A) ** 3
    mass = (100 * RHO_NIAL + 25 * RHO_AL2O3) * v0
    assert row["Atoms"] == 125
    printed = [l for l in run.stdout.splitlines() if l.startswith("RHO_REL")]
    assert float(printed[0].split()[1]) == pytest.approx(row["rho[1]"], rel=1e-5)   # scalar usable between runs
    assert row["rho[2]"] == pytest.approx(rho_theo, rel=1e-12)
    assert row["rho[3]"] == pytest.approx(mass / V_box, rel=1e-12)
    assert row["rho[1]"] == pytest.approx(mass / V_box / rho_theo, rel=1e-12)   # Eq. (15)
    assert row["rho[4]"] == pytest.approx(V_box, rel=1e-12)
    assert row["rho[5]"] == pytest.approx(v0 * (100 * g1 ** 3 + 25 * g2 ** 3), rel=1e-12)
    if T_celsius == 20.0:
        assert row["rho[2]"] == pytest.approx(0.8 * RHO_NIAL + 0.2 * RHO_AL2O3, rel=1e-12)
        assert row["rho[1]"] == pytest.approx(math.pi / 6 * (2 * R / A) ** 3, rel=1e-12)


# ------------------------------------------------------------------ fix sinter/press on a packing

@pytest.fixture(scope="module")
def dense_specimen(tmp_path_factory):
    """A reduced dense NiAl-Al2O3 specimen from the generator (198 particles, periodic box). Pressed
    cold (rho_rel ~0.69), not sintered: it is checked for the box at phi only (rho_max 0, A25), which
    its two largest particles fit; the fix's reneighbouring check still guards every run."""
    from liggghts_sinter import specimen
    out = tmp_path_factory.mktemp("specimen")
    specimen.generate(out, MATERIALS / "nial_al2o3.toml", scale=0.04, seed=4, liggghts=liggghts_binary(), rho_max=0)
    return out


def specimen_setup(folder) -> str:
    """The generated specimen at room temperature with the sintering law, integrated in time."""
    return f"""{preamble()}read_data {folder / 'dense.data'}
neighbor 5e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 293.15 hold 1
fix integr all nve/sphere
"""


# start-of-run check (A25) on the present box only: the 198-particle specimen is pressed cold
PRESENT_BOX = "fix_modify press rho_max 0\n"
PRESS_PROGRAM = "start 0 ramp 30e6 time 10e-6 hold 4e-6 ramp 45e6 time 2e-6 hold 2e-6 ramp 0 time 2e-6 hold 1e-6"
BREAKS = [0, 10e-6, 14e-6, 16e-6, 18e-6, 20e-6, 21e-6]      # breakpoint times of PRESS_PROGRAM [s]


@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.mpi)])
@pytest.mark.slow
def test_press_follows_program_and_holds(tmp_path, dense_specimen, nprocs):
    dt = 5e-11
    script = f"""{specimen_setup(dense_specimen)}fix press all sinter/press {PRESS_PROGRAM} rate_max 3e4 gain 0.1
{PRESENT_BOX}timestep {dt}
thermo_style custom step time f_press[1] f_press[2] f_press[3] f_press[5] atoms
thermo_modify format float %.12g lost error
thermo 100
run {int(round(BREAKS[-1] / dt))}
"""
    run = run_liggghts(script, tmp_path, timeout=300, nprocs=nprocs)
    grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", run.log_path.read_text())
    assert math.prod(int(g) for g in grid.groups()) == nprocs      # 2 ranks: split along z, the pressed axis
    th = run.thermo[-1]
    t, target, measured = th.Time.to_numpy(), th["press[1]"].to_numpy(), th["press[2]"].to_numpy()
    assert (th.Atoms == th.Atoms.iloc[0]).all()

    def windows(t0, t1):
        """averages of the measured pressure over windows of 1 % of the segment [t0, t1]"""
        edges = np.linspace(t0, t1, 101)
        k = np.digitize(t, edges)
        return np.array([measured[k == i].mean() for i in range(1, 101) if (k == i).any()])

    for (t0, t1), p in (((BREAKS[1], BREAKS[2]), 30e6), ((BREAKS[3], BREAKS[4]), 45e6)):
        settled = windows(t0 + 0.3 * (t1 - t0), t1)       # after the first 30 % of the hold
        assert np.all(np.abs(settled / p - 1) <= 0.02), (p, settled.min(), settled.max())
        in_hold = (t >= t0) & (t <= t1)
        assert measured[in_hold].max() <= 1.05 * p, "overshoot in the hold"
    ramp = (t > BREAKS[2] + 0.1 * (BREAKS[3] - BREAKS[2])) & (t < BREAKS[3])
    # the ramp: followed within 1 % (median) and 6 % (largest); the dense packing may give way under
    # the rising load (measured: at 33 MPa sigma_zz fell by 2.5 MPa for 0.1 us while the punch
    # closed in at its fastest, then caught up), which no servo follows at once
    lag = np.abs(measured[ramp] - target[ramp]) / 45e6
    assert np.median(lag) <= 0.01 and lag.max() <= 0.06, ("ramp 30 -> 45 MPa not followed", np.median(lag), lag.max())
    assert measured[t > BREAKS[5] + 0.5e-6].max() < 0.05 * 45e6, "not unloaded"
    # segment index (f_press[5]) follows the breakpoints
    seg = th["press[5]"].to_numpy()
    assert seg[0] == 1 and np.all(np.diff(seg) >= 0) and set(seg) >= {1, 2, 3, 4, 5, 6}


def test_press_integral_unwinds_outside_the_band(tmp_path, dense_specimen):
    """PI servo (A66): the integral I integrates e dt / Ti within |e| < 0.05 and, farther out, only
    against its sign (unwinding), clamped to [-1, 1]; recomputed step by step from the outputs.
    The ramp up leaves I > 0 (the stress lags the rising set point), the fast ramp down then
    puts e far below -0.05: I must unwind there, and stay frozen once e and I agree in sign."""
    dt, Ti, gain, P = 5e-11, 1e-7, 0.1, 30e6
    script = f"""{specimen_setup(dense_specimen)}fix press all sinter/press start 0 ramp 30e6 time 2e-6 ramp 0 time 0.5e-6 hold 0.5e-6 rate_max 3e4 gain {gain} integral {Ti}
{PRESENT_BOX}timestep {dt}
thermo_style custom step f_press[1] f_press[2] f_press[7]
thermo_modify format float %.17g
thermo 10000
run 39000
thermo 1
run 16000
"""
    th = run_liggghts(script, tmp_path, timeout=300).thermo[-1]
    target, measured, I = (th[c].to_numpy() for c in ("press[1]", "press[2]", "press[7]"))
    e = (target - measured) / (gain * P)
    before, e_k = I[:-1], e[1:]
    integrates = (np.abs(e_k) < 0.05) | (e_k * before < 0)
    expected = np.where(integrates, np.clip(before + e_k * dt / Ti, -1, 1), before)
    np.testing.assert_allclose(I[1:], expected, rtol=0, atol=1e-12)
    unwinding = (np.abs(e_k) >= 0.05) & (e_k * before < 0)
    frozen = (np.abs(e_k) >= 0.05) & (e_k * before > 0)
    assert unwinding.sum() > 10 and frozen.sum() > 10, (unwinding.sum(), frozen.sum())


def test_adaptive_scale_falls_while_the_press_lags(tmp_path, dense_specimen):
    """A70: fix sinter/press on the clock of an adaptive fix sinter/temperature. At every decision
    (every 125 steps, once the window of 8 volume samples is full at step 1000) the scale falls by
    1.1 when the servo's error |p_target - p| / (gain P) after the step before exceeds servo_band,
    and rises by 1.1 otherwise (a target
    strain rate too large to bind, no cap within the run); recomputed step by step from the outputs.
    The pressure ramp in process time gets faster in simulated time as the scale rises, until the
    servo lags beyond the band: both happen."""
    dt, gain, P, band = 5e-11, 0.1, 30e6, 0.3
    temp = f"fix temp all sinter/temperature start 293.15 hold 1 time_scale 2 adapt 1e12 1e9 servo_band {band}\n"
    press = f"fix press all sinter/press clock temp start 0 ramp {P:g} time 1e-5 hold 1 rate_max 3e4 gain {gain}\n"
    script = (patch(specimen_setup(dense_specimen), "fix temp all sinter/temperature start 293.15 hold 1\n", temp)
              + press + PRESENT_BOX + f"timestep {dt}\nthermo_style custom step f_press[1] f_press[2] f_temp[11]\n"
              "thermo_modify format float %.17g\nthermo 1\nrun 6000\n")
    th = run_liggghts(script, tmp_path, timeout=300).thermo[-1].set_index("Step")
    e = ((th["press[1]"] - th["press[2]"]) / (gain * P)).abs().to_numpy()
    S = th["temp[11]"].to_numpy()
    decisions = np.arange(1000, 6001, 125)
    last = e[decisions - 1]                 # the error the press reported after the step before
    expected = np.where(last > band, np.maximum(S[decisions - 1] / 1.1, 2.0), S[decisions - 1] * 1.1)
    np.testing.assert_allclose(S[decisions], expected, rtol=1e-12)
    between = np.setdiff1d(np.arange(1, 6001), decisions)
    np.testing.assert_array_equal(S[between], S[between - 1])
    assert (S[:1000] == 2.0).all()
    print(f"decisions: {np.sum(last > band)} falls, {np.sum(last <= band)} rises; scale up to {S.max():.3g}")
    assert np.sum(last > band) >= 3 and np.sum(last <= band) >= 3


@pytest.mark.parametrize("line,words", [
    ("fix press all sinter/press start 0 ramp -5e6 time 1e-6 rate_max 1e3", ["sinter/press", "pressure must be >= 0 Pa"]),
    ("fix press all sinter/press start 0 ramp 30e6 time 1e-6", ["sinter/press", "rate_max"]),
    ("fix press all sinter/press start 0 ramp 30e6 time 1e-6 rate_max 1e3 gain -1", ["gain must be > 0"]),
    ("fix press all sinter/press start 0 ramp 30e6 time 1e-6 rate_max 1e3 servo 1", ["unknown or incomplete keyword 'servo'"]),
    ("fix press all sinter/press start 0 hold 1e-6 rate_max 1e3", ["zero throughout", "pressure_scale"]),
    (f"compute rho2 all sinter/density nofix density {RHO_NIAL:g} {RHO_AL2O3:g} 0",
     ["'nofix' is not the ID of a fix sinter/temperature"]),
    (f"compute rho2 all sinter/density temp density {RHO_NIAL:g} -{RHO_AL2O3:g} 0", ["density of type 2", f"-{RHO_AL2O3:g}"]),
    (f"compute rho2 all sinter/density temp density {RHO_NIAL:g} {RHO_AL2O3:g}", ["one density per atom type"]),
    (f"compute rho2 all sinter/density temp density {RHO_NIAL:g} {RHO_AL2O3:g} 0 volume v_nothere",
     ["volume variable 'nothere'"]),
])
def test_process_fix_input_errors(tmp_path, line, words):
    script = patch(lattice_script(293.15), "run 0\n", line + "\nthermo_style custom step c_rho\nrun 0\n")
    if "rho2" in line:
        script = patch(script, "thermo_style custom step c_rho\n", "thermo_style custom step c_rho2\n")
    run = run_liggghts(script, tmp_path, expect_fail=True)
    errors = run.error_lines()
    assert errors, run.tail()
    for w in words:
        assert w in errors[0], (w, errors[0])


def test_press_in_process_units_follows_the_temperature_clock(tmp_path):
    """fix sinter/press clock temp units process: the pressure program in MPa and min, in the
    process time of the temperature fix (time_scale 1e9: 1 min = 6e-8 s simulated), holding to
    the start of stage 3; the target at given steps by hand."""
    temp = "fix temp all sinter/temperature units process start 20 hold 2 ramp 40 rate 10 hold 1 time_scale 1e9"
    press = ("fix press all sinter/press clock temp units process start 0 ramp 30 time 1 hold stage 3 "
             "ramp 12 rate 36 rate_max 1e3")
    thermo = "thermo_style custom step f_press[1] f_press[5] f_press[6] f_temp[6]\nthermo_modify format float %.15g\nthermo 1\n"
    script = patch(patch(lattice_script(293.15),
        "fix temp all sinter/temperature start 293.15 hold 1 expansion", temp + " expansion"),
        "run 0\n", f"{press}\n{thermo}run 3000\n").split("variable r equal")[0]
    th = run_liggghts(script, tmp_path).thermo[-1].set_index("Step")
    # a step of 1e-10 s simulated is 1e-10 x 1e9 = 0.1 s of process time
    t = th.index.to_numpy() * 0.1
    np.testing.assert_allclose(th["temp[6]"], t, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(th["press[6]"], t, rtol=1e-12, atol=1e-9)
    # by hand: 0 -> 30 MPa in 60 s; held to the start of stage 3 at 2 min + 20/10 min = 240 s;
    # then 30 -> 12 MPa at 36 MPa/min = 0.6 MPa/s: 30 s, to 270 s; 12 MPa after
    p_hand = np.interp(t, [0, 60, 240, 270], [0, 30e6, 30e6, 12e6])
    np.testing.assert_allclose(th["press[1]"], p_hand, rtol=1e-9, atol=1e-3)
    assert th.loc[1200, "press[1]"] == pytest.approx(30e6, rel=1e-12)                 # 120 s: held
    assert th.loc[2500, "press[1]"] == pytest.approx(30e6 - 0.6e6 * 10, rel=1e-9)     # 250 s: ramp down
    assert list(th["press[5]"].loc[[100, 1000, 2500, 2800]]) == [1, 2, 3, 4]


@pytest.mark.parametrize("line,words", [
    ("fix press all sinter/press clock rho start 0 ramp 1 time 1 rate_max 1e3", ["clock 'rho' is not a fix sinter/temperature"]),
    ("fix press all sinter/press clock temp units process start 0 ramp 1 time 1 hold stage 7 rate_max 1e3",
     ["hold stage K", "N = 1 stages", "got 7"]),
    ("fix press all sinter/press start 0 ramp 1 time 1 hold stage 2 rate_max 1e3", ["hold stage K needs a schedule"]),
    ("fix press all sinter/press units bar start 0 ramp 1 time 1 rate_max 1e3", ["units must be si or process", "'bar'"]),
    ("fix press all sinter/press units process file pfile.txt rate_max 1e3", ["pfile.txt line 2", "'time_min p_MPa'"]),
    ("fix press all sinter/press start 0 ramp 1 time 1 rate_max 1e3 die_friction -0.5",
     ["die_friction beta", "must be in [0, 100]", "got -0.5"]),
])
def test_press_process_input_errors(tmp_path, line, words):
    (tmp_path / "pfile.txt").write_text("0 0\n1 30 MPa\n")
    script = patch(lattice_script(293.15), "run 0\n", line + "\nrun 0\n")
    errors = run_liggghts(script, tmp_path, expect_fail=True).error_lines()
    assert len(errors) == 1, errors
    for w in words:
        assert w in errors[0], (w, errors[0])


def test_press_needs_periodic_box(tmp_path):
    script = patch(patch(lattice_script(293.15), "boundary p p p", "boundary p p f"),
        "run 0\n", "fix press all sinter/press start 0 ramp 1e6 time 1e-6 rate_max 1e3\nrun 0\n")
    run = run_liggghts(script, tmp_path, expect_fail=True)
    assert "periodic in x, y and z" in run.error_lines()[0]


def test_press_restart_continues_program(tmp_path):
    """The press program time and the servo's integral are in the restart file: target pressure and
    integral term continue where they stopped."""
    press = "fix press all sinter/press start 0 ramp 30e6 time 1e-7 hold 1e-7 rate_max 1e3 integral 1e-8"
    thermo = ("thermo_style custom step f_press[1] f_press[6] f_press[7] c_rho\n"
              "thermo_modify format float %.15g\nthermo 100\n")
    first = patch(lattice_script(293.15), "run 0\n", f"{press}\n{thermo}run 600\n") + "write_restart p.restart\n"
    full = run_liggghts(patch(lattice_script(293.15), "run 0\n", f"{press}\n{thermo}run 1200\n"), tmp_path / "full")
    run_liggghts(first, tmp_path / "split")
    second = f"""read_restart p.restart
newton off
communicate single vel yes
neighbor 2e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 293.15 hold 1
{press}
compute rho all sinter/density temp density {RHO_NIAL} {RHO_AL2O3} 0
timestep 1e-10
{thermo}run 600
"""
    resumed = run_liggghts(second, tmp_path / "split").thermo[-1].set_index("Step")
    reference = full.thermo[-1].set_index("Step").loc[resumed.index]
    assert resumed.index.min() == 600 and resumed.index.max() == 1200
    np.testing.assert_allclose(resumed["press[6]"], reference["press[6]"], rtol=1e-12)
    np.testing.assert_allclose(resumed["press[1]"], reference["press[1]"], rtol=1e-9)
    assert resumed["press[1]"].iloc[-1] == pytest.approx(30e6)
    np.testing.assert_allclose(resumed["press[7]"], reference["press[7]"], rtol=1e-6)
    assert (reference["press[7]"] != 0).all(), "no integral action to restore"


@pytest.mark.slow
def test_press_die_open_and_free(tmp_path, dense_specimen):
    """Loaded in the open die, the lateral lengths stay (compressive lateral stress); with
    `fix_modify press lateral free` while unloading, all three stresses go to zero."""
    dt = 5e-11
    script = f"""{specimen_setup(dense_specimen)}fix press all sinter/press start 0 ramp 30e6 time 8e-6 hold 2e-6 ramp 0 time 4e-6 hold 4e-6 &
    rate_max 3e4 gain 0.1 pressure_scale 30e6
{PRESENT_BOX}timestep {dt}
variable szz equal f_press[2]
variable sxx equal f_press[8]
variable syy equal f_press[9]
variable Lx equal f_press[10]
variable Ly equal f_press[11]
thermo_style custom step v_szz v_sxx v_syy v_Lx v_Ly
thermo_modify format float %.12g lost error
thermo 200
run {int(round(10e-6 / dt))}
fix_modify press lateral free
run {int(round(8e-6 / dt))}
"""
    run = run_liggghts(script, tmp_path, timeout=300)
    loaded, unloaded = run.thermo[-2], run.thermo[-1]
    x0 = loaded["Lx"].iloc[0]
    assert (loaded["sxx"].iloc[-1] > 0.1 * 30e6) and (loaded["syy"].iloc[-1] > 0.1 * 30e6)
    np.testing.assert_allclose(loaded["Lx"], x0, rtol=1e-12)             # compressive: die holds
    np.testing.assert_allclose(loaded["Ly"], x0, rtol=1e-12)
    end = unloaded.iloc[-20:]
    for col in ("szz", "sxx", "syy"):
        assert np.abs(end[col]).max() < 0.01 * 30e6, (col, end[col].abs().max())
    assert unloaded["Lx"].iloc[-1] > x0                                  # ejected: springs back laterally
