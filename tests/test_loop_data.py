"""The loop's inputs and statistics without a forward model: the strict measured-curve reader and
the dataset description (one ERROR naming file and line), the measurement effects against an
independent derivation, and the residual diagnostics on series of known statistics."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.measurement import apply_measurement
from liggghts_sinter.loop.residuals import diagnose, effective_points
from liggghts_sinter.readers import ReadError, read_measured_curve

from harness import MEASURED, REPO

ALUMINA_DS = REPO / "examples" / "measured" / "alumina" / "dataset.toml"
HEADER = "time_s,temperature_C,relative_density\n"


def write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, line, words", [
    ("temperature_C,density\n1000,0.6\n", 1, "missing column(s) relative_density"),
    (HEADER + "0,1000,0.6\n60,1010,abc\n", 3, "relative_density is not a number"),
    (HEADER + "0,1000,0.6\n60,1010,1.02\n", 3, "outside (0, 1]"),
    (HEADER + "0,1000,0.6\n60,1010,0\n", 3, "outside (0, 1]"),
    (HEADER + "0,1000,0.6\n60,1010,0.61\n60,1020,0.62\n", 4, "does not increase"),
    (HEADER + "0,1000,0.6\n60,,0.61\n", 3, "temperature_C is not a number"),
    ("temperature_C,relative_density,pressure_MPa\n1000,0.6,-1\n", 2, "pressure_MPa -1 is outside [0, 10000] MPa"),
    ("temperature_C,relative_density\n", 2, "no rows"),
])
def test_bad_measured_csv_names_file_and_line(tmp_path, text, line, words):
    p = write(tmp_path / "m.csv", text)
    with pytest.raises(ReadError) as e:
        read_measured_curve(p)
    assert e.value.line == line and words in str(e.value) and str(p) in str(e.value)


def test_measured_csv_optional_columns(tmp_path):
    d = read_measured_curve(write(tmp_path / "m.csv", "temperature_C,relative_density,note\n1000,0.6,x\n1010,0.61,y\n"))
    assert list(d.columns) == ["time_s", "temperature_C", "relative_density", "pressure_MPa"]
    assert d.time_s.isna().all() and (d.pressure_MPa == 0).all() and d.relative_density.iloc[1] == 0.61


def dataset_text(csv="m.csv", **curve):
    c = {"file": f'"{csv}"', "T_start_C": 1000.0, "T_end_C": 1100.0, "rate_K_per_min": 10.0, **curve}
    return ("[dataset]\nname = \"t\"\nsource = \"test\"\nmaterial = \"" + str(REPO / "examples/materials/alumina.toml")
            + "\"\ntypes = [1]\ndiameters_um = [0.3]\ngreen_density = 0.6\nkind = \"digitised\"\n\n[[curve]]\n"
            + "".join(f"{k} = {v}\n" for k, v in c.items()))


def test_dataset_times_from_the_ramp(tmp_path):
    write(tmp_path / "m.csv", "temperature_C,relative_density\n1000,0.6\n1050,0.62\n1100,0.7\n")
    ds = load_dataset(write(tmp_path / "d.toml", dataset_text()))
    c = ds.curves[0]
    assert np.allclose(c.data.time_s, [0.0, 300.0, 600.0])       # (T - T_start) / (10 K/min)
    assert ds.curve("10") is c and ds.curve("m") is c and ds.pair == "11"


@pytest.mark.parametrize("csv, curve, words", [
    ("temperature_C,relative_density\n1000,0.6\n1150,0.7\n", {}, "m.csv, line 3: temperature_C 1150 is outside the program"),
    ("temperature_C,relative_density\n1000,0.6\n990,0.7\n", {"T_start_C": 980.0}, "m.csv, line 3: temperature_C does not increase"),
    (HEADER + "0,1000,0.6\n900,1090,0.7\n", {}, "m.csv, line 3: time_s 900 is outside the program"),
    (HEADER + "0,1000,0.6\n60,1050,0.7\n", {}, "m.csv, line 3: temperature_C 1050 at time_s 60 differs from the program"),
    ("temperature_C,relative_density\n1000,0.6\n", {"rate_K_per_min": 0.0}, "rate_K_per_min = 0.0 is outside (0, 10000] K/min"),
    ("temperature_C,relative_density\n1000,0.6\n", {"colour": '"red"'}, "unknown key 'colour'"),
])
def test_bad_dataset_stops_with_one_error(tmp_path, capsys, csv, curve, words):
    write(tmp_path / "m.csv", csv)
    d = write(tmp_path / "d.toml", dataset_text(**curve))
    assert cli(["loop", str(d), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: ") and words in err[0], err


def test_missing_dataset_keys_and_files(tmp_path):
    with pytest.raises(ValueError, match="needs a green_density"):
        load_dataset(write(tmp_path / "d.toml", dataset_text().replace("green_density = 0.6\n", "")))
    with pytest.raises(ValueError, match="file 'nope.csv' not found"):
        load_dataset(write(tmp_path / "d.toml", dataset_text(csv="nope.csv")))
    with pytest.raises(ValueError, match="not valid TOML"):
        load_dataset(write(tmp_path / "d.toml", "[dataset\n"))


def test_shared_alumina_dataset_reads():
    ds = load_dataset(ALUMINA_DS)
    assert [c.rate_K_per_min for c in ds.curves] == [5.0, 10.0, 20.0]
    assert ds.curves[0].path == (MEASURED / "alumina" / "alumina_5Cpm.csv").resolve()
    for c in ds.curves:                          # every point on its ramp from 1000 C
        assert np.allclose(c.data.time_s, (c.data.temperature_C - 1000.0) / c.rate_K_per_min * 60.0)


def test_dilatometer_expansion_from_lengths():
    """Independent route: a specimen of true density rho has length L = L0 (rho0/rho)^(1/3); with
    its expansion left in the record reads L (1 + alpha dT); density from that length."""
    T = np.array([1000.0, 1200.0, 1400.0])
    rho = np.array([0.6, 0.75, 0.95])
    alpha, T0, rho0, L0 = 8e-6, 1000.0, 0.6, 10.0
    L_record = L0 * (rho0 / rho) ** (1 / 3) * (1 + alpha * (T - T0))
    expected = rho0 * (L0 / L_record) ** 3
    curve = pd.DataFrame({"time_s": [0, 1, 2], "temperature_C": T, "relative_density": rho})
    got = apply_measurement(curve, {"dilatometer_expansion": {"alpha_per_K": alpha}}, T0).relative_density
    assert np.allclose(got, expected, rtol=1e-12)
    scaled = apply_measurement(curve, {"theoretical_density": {"factor": 0.97}, "grain_growth": {}}, T0)
    assert np.allclose(scaled.relative_density, 0.97 * rho)          # forward effects are not applied here


def test_effective_points_of_ar1():
    rng = np.random.default_rng(3)
    phi, n = 0.6, 4000
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    assert effective_points(x) == pytest.approx(n * (1 - phi) / (1 + phi), rel=0.1)
    assert effective_points(rng.normal(size=n)) > 0.9 * n


def residual_table(r, T):
    n = len(r) // 2
    return pd.DataFrame({"curve": ["a"] * n + ["b"] * (len(r) - n), "rate_K_per_min": [5.0] * n + [20.0] * (len(r) - n),
                         "time_s": np.r_[np.arange(n), np.arange(len(r) - n)] * 60.0, "temperature_C": T,
                         "measured": 0.6 + 0.3 * (T - T.min()) / np.ptp(T), "residual": r})


def test_diagnose_noise_and_systematic():
    rng = np.random.default_rng(5)
    T = np.r_[np.linspace(1000, 1500, 40), np.linspace(1000, 1500, 40)]
    white = diagnose(residual_table(rng.normal(0, 0.004, 80), T), 0.004, 3)
    assert not white["systematic"] and white["verdict"] == "consistent with noise"
    bent = diagnose(residual_table(0.012 * np.sin((T - 1000) / 500 * np.pi) + rng.normal(0, 0.004, 80), T), 0.004, 3)
    assert bent["systematic"] and "autocorrelated" in bent["verdict"]
    assert (bent["per_curve"].durbin_watson < 1.0).all() and (white["per_curve"].durbin_watson > 1.4).all()
    tilt = diagnose(residual_table(2e-5 * (T - 1250) + rng.normal(0, 0.004, 80), T), 0.004, 3)
    assert "trend against temperature_C" in tilt["verdict"]


def test_dem_stage_schedule_starts_at_room_temperature():
    """A curve from 1000 C at 5 K/min gets a heating ramp from 20 C at 5 K/min (196 min) before it;
    a pressed curve from 20 C a 5-min loading ramp at 20 C; the data's times then follow the
    prelude (hand-computed breakpoints)."""
    from liggghts_sinter.loop.confirm import LOADING_S, dem_schedule
    ds = load_dataset(ALUMINA_DS)
    c = ds.curve("5")
    s, t0 = dem_schedule(c)
    assert t0 == pytest.approx((1000 - 20) / 5 * 60)
    tT, T = s.temperature_points
    assert list(T) == [20.0, 1000.0, 1525.0] and tT[2] == pytest.approx(t0 + 525 / 5 * 60)
    assert s.pressureless
    for t in (0.0, 1234.0, c.data.time_s.iloc[-1]):
        assert s.temperature_C(t + t0) == pytest.approx(c.schedule.temperature_C(t))
    paper = load_dataset(REPO / "examples" / "measured" / "nial_al2o3_paper" / "dataset.toml")
    c = paper.curve("1400C")
    s, t0 = dem_schedule(c)
    assert t0 == LOADING_S
    tp, p = s.pressure_points
    assert (tp[0], p[0]) == (0.0, 0.0) and (tp[1], p[1]) == (LOADING_S, 30.0)
    for t in (0.0, 600.0, 3000.0, c.schedule.end_s):
        assert s.temperature_C(t + t0) == pytest.approx(c.schedule.temperature_C(t))
        assert s.pressure_MPa(t + t0) == pytest.approx(c.schedule.pressure_MPa(t))


def test_dem_stage_powder_keeps_the_time_step():
    """0.3 um alumina: Table 1's Al2O3 shape x 0.3/2.48, masses x (2.48/0.3)^2, dt_real and skin x
    0.3/2.48, so dt_real sqrt(mass_scale) is the Table 1 specimen's 5e-11 s x 1e5."""
    from liggghts_sinter.loop.confirm import dem_powder
    from liggghts_sinter.specimen.sizes import TABLE1_SIZES
    pw = dem_powder(load_dataset(ALUMINA_DS))
    f = 0.3 / 2.48
    (ph,) = pw["phases"]
    for k in ("mean", "std", "min", "max"):
        assert ph[k] == pytest.approx(TABLE1_SIZES["Al2O3"][k] * f)
    assert pw["f"] == pytest.approx(f) and pw["skin"] == pytest.approx(5e-7 * f)
    assert pw["dt_real"] * pw["mass_scale"] ** 0.5 == pytest.approx(5e-11 * 1e5)
    paper = dem_powder(load_dataset(REPO / "examples" / "measured" / "nial_al2o3_paper" / "dataset.toml"))
    assert paper["f"] == pytest.approx(1.0) and paper["mass_scale"] == pytest.approx(1e10)


