"""The closed loop end to end through the CLI on the bundled measured data (alumina; the paper's
case) and the DEM stage on its real path. Hidden effects: tests/test_loop_battery.py."""
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.select import run_loop

from harness import REPO

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"

@pytest.mark.slow
def test_loop_on_measured_alumina_cli(tmp_path, capsys):
    out = tmp_path / "loop"
    assert cli(["loop", str(REPO / "examples/measured/alumina/dataset.toml"), "--out", str(out), "--fit", "5,20",
                "--validate", "10", "--max-nfev", "40", "--max-effects", "1", "--dem-confirm", "0"]) == 0
    text = (out / "report.md").read_text()
    for name in ("fig_curves.png", "fig_residuals.png", "before_after.csv", "points.csv", "candidates_round1.csv"):
        assert (out / name).is_file()
    assert "## Before / after" in text and "10 C/min | held-out" in text
    ds = load_dataset(REPO / "examples/measured/alumina/dataset.toml")
    import pandas as pd
    t = pd.read_csv(out / "before_after.csv")
    assert set(t.role) == {"fitted", "held-out"} and (t.rmse_after <= t.rmse_before + 1e-3).all()
    assert len(ds.curves) == 3


@pytest.mark.slow
def test_loop_paper_case_mixed_pair(tmp_path):
    """The paper's case: the mixed pair NiAl-Al2O3 (dH_gb_12, delta*D0gb_12) and the green density
    calibrated on the cycle's 1400 C curve predict its 1350 and 1300 C curves (30 MPa, 30 min)."""
    import pandas as pd
    out = tmp_path / "paper"         # 40 evaluations stop the fit short: no result (exit 1); 100 converge
    assert cli(["loop", str(REPO / "examples/measured/nial_al2o3_paper/dataset.toml"), "--out", str(out),
                "--fit", "1400C", "--validate", "1350C,1300C", "--max-nfev", "100", "--max-effects", "1",
                "--dem-confirm", "0"]) == 0
    text = (out / "report.md").read_text()
    assert "dH_gb_12" in text and "log10_dD0_ref_12" in text and "die_friction" in text   # pressed: Janssen tried
    t = pd.read_csv(out / "before_after.csv").set_index("curve")
    assert t.loc["1400C", "rmse_before"] < 0.03
    assert t.loc["1350C", "rmse_before"] < 0.03 and t.loc["1300C", "rmse_before"] < 0.05


