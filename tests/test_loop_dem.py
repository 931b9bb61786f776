"""liggghts_sinter.loop.dem: one short DEM run driven by a Schedule with every plugin effect on,
checked against closed forms and independent numerics (thermal lag, grain growth, Janssen), and
the input errors (no run)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from liggghts_sinter.loop.dem import QUASI_STATIC_KE_EL, effect_keywords, simulate_dem
from liggghts_sinter.loop.schedule import Schedule

from harness import REPO, liggghts_binary

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"
RGAS = 8.314462618


def test_effect_keywords_in_si():
    kw = effect_keywords({"thermal_lag": {"tau_s": 30}, "grain_growth": {"n": 3, "log10_k0": 12, "Q": 5e5, "G0_um": 0.5,
                                                                        "m": 1}, "die_friction": {"beta": 0.5}})
    assert kw["temp"].split()[:3] == ["thermal_lag", "30", "grain_growth"]
    n, k0, Q, G0, m = map(float, kw["temp"].split()[3:])
    assert (n, Q, m) == (3, 5e5, 1) and k0 == pytest.approx(1e-6) and G0 == pytest.approx(0.5e-6)
    assert kw["press"] == "die_friction 0.5"
    assert effect_keywords(None) == {"temp": "", "press": ""}


def test_bad_input_is_named(tmp_path):
    with pytest.raises(ValueError, match="starts at 1000 degC"):
        simulate_dem(Schedule.constant_rate(1000, 1100, 10), ALUMINA, tmp_path, out_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown effect 'creep'"):
        simulate_dem(Schedule.constant_rate(20, 1100, 10), ALUMINA, tmp_path, effects={"creep": {}}, out_dir=tmp_path)
    with pytest.raises(ValueError, match=r"adapt: unknown keys \['tol'\]"):
        simulate_dem(Schedule.constant_rate(20, 1100, 10), ALUMINA, tmp_path, adapt={"tol": 1}, out_dir=tmp_path)
    with pytest.raises(ValueError, match="adapt rate must be >= 0"):
        simulate_dem(Schedule.constant_rate(20, 1100, 10), ALUMINA, tmp_path, adapt={"rate": -0.4}, out_dir=tmp_path)
    with pytest.raises(ValueError, match=r"adapt max 5000 must be >= the cold time scale 10000 \(10 x time_scale\)"):
        simulate_dem(Schedule.constant_rate(20, 1100, 10), ALUMINA, tmp_path, adapt={"rate": 0.4, "max": 5000},
                     out_dir=tmp_path)
    with pytest.raises(ValueError, match="no dense.data"):
        simulate_dem(Schedule.constant_rate(20, 1100, 10), ALUMINA, tmp_path / "none", out_dir=tmp_path,
                     liggghts=str(liggghts_binary()))


@pytest.mark.slow
@pytest.mark.parametrize("adapt", [None, {"rate": 0.4}], ids=["fixed", "adaptive"])
def test_short_run_with_every_effect(tmp_path, adapt):
    """320 alumina particles: loading to 5 MPa in 5 min and 1 min hold at 20 degC (as the cycle's
    stage 1), then 20 -> 960 degC at 20 K/min (cold below 899 degC). On the fixed scales and on
    the adaptive one (A70; the run then goes in chunks and its rows come on a process-time grid):
    the effects' closed forms hold on the process time either way."""
    t_heat = 940 / 20 * 60
    schedule = Schedule([0, 360, 360 + t_heat], [20, 20, 960], pressure_points=[(0, 0), (300, 5), (360 + t_heat, 5)])
    tau, beta = 120.0, 0.8
    gg = {"n": 3.0, "log10_k0": 14.0, "Q": 400e3, "G0_um": 0.5, "m": 1.0}
    curve = simulate_dem(schedule, ALUMINA, dict(scale=0.1, seed=2), params={"green_density": 0.6},
                         effects={"thermal_lag": {"tau_s": tau}, "grain_growth": gg, "die_friction": {"beta": beta}},
                         out_dir=tmp_path / "run", liggghts=str(liggghts_binary()), adapt=adapt)
    assert curve.attrs["green_density"] == pytest.approx(0.6, abs=0.02)
    # the program's last step (adaptive: the nearest one, within a step of the hot ceiling 15000 x 5e-6 s)
    assert curve["time_s"].iloc[-1] == pytest.approx(schedule.end_s, abs=0.075 if adapt else 1e-6 * schedule.end_s)
    t = curve["time_s"].to_numpy()
    # the fixed scales' steps: 1000 in the holds and above T_on = 899 degC, 10000 in the cold ramp
    fixed_steps = (360 / 1000.0 + (899 - 20) / (20 / 60) / 10000.0 + (960 - 899) / (20 / 60) / 1000.0) / (5e-11 * 1e5)
    if adapt:
        # a row at the first step at or after every 1/200 of the process time, the steps to it
        # estimated at the scale of the row before (a scale rising 10x in the first cold seconds
        # delays a few), and at the end of every run (the chunks): no gap over five intervals (measured
        # 4.1 on an AMD EPYC machine, under 4 on another); and the scale rose above those least scales:
        # fewer steps
        grid = schedule.end_s / 200
        assert np.diff(t).max() < 5.0 * grid, np.diff(t).max()
        assert len(t) >= 160, len(t)
        assert curve.attrs["steps"] < 0.5 * fixed_steps, curve.attrs
    else:
        assert curve.attrs["steps"] == pytest.approx(fixed_steps, abs=3), curve.attrs
    assert np.allclose(curve["temperature_C"], schedule.temperature_C(t), atol=1e-6)
    # thermal lag: exact first-order response to a ramp of b = 20 K/min starting at 360 s
    b = 20 / 60
    s = np.maximum(t - 360, 0)
    lagged = schedule.temperature_C(t) - b * tau * (1 - np.exp(-s / tau))
    assert np.allclose(curve["specimen_C"], lagged, atol=1e-6)
    # grain growth over the lagged temperature, integrated independently
    k0 = 10 ** gg["log10_k0"] * 1e-18
    T_of = lambda s: 273.15 + 20 + b * s - b * tau * (1 - math.exp(-s / tau))   # noqa: E731, s after 360 s
    integral, _ = quad(lambda s: math.exp(-gg["Q"] / (RGAS * T_of(s))), 0, t[-1] - 360, limit=200, epsabs=0, epsrel=1e-10)
    integral += 360 * math.exp(-gg["Q"] / (RGAS * 293.15))
    G_end = ((gg["G0_um"] * 1e-6) ** 3 + k0 * integral) ** (1 / 3) * 1e6
    assert G_end > gg["G0_um"] * 1.05                       # it grew: the check means something
    assert curve["grain_size_um"].iloc[-1] == pytest.approx(G_end, rel=1e-6)
    # die friction: the servo holds Janssen's mean pressure
    assert curve["p_set_MPa"].iloc[-1] == pytest.approx(5.0 * (1 - math.exp(-beta)) / beta, rel=1e-7)   # thermo: 8 digits
    assert curve["p_zz_MPa"].iloc[-1] == pytest.approx(curve["p_set_MPa"].iloc[-1], rel=0.05)
    assert curve["relative_density"].iloc[-1] > curve["relative_density"].iloc[0]
    # quasi-static from the heating on (the DEM stage checks the data window, after its prelude);
    # on the fixed scales the loading too (adaptive: the loose packing's loading reaches ke_el 0.085
    # as the scale climbs once its compaction slows, A70, and its first rows of heating may still
    # carry it: 0.057 at 364 s on an AMD EPYC machine), so from a minute into the heating
    assert curve[curve.time_s >= (360 if not adapt else 420)].ke_el.max() < QUASI_STATIC_KE_EL, curve.ke_el.max()
    assert curve.attrs["quasi_static"] or adapt, curve.attrs