def test_loop_without_a_liggghts_binary_stops_before_the_search(tmp_path, capsys):
    """The DEM stage is on by default: a missing binary is one ERROR before the search, naming
    how to skip the stage."""
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o"), "--liggghts", str(tmp_path / "no_liggghts")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: ") and "--dem-confirm 0" in err[0], err
    assert not (tmp_path / "o" / "report.md").exists()


@pytest.mark.parametrize("args, words", [(["--dem-confirm", "-0.1"], "argument --dem-confirm: -0.1 is outside"),
                                         (["--dem-jobs", "0"], "argument --dem-jobs: 0 is outside"),
                                         (["--dem-iterations", "0"], "argument --dem-iterations: 0 is outside"),
                                         (["--dem-refit", "-1"], "argument --dem-refit: -1 is outside"),
                                         (["--dem-seeds", "0"], "argument --dem-seeds: 0 is outside"),
                                         (["--dem-adapt", "-0.4"], "argument --dem-adapt: -0.4 is outside"),
                                         (["--dem-time-scale", "0"], "argument --dem-time-scale: 0 is outside")])
def test_loop_dem_options_out_of_range(tmp_path, capsys, args, words):
    assert cli(["loop", str(ALUMINA_DS), "--out", str(tmp_path / "o")] + args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ERROR: ") and words in err[0], err


def test_space_mapping_recovers_a_known_shift():
    """The mapping's refit on curves the reduced model made 0.7 decades slower returns s = -0.7
    (within 5e-3), on alumina and on 3Y-TZP (whose search range reaches large D0gb; a constant the
    kernel refuses counts as no match)."""
    from liggghts_sinter.loop.calibrate import predict, start_values
    from liggghts_sinter.loop.confirm import _map_shift
    from liggghts_sinter.loop.synthetic import rate_for_density
    for path in (ALUMINA_DS, REPO / "examples" / "measured" / "3ytzp" / "dataset.toml"):
        ds = load_dataset(path)
        curves = ds.curves[:2]
        values = start_values(ds, 1500.0)
        key = f"log10_dD0_ref_{ds.pair}"          # values at which the first curve ends at 0.85
        values[key] = rate_for_density(ds.system(), curves[0].schedule, values, key, 0.85)
        slower = dict(values, **{key: values[key] - 0.7})
        dems = [predict(c, ds.system(), slower, {}) for c in curves]
        mp = _map_shift(ds, curves, dems, values, {}, key)
        assert abs(mp["shift"] + 0.7) < 5e-3 and abs(mp["green_shift"]) < 1e-3, mp
        assert mp["rmse_mapped"] < 1e-3 and mp["rmse_unmapped"] > 0.02, mp


def test_space_mapping_iterations_approach_the_fixed_point(monkeypatch, tmp_path):
    """A stand-in DEM whose shift against the reduced model depends on where it runs:
    DEM(p) = reduced(p + c(p)), c(p) = -0.7 + 0.5 (p - p*). Extraction at p_k returns c(p_k), so the
    iteration p_k+1 = p* - c(p_k) gives (hand calculation) d_k = p_k - p* = 0, 0.7, 0.35, 0.525 ->
    0.4667, the fixed point where DEM(p) = reduced(p*)."""
    from types import SimpleNamespace
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import predict, start_values
    from liggghts_sinter.loop.synthetic import rate_for_density
    import liggghts_sinter.specimen.generator as generator
    ds = load_dataset(ALUMINA_DS)
    curves = ds.curves[:2]
    key = f"log10_dD0_ref_{ds.pair}"
    best = start_values(ds, 1500.0)
    best[key] = rate_for_density(ds.system(), curves[0].schedule, best, key, 0.85)

    def fake_dem(task):
        curve, values, effects = task.curve, task.values, task.effects
        d = values[key] - best[key]
        df = predict(curve, ds.system(), dict(values, **{key: values[key] - 0.7 + 0.5 * d}), effects)
        return df[["time_s", "relative_density"]], 0.0, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_dem)
    monkeypatch.setattr(confirm, "_specimen", lambda *a, **k: tmp_path)
    monkeypatch.setattr(generator, "liggghts_binary", lambda *a, **k: tmp_path)
    fit = SimpleNamespace(values=best, effects=lambda: {})
    points = pd.concat([pd.DataFrame({"curve": c.label, "time_s": c.data.time_s}) for c in curves], ignore_index=True)
    result = SimpleNamespace(dataset=ds, fit_labels=[curves[0].label], validate_labels=[curves[1].label],
                             baseline=fit, final=fit, chosen=[], points=points)
    for iterations, shifts in ((1, [-0.7]), (3, [-0.7, -0.35, -0.525])):
        stage = confirm.dem_confirm(result, 0.1, tmp_path, iterations=iterations, refits=0, halving=False,
                                    seeds=1, log=lambda *a: None)
        got = [it["shift"] for it in stage.mapping["before"]["iterations"]]
        np.testing.assert_allclose(got, shifts, atol=0.01)
        assert stage.mapping["before"]["shift"] == pytest.approx(shifts[-1], abs=0.01)
        steps = [r.step for r in stage.runs]
        assert steps.count("run") == 2 and steps.count("map") == 1 and len(steps) == 3 + (iterations - 1)