@pytest.mark.slow
def test_dem_stage_carries_the_reduced_calibration_over_to_dem(tmp_path):
    """The DEM stage on its real path, short: "measured" curves made by DEM runs (pressureless
    Al2O3 of Table 1's sizes, 50 and 100 K/min from 20 to 1450 C, the truth one decade above the
    table's delta D0gb, noise 0.002), the reduced model calibrated on 50 K/min, the DEM stage maps
    its values onto DEM (one extraction, one refit step): the DEM runs at the mapped values follow the DEM-made curves much closer
    than DEM at the reduced model's own values, on the fitted and the held-out rate, and the mapped
    delta D0gb is the truth's within 0.25 decades. Fixed time scale 20000 (5x the stage's former fixed 4000; its
    default adapts, A70), for time: the truth curves and the stage on the same fixed scales."""
    import numpy as np
    import pandas as pd
    from liggghts_sinter.loop.calibrate import start_values
    from liggghts_sinter.loop.confirm import dem_confirm, dem_powder, dem_schedule, dem_tables
    from liggghts_sinter.loop.dataset import Curve, Dataset
    from liggghts_sinter.loop.dem import simulate_dem
    from liggghts_sinter.loop.schedule import Schedule
    from harness import liggghts_binary
    ts, rng, data = 20000.0, np.random.default_rng(3), tmp_path / "data"
    data.mkdir()
    stub = Dataset(data / "dataset.toml", "", "", ALUMINA, (1,), (2.48,), (1.0,), 0.6, 0.002, "model")
    truth = start_values(stub, 1500.0)
    truth["log10_dD0_ref_11"] += 1.0
    truth.pop("green_density")
    powder = dem_powder(stub)
    lines = ["[dataset]", 'name = "DEM-made alumina"', 'source = "test"', f'material = "{ALUMINA.as_posix()}"',
             "types = [1]", "diameters_um = [2.48]", "green_density = 0.6", "noise = 0.002", 'kind = "model"', ""]
    for rate in (50.0, 100.0):
        sched = Schedule.constant_rate(20.0, 1450.0, rate)
        curve = Curve(f"{rate:g}", None, sched, rate, pd.DataFrame({"time_s": [0.0]}))
        s, _ = dem_schedule(curve)
        d = simulate_dem(s, ALUMINA, dict(scale=0.1, seed=5, phi=0.6, phases=powder["phases"]), truth, None,
                         tmp_path / f"truth_{rate:g}", time_scale=ts * min(1.0, 5.0 / rate) * 1.0,
                         liggghts=liggghts_binary())
        rho = d.relative_density / (1.0 + powder["expansion"] * (d.specimen_C - 20.0)) ** 3
        # the pressureless servo holds the specimen free: its lag stays small against the sintering
        # stress 2 gamma_s / r of the mean particle (1.28 J/m^2, 1.24 um: 2.1 MPa) (A55)
        hot = d[d.specimen_C >= 899.0]
        lag = float(np.median(np.abs(hot.p_zz_MPa)))
        print(f"{rate:g} K/min: median |p_zz| {lag:.4f} MPa while sintering, max {hot.p_zz_MPa.abs().max():.3f}")
        assert lag < 0.05 * 2 * 1.28 / 1.24e-6 / 1e6, lag
        t = np.linspace(0.05, 1.0, 25) * sched.end_s
        pd.DataFrame({"time_s": t, "temperature_C": sched.temperature_C(t),
                      "relative_density": np.interp(t, d.time_s, rho) + rng.normal(0, 0.002, t.size)}
                     ).to_csv(data / f"c{rate:g}.csv", index=False)
        lines += ["[[curve]]", f'file = "c{rate:g}.csv"', f'label = "{rate:g} K/min"', "T_start_C = 20.0",
                  "T_end_C = 1450.0", f"rate_K_per_min = {rate}", ""]
    (data / "dataset.toml").write_text("\n".join(lines))
    ds = load_dataset(data / "dataset.toml")
    r = run_loop(ds, fit=["50"], validate=["100"], max_effects=0, max_nfev=60, log=lambda s: None)
    stage = dem_confirm(r, 0.1, tmp_path / "out", time_scale=ts, adapt_rate=0.0, halving=False, liggghts=liggghts_binary(),
                        iterations=1, refits=1, seeds=1, log=lambda s: None)
    table, runs = dem_tables(r, stage)
    t = table.set_index("curve")
    (unmapped,) = [x for x in stage.runs if x.step == "map"]
    meas = ds.curve("50").data.relative_density.to_numpy()
    rmse_unmapped = float(np.sqrt(np.mean((unmapped.curve_df.relative_density.to_numpy() - meas) ** 2)))
    mapped = r.baseline.values["log10_dD0_ref_11"] - stage.mapping["before"]["shift"]
    # the truth's delta D_gb at the loop's reference temperature (inside the data)
    R = 8.314462618
    true_ref = truth["log10_dD0_ref_11"] + truth["dH_gb_11"] / (R * np.log(10)) * (1 / 1500.0 - 1 / r.T_ref_K)
    msg = (t, rmse_unmapped, mapped, true_ref, r.T_ref_K, r.baseline.values, stage.mapping)
    assert t.loc["50 K/min", "rmse_before"] < 0.5 * rmse_unmapped and t.loc["50 K/min", "rmse_before"] < 0.015, msg
    assert t.loc["100 K/min", "rmse_before"] < 0.02, msg
    assert abs(mapped - true_ref) < 0.25, msg
    # a refit step (A71) after the mapping: the runs above are at its values, delta D_gb
    # at T_ref stays the truth's within the same band
    (refit,) = stage.mapping["before"]["refits"]
    assert abs(stage.mapping["before"]["run_values"]["log10_dD0_ref_11"] - true_ref) < 0.25, msg
    assert refit["values"]["log10_dD0_ref_11"] == pytest.approx(mapped), msg
    # at 5x the stage's time scale the runs are not quasi-static (ke_el up to ~1 where sintering
    # starts); the mapping needs only that the truth and the stage run alike. Checked: it is measured
    assert np.isfinite(runs.max_ke_el).all(), runs