@pytest.mark.slow
def test_schedule_run_reproduces_the_cycle_curve(tmp_path):
    """The loop's DEM forward model (lammps/in.schedule, run as the DEM stage runs it) and the cycle
    (examples/hot_press/in.cycle, which made the paper case's cycle_1400C.csv by
    make_cycle_curves.sh) are two scripts of one process: on the cycle's specimen (scale 0.1, seed 4,
    phi 0.60) with the table's own values the run lies on the shipped curve. Measured on the stage's
    adaptive time scale (2026-12-21): RMSE 0.0042, 0.663 against 0.660 after the loading, then
    within 0.0066 from 800 degC to the end of the hold (on the stage's former fixed 4000: 0.0025,
    0.648, 0.0045)."""
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.dataset import load_dataset
    from liggghts_sinter.specimen.generator import generate
    ds = load_dataset(REPO / "examples" / "measured" / "nial_al2o3_paper" / "dataset.toml")
    powder = confirm.dem_powder(ds)
    assert powder["f"] == pytest.approx(1.0) and powder["mass_scale"] == pytest.approx(1e10)   # as the cycle's specimen
    res = generate(tmp_path / "specimen", ds.material, scale=0.1, seed=4, mass_scale=1e10, log=lambda *a: None,
                   liggghts=liggghts_binary())
    assert res["ok"]
    curve = ds.curve("1400C")
    from liggghts_sinter import materials
    task = confirm.DemTask("before", "run", curve, "fitted", {}, {}, tmp_path / "specimen", tmp_path / "run",
                           confirm.DEM_TIME_SCALE, confirm.DEM_ADAPT_RATE, 0.6, materials.load(ds.material), powder,
                           str(liggghts_binary()))
    df, ke, _, _ = task.run()
    measured = curve.data.relative_density.to_numpy()
    diff = df.relative_density.to_numpy() - measured
    hot = (curve.data.temperature_C >= 800).to_numpy()
    assert float(np.sqrt(np.mean(diff ** 2))) < 0.006, diff
    assert float(np.abs(diff[hot]).max()) < 0.01, diff[hot]