def test_dem_verdict_judges_the_effect_on_held_out_dem_runs():
    """The report's DEM verdict: the held-out DEM RMSE ratio after/before, hand-computed, against
    the search's acceptance (x0.8), and the halving check's failure named."""
    from types import SimpleNamespace
    from liggghts_sinter.loop.confirm import DemStage, dem_verdict
    pts = pd.DataFrame({"curve": ["a", "a", "b", "b"], "role": ["fitted", "fitted", "held-out", "held-out"],
                        "measured": [0.6, 0.7, 0.6, 0.8], "before_dem": [0.62, 0.72, 0.63, 0.84],
                        "after_dem": [0.61, 0.71, 0.62, 0.82]})
    result = SimpleNamespace(chosen=["grain_growth"], validate_labels=["b"])
    stage = DemStage(points=pts, mapping={}, halving={"model": "after", "curve": "a", "change": 0.002, "quarter_change": None,
                                                      "ok": True})
    # held out: before sqrt((0.03^2 + 0.04^2) / 2) = 0.035355, after sqrt((0.02^2 + 0.02^2) / 2) = 0.02: x0.566
    line = dem_verdict(result, stage)
    assert "x0.57 (0.0354 -> 0.0200): confirmed." in line and "converged" not in line
    stage.points = pts.assign(after_dem=[0.61, 0.71, 0.63, 0.835])      # after 0.0325: x0.92
    stage.halving = {"model": "after", "curve": "a", "change": 0.0071, "quarter_change": 0.0093, "ok": False}
    line = dem_verdict(result, stage)
    assert "x0.92" in line and "NOT confirmed by the DEM" in line
    assert "halving moves a final rho_rel by 0.0071, a quarter by 0.0093" in line
    assert dem_verdict(SimpleNamespace(chosen=[], validate_labels=["b"]), stage) is None
    stage.mapping = {"after": {"refits": [{"dem_rmse": 0.0174}, {"dem_rmse": 0.0107}], "run_rmse": 0.0123,
                               "refit_settled": False}}
    assert "the refit of 'after' did not settle (its last step raised the fitted DEM RMSE from 0.0107 to 0.0123" in \
        dem_verdict(result, stage)


def _replica_stage(after_offsets):
    """A stage of hand-made run-step curves: fitted curve a, held-out b (measured 0.6, 0.8); the
    baseline's DEM 0.04 above the data on every replica, the final model's by after_offsets[k]."""
    from types import SimpleNamespace
    from liggghts_sinter.loop.confirm import DemRun, DemStage, _points
    pts = pd.DataFrame({"curve": ["a", "a", "b", "b"], "role": ["fitted", "fitted", "held-out", "held-out"],
                        "time_s": [0.0, 1.0, 0.0, 1.0], "measured": [0.6, 0.8, 0.6, 0.8]})
    result = SimpleNamespace(chosen=["grain_growth"], validate_labels=["b"], fit_labels=["a"], points=pts)
    curve = lambda off: pd.DataFrame({"time_s": [0.0, 1.0], "relative_density": [0.6 + off, 0.8 + off]})  # noqa: E731
    runs = [DemRun(model, "run", label, role, curve(off), 0.0, 1.0, 0.6, 10, k)
            for k, a in enumerate(after_offsets) for model, off in (("before", 0.04), ("after", a))
            for label, role in (("a", "fitted"), ("b", "held-out"))]
    mapped = dict(shift=0.0, green_shift=0.0, offset=0.0, phi=0.6, rmse_unmapped=0.0, rmse_mapped=0.0, at_bound=False)
    stage = DemStage(points=pd.DataFrame(), mapping={"before": dict(mapped), "after": dict(mapped)}, runs=runs,
                     settings=dict(scale=0.1, seed=4, ranks=1, jobs=2, time_scale=1000.0, adapt_rate=0.4, f=1.0,
                                   seeds=len(after_offsets)))
    stage.points = _points(result, stage)
    return result, stage


def test_replica_specimens_are_averaged_and_must_agree():
    """A72 by hand: three specimens whose final-model curves lie 0.05 / 0.01 / 0.03 above the data
    (the baseline's 0.04). The refit calibrated on the first, so the numbers are the fresh two's:
    their mean curve is 0.02 above, held-out ratio x0.50, each x0.25 / x0.75, both <= 0.8:
    confirmed (the first's own x1.25 is listed, not judged). With 0.01 / 0.01 / 0.05 the fresh
    mean is 0.03 above (x0.75) but the third's own ratio is x1.25: undecided."""
    from liggghts_sinter.loop import confirm
    result, stage = _replica_stage([0.05, 0.01, 0.03])
    assert confirm.judged_replicas(stage) == [1, 2]
    np.testing.assert_allclose(stage.points.after_dem - stage.points.measured, 0.02, atol=1e-12)
    np.testing.assert_allclose(stage.points.before_dem - stage.points.measured, 0.04, atol=1e-12)
    reps = confirm.replica_table(result, stage)
    np.testing.assert_allclose(reps.held_out_ratio, [1.25, 0.25, 0.75], atol=1e-12)
    assert list(reps.seed) == ["4", "14", "24"] and list(reps.specimen) == ["the refit's", "fresh", "fresh"]
    line = confirm.dem_verdict(result, stage)
    assert "x0.50 (0.0400 -> 0.0200, the mean curves of 2 specimen(s) the refit did not see; each alone x0.25 / x0.75): " \
           "confirmed." in line, line
    result, stage = _replica_stage([0.01, 0.01, 0.05])
    line = confirm.dem_verdict(result, stage)
    assert "x0.75 (0.0400 -> 0.0300, the mean curves of 2 specimen(s) the refit did not see; each alone x0.25 / x1.25): " \
           "undecided" in line, line
    text = "\n".join(confirm.dem_section(result, stage))
    # the final rho_rel between specimens: the same for the baseline, 0.05 - 0.01 apart for the final model
    assert "Replica specimens (A72)" in text and "seeds 4, 14, 24" in text and "by 0.0000–0.0400 (by curve" in text, text
    assert "reduced specimens (scale 0.1, the seeds of the replica table below" in text
    result, stage = _replica_stage([0.01])                     # one specimen: judged on it, as before A72
    assert confirm.judged_replicas(stage) == [0] and "specimen(s)" not in confirm.dem_verdict(result, stage)


def test_dem_stage_runs_every_curve_on_each_replica_specimen(monkeypatch, tmp_path):
    """seeds N: the run step on N specimens at the run's packing fraction, seeds 4, 14, ... (the
    refit's first), the halving run on the refit's; seeds 0 is refused."""
    from types import SimpleNamespace
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import predict, start_values
    import liggghts_sinter.specimen.generator as generator
    ds = load_dataset(ALUMINA_DS)
    curves = ds.curves[:2]
    made = []

    def fake_specimen(folder, dataset, powder, phi, scale, seed, liggghts):
        made.append((Path(folder).name, seed, phi))
        return Path(folder)

    def fake_dem(task):
        curve, values, effects = task.curve, task.values, task.effects
        return predict(curve, ds.system(), values, effects)[["time_s", "relative_density"]], 0.0, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_dem)
    monkeypatch.setattr(confirm, "_specimen", fake_specimen)
    monkeypatch.setattr(generator, "liggghts_binary", lambda *a, **k: tmp_path)
    fit = SimpleNamespace(values=start_values(ds, 1500.0), effects=lambda: {})
    points = pd.concat([pd.DataFrame({"curve": c.label, "time_s": c.data.time_s, "measured": 0.7, "role": role})
                        for c, role in zip(curves, ("fitted", "held-out"))], ignore_index=True)
    result = SimpleNamespace(dataset=ds, fit_labels=[curves[0].label], validate_labels=[curves[1].label],
                             baseline=fit, final=fit, chosen=[], points=points)
    stage = confirm.dem_confirm(result, 0.1, tmp_path, iterations=1, refits=0, seeds=3, log=lambda *a: None)
    run_phi = stage.mapping["before"]["phi"]
    assert [m for m in made if "replica" in m[0]] == [("specimen_replica1", 14, run_phi), ("specimen_replica2", 24, run_phi)]
    assert all(seed == 4 for name, seed, _ in made if "replica" not in name)
    runs = [(r.step, r.replica, r.curve) for r in stage.runs if r.step == "run"]
    assert sorted(runs) == sorted(("run", k, c.label) for k in range(3) for c in curves)
    assert [r.replica for r in stage.runs if r.step == "halving"] == [0]
    assert stage.settings["replica_seeds"] == {"before": [4, 14, 24]}
    assert confirm._seed_of("d/specimen_replica1_seed15", 14) == 15 and confirm._seed_of("d/specimen_replica1", 14) == 14
    with pytest.raises(ValueError, match="seeds .* must be an integer >= 1"):
        confirm.dem_confirm(result, 0.1, tmp_path, seeds=0, log=lambda *a: None)


@pytest.mark.parametrize("offsets, runs, ok", [({2: 0.002}, 1, True),                 # halving agrees
                                               ({2: 0.011, 4: 0.001}, 2, True),     # the halved run scatters
                                               ({2: 0.006, 4: 0.012}, 2, False)])   # a time-scale error
def test_halving_check_takes_a_quarter_when_the_halved_run_fails(monkeypatch, tmp_path, offsets, runs, ok):
    """The DEM stage's scaling check with a stand-in DEM whose final rho_rel at a refinement k
    (time scale and rate / k, read from the run's arguments) is offset by a given amount: the run
    at a quarter comes only after a failed halving, and the check passes when either agrees within
    0.005 (the report says which)."""
    from types import SimpleNamespace
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.calibrate import predict, start_values
    import liggghts_sinter.specimen.generator as generator
    ds = load_dataset(ALUMINA_DS)
    curves = ds.curves[:2]
    best = start_values(ds, 1500.0)
    seen = []

    def fake_dem(task):
        curve, values, effects = task.curve, task.values, task.effects
        k = round(confirm.DEM_ADAPT_RATE / task.adapt_rate)
        assert task.time_scale == pytest.approx(confirm.DEM_TIME_SCALE / k)       # every bound and the rate / k
        seen.append(k)
        df = predict(curve, ds.system(), values, effects)[["time_s", "relative_density"]]
        return df.assign(relative_density=df.relative_density + offsets.get(k, 0.0)), 0.0, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_dem)
    monkeypatch.setattr(confirm, "_specimen", lambda *a, **k: tmp_path)
    monkeypatch.setattr(generator, "liggghts_binary", lambda *a, **k: tmp_path)
    fit = SimpleNamespace(values=best, effects=lambda: {})
    points = pd.concat([pd.DataFrame({"curve": c.label, "time_s": c.data.time_s, "measured": 0.7, "role": role})
                        for c, role in zip(curves, ("fitted", "held-out"))], ignore_index=True)
    result = SimpleNamespace(dataset=ds, fit_labels=[curves[0].label], validate_labels=[curves[1].label],
                             baseline=fit, final=fit, chosen=[], points=points)
    stage = confirm.dem_confirm(result, 0.1, tmp_path, iterations=1, refits=0, seeds=1, log=lambda *a: None)
    assert sorted(k for k in seen if k > 1) == [2, 4][:runs]
    h = stage.halving
    assert h["change"] == pytest.approx(offsets[2], abs=1e-12) and h["ok"] is ok
    assert (h["quarter_change"] is None) == (runs == 1)
    text = "\n".join(confirm.dem_section(result, stage))
    assert ("scatter between runs" in text) == (runs == 2 and ok)
    assert ("NOT converged in the time scale" in text) == (not ok)
