"""The calibration artefact of the loop (calibration.json), the furnace-program files and
``liggghts-sinter predict``: the round trip, the refusals (another format or version, missing keys,
a failed fit, bad programs: one ERROR line, exit 2), the parameter draws against the covariance
they are drawn from, and (slow) the forecast's coverage of the held-out alumina curve."""
import json

import numpy as np
import pandas as pd
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop.calibration import FORECAST_COLUMNS, FORMAT, VERSION, Calibration, load_calibration, \
    read_program, write_calibration
from liggghts_sinter.loop.calibrate import Model
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.select import run_loop

from harness import REPO

ALUMINA = REPO / "examples" / "measured" / "alumina"
RAMP_10 = "T_start_C = 1000.0\nT_end_C = 1525.0\nrate_K_per_min = 10.0\n"


@pytest.fixture(scope="module")
def loop_result():
    """The baseline (no effect) on the alumina 5 and 20 C/min curves: seconds."""
    return run_loop(load_dataset(ALUMINA / "dataset.toml"), fit=["5", "20"], validate=["10"], max_effects=0,
                    log=lambda s: None)


@pytest.fixture(scope="module")
def calibration_file(loop_result, tmp_path_factory):
    return write_calibration(loop_result, tmp_path_factory.mktemp("cal") / "calibration.json")


def edited(calibration_file, tmp_path, edit):
    doc = json.loads(calibration_file.read_text())
    edit(doc)
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(doc))
    return path


def one_error(capsys):
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("ERROR: "), err
    return err[0]


# --- the file ----------------------------------------------------------------------------------

def test_round_trip(loop_result, calibration_file):
    fit = loop_result.final
    assert fit.converged, fit.problems
    doc = json.loads(calibration_file.read_text())
    assert (doc["format"], doc["version"]) == (FORMAT, VERSION)
    assert doc["dataset"]["path"] == str((ALUMINA / "dataset.toml").resolve())
    cal = load_calibration(calibration_file)
    assert cal.dataset.name == loop_result.dataset.name
    assert cal.model == fit.model and cal.names == list(fit.result.var_names)
    assert cal.values == pytest.approx(fit.values, rel=1e-15)
    assert "T_ref_K" in cal.values and cal.values["T_ref_K"] == loop_result.T_ref_K       # fixed values kept
    np.testing.assert_allclose(cal.covariance, fit.result.covar, rtol=1e-15)
    assert cal.samples is None and not cal.failed
    # n / n_eff of the fit: the loop's widened 1-sigma over its plain one, squared
    k = cal.names[0]
    assert cal.widening == pytest.approx((fit.stderr_widened[k] / fit.stderr[k]) ** 2, rel=1e-12)
    # the calibration's curve of a fitted program is the loop's "before" (baseline) curve there
    pts = loop_result.points[loop_result.points.curve == "5 C/min"]
    curve = cal.dataset.curve("5 C/min")
    m = cal.simulate(curve.schedule, times_s=curve.data.time_s.to_numpy())
    np.testing.assert_allclose(m.relative_density, pts.before, rtol=0, atol=1e-12)
    assert {"time_s", "temperature_C", "relative_density", "grain_size_um"} <= set(m.columns)


@pytest.mark.parametrize("edit, words", [
    (lambda d: d.update(format="something else"), "not a liggghts-sinter calibration"),
    (lambda d: d.update(version=2), "calibration version 2; this liggghts-sinter reads version 1"),
    (lambda d: d.pop("covariance"), "missing key(s) covariance"),
    (lambda d: d.update(failed=True, problems=["not converged: stopped at the cap"]), "the fit failed (not converged"),
    (lambda d: d["dataset"].update(name="another"), "is now 'Al2O3"),
    (lambda d: d["dataset"].update(diameters_um=[0.5]), "has changed diameters_um"),
    (lambda d: d.update(covariance=[[1.0]]), "covariance is (1, 1)"),
], ids=["format", "version", "missing-key", "failed", "dataset-renamed", "dataset-changed", "covariance-shape"])
def test_load_refuses(calibration_file, tmp_path, edit, words):
    path = edited(calibration_file, tmp_path, edit)
    with pytest.raises(ValueError) as e:
        load_calibration(path)
    msg = str(e.value)
    assert msg.startswith(str(path)) and words in msg and "\n" not in msg, msg


@pytest.mark.parametrize("text, words", [(None, "no such file"), ("{not json", "not JSON"), ("[1, 2]", "format 'list'")],
                         ids=["missing", "not-json", "a-list"])
def test_load_refuses_what_is_no_calibration(tmp_path, text, words):
    path = tmp_path / "c.json"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ValueError, match=words):
        load_calibration(path)


def test_failed_fit_is_marked_and_refused(tmp_path, capsys):
    """The loop writes calibration.json of a fit that stopped at its evaluation cap, marked
    failed; predict refuses it with one ERROR line."""
    out = tmp_path / "o"
    code = cli(["loop", str(ALUMINA / "dataset.toml"), "--fit", "5,20", "--out", str(out), "--max-effects", "0",
                "--max-nfev", "10", "--dem-confirm", "0"])
    capsys.readouterr()
    assert code == 1
    doc = json.loads((out / "calibration.json").read_text())
    assert doc["failed"] and any(p.startswith("not converged") for p in doc["problems"])
    (tmp_path / "p.toml").write_text(RAMP_10)
    code = cli(["predict", str(out / "calibration.json"), "--program", str(tmp_path / "p.toml"), "--out", str(tmp_path / "f")])
    assert code == 2 and "the fit failed" in one_error(capsys)
    assert not (tmp_path / "f" / "predict.csv").exists()


# --- the draws ---------------------------------------------------------------------------------

def _calibration(covariance, bounds, samples=None, widening=1.0):
    ds = load_dataset(ALUMINA / "dataset.toml")
    values = {"dH_gb_11": 5.5e5, "log10_dD0_ref_11": -23.7, "green_density": 0.585, "T_ref_K": 1630.0}
    names = ["dH_gb_11", "log10_dD0_ref_11", "green_density"]
    return Calibration(ds, Model(tuple(names)), values, names, covariance, bounds, 0.003, samples, widening)


def test_parameter_draws_follow_the_covariance():
    """20000 draws: their mean within 4 standard errors of the fit's values, their covariance
    within 4 % (variances) and 0.03 (correlations) of the given one times the widening."""
    sd = np.array([8e3, 0.05, 1e-3])
    corr = np.array([[1.0, 0.6, -0.3], [0.6, 1.0, 0.2], [-0.3, 0.2, 1.0]])
    cov = corr * np.outer(sd, sd)
    wide = {"dH_gb_11": (1e5, 1e6), "log10_dD0_ref_11": (-30.0, -18.0), "green_density": (0.4, 0.7)}
    cal = _calibration(cov, wide, widening=2.5)
    n = 20000
    draws = cal.parameter_draws(n, seed=3)
    x = np.array([[d[k] for k in cal.names] for d in draws])
    assert all(d["T_ref_K"] == 1630.0 for d in draws)                # the fixed values in every draw
    mean = np.array([5.5e5, -23.7, 0.585])
    s = sd * np.sqrt(2.5)
    assert np.all(np.abs(x.mean(axis=0) - mean) < 4 * s / np.sqrt(n))
    c = np.cov(x.T)
    assert np.sqrt(np.diag(c)) == pytest.approx(s, rel=0.04)
    r = c / np.outer(np.sqrt(np.diag(c)), np.sqrt(np.diag(c)))
    assert np.abs(r - corr).max() < 0.03
    assert cal.parameter_draws(50, seed=9) == cal.parameter_draws(50, seed=9)      # the seed fixes the draws


def test_parameter_draws_are_clipped_to_the_bounds():
    """A bound at the fit's value: half the draws sit on it, none beyond."""
    cov = np.diag([8e3, 0.05, 1e-3]) ** 2
    bounds = {"dH_gb_11": (1e5, 1e6), "log10_dD0_ref_11": (-30.0, -18.0), "green_density": (0.585, 0.7)}
    x = np.array([d["green_density"] for d in _calibration(cov, bounds).parameter_draws(4000, seed=1)])
    assert x.min() == 0.585
    assert np.mean(x == 0.585) == pytest.approx(0.5, abs=0.04)


def test_parameter_draws_from_samples():
    """With posterior samples every draw is one of their rows (the covariance unused)."""
    rows = np.array([[5.4e5, -23.6, 0.58], [5.6e5, -23.8, 0.59], [5.5e5, -23.7, 0.585]])
    cal = _calibration(None, {}, samples=rows)
    draws = cal.parameter_draws(30, seed=2)
    got = {tuple(d[k] for k in cal.names) for d in draws}
    assert got <= {tuple(r) for r in rows} and len(got) > 1
    with pytest.raises(ValueError, match="no covariance and no posterior samples"):
        _calibration(None, {}).parameter_draws(3)


# --- program files -----------------------------------------------------------------------------

@pytest.mark.parametrize("text, t, T, p", [
    (RAMP_10, [0.0, 3150.0], [1000.0, 1525.0], [0.0, 0.0]),
    ("T_start_C = 1200.0\nhold_min = 30.0\npressure_MPa = 50.0\n", [0.0, 1800.0], [1200.0, 1200.0], [50.0, 50.0]),
    ("T_start_C = 1000.0\nT_end_C = 1100.0\nrate_K_per_min = 5.0\nhold_min = 10.0\n", [0.0, 1200.0, 1800.0],
     [1000.0, 1100.0, 1100.0], [0.0, 0.0, 0.0]),
    ("T_start_C = 1000.0\n[[segments]]\nto_C = 1300.0\nrate_K_per_min = 20.0\n[[segments]]\nhold_min = 5.0\n"
     "pressure_MPa = 30.0\n", [0.0, 900.0, 1200.0], [1000.0, 1300.0, 1300.0], [0.0, 0.0, 30.0, 30.0]),
], ids=["ramp", "hold", "ramp-hold", "segments"])
def test_read_program(tmp_path, text, t, T, p):
    path = tmp_path / "p.toml"
    path.write_text(text)
    s = read_program(path)
    tt, TT = s.temperature_points
    np.testing.assert_allclose(tt, t)
    np.testing.assert_allclose(TT, T)
    np.testing.assert_allclose(s.pressure_points[1], p)


def test_read_program_measured_record(tmp_path):
    """A record: a ramp at 10 K/min sampled each minute, then a hold; the program follows it."""
    t = np.arange(0, 41) * 60.0
    T = np.minimum(1000.0 + 10.0 * t / 60.0, 1300.0)
    pd.DataFrame({"time_s": t, "temperature_C": T}).to_csv(tmp_path / "rec.csv", index=False)
    (tmp_path / "p.toml").write_text('program = "measured"\nfile = "rec.csv"\n')
    s = read_program(tmp_path / "p.toml")
    np.testing.assert_allclose(s.temperature_C(t), T, atol=0.5)
    np.testing.assert_allclose(s.temperature_points[1][[0, -1]], [1000.0, 1300.0])


@pytest.mark.parametrize("text, words", [
    ("T_start_C = 1000.0\nT_end_C = 1525.0\nrate = 10.0\n", "unknown key 'rate'"),
    ("T_start_C = 1000.0\nT_end_C = 9000.0\nrate_K_per_min = 10.0\n", "T_end_C = 9000.0 is outside"),
    ("T_start_C = 1000.0\nT_end_C = 1525.0\n", "missing rate_K_per_min"),
    ("T_start_C = 1000.0\nrate_K_per_min = 600.0\nT_end_C = 1525.0\npressure_MPa = -1.0\n", "pressure_MPa = -1"),
    ('file = "rec.csv"\nT_start_C = 1000.0\nhold_min = 5.0\n', "add program = \"measured\""),
    ('program = "measured"\nfile = "none.csv"\n', "'none.csv': no such furnace record"),
    ('program = "measured"\n', 'needs the record: file = "RECORD.csv"'),
    ('program = "measured"\nfile = "bad.csv"\n', "bad.csv, line 3: time_s 0 does not increase"),
    ("T_start_C = [1000.0\n", "not valid TOML"),
    ("hold_min = 5.0\n", "needs a program"),
], ids=["unknown-key", "T-out-of-range", "ramp-without-rate", "pressure-negative", "file-without-measured",
        "record-missing", "measured-without-file", "record-time-back", "not-toml", "no-start"])
def test_read_program_refuses(tmp_path, text, words):
    (tmp_path / "bad.csv").write_text("time_s,temperature_C\n0,1000\n0,1010\n")
    (tmp_path / "rec.csv").write_text("time_s,temperature_C\n0,1000\n60,1010\n")
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as e:
        read_program(path)
    msg = str(e.value)
    assert str(path) in msg or "bad.csv" in msg
    assert words in msg and "\n" not in msg, msg


# --- the command -------------------------------------------------------------------------------

def test_predict_cli(calibration_file, tmp_path, capsys):
    (tmp_path / "p.toml").write_text(RAMP_10)
    out = tmp_path / "f"
    code = cli(["predict", str(calibration_file), "--program", str(tmp_path / "p.toml"), "--out", str(out),
                "--draws", "400", "--measured", str(ALUMINA / "alumina_10Cpm.csv")])
    assert code == 0, capsys.readouterr().err
    assert "inside the 5-95 % predictive band" in capsys.readouterr().out
    t = pd.read_csv(out / "predict.csv")
    assert tuple(t.columns) == FORECAST_COLUMNS and (out / "predict.png").stat().st_size > 0
    assert t.time_s.iloc[-1] == pytest.approx(3150.0) and t.temperature_C.iloc[-1] == pytest.approx(1525.0)
    assert np.all(t.relative_density_p05 <= t.relative_density_median)
    assert np.all(t.relative_density_median <= t.relative_density_p95)
    # the predictive band adds a normal residual of the fit's residual sigma to each draw: for a
    # normal spread of the draws its width is 2 z sqrt(s_par^2 + sigma^2), z the 95 % point
    z = 1.6448536269514722
    sigma = json.loads(calibration_file.read_text())["residual_sigma"]
    s_par = (t.relative_density_p95 - t.relative_density_p05) / (2 * z)
    expected = 2 * z * np.sqrt(s_par ** 2 + sigma ** 2)
    ratio = (t.relative_density_pred_p95 - t.relative_density_pred_p05) / expected
    assert ratio.mean() == pytest.approx(1.0, abs=0.05) and ratio.min() > 0.75, ratio.describe()
    m = pd.read_csv(out / "predict_measured.csv")
    np.testing.assert_allclose(m.measured, pd.read_csv(ALUMINA / "alumina_10Cpm.csv").relative_density)


def test_predict_names_an_extrapolation(calibration_file, tmp_path, capsys):
    """Fitted on 1000 -> 1525 degC without pressure: a program to 1600 degC at 30 MPa leaves both."""
    (tmp_path / "p.toml").write_text("T_start_C = 1000.0\nT_end_C = 1600.0\nrate_K_per_min = 10.0\npressure_MPa = 30.0\n")
    assert cli(["predict", str(calibration_file), "--program", str(tmp_path / "p.toml"), "--out", str(tmp_path / "f"),
                "--draws", "20"]) == 0
    notes = [line for line in capsys.readouterr().out.splitlines() if line.startswith("note: ")]
    assert len(notes) == 2
    assert "(1000 .. 1600 degC) leave the fitted curves' (1000 .. 1525 degC)" in notes[0]
    assert "(30 .. 30 MPa) leave the fitted curves' (0 .. 0 MPa)" in notes[1]
    cal = load_calibration(calibration_file)
    assert cal.outside(cal.dataset.curve("10 C/min").schedule) == []


@pytest.mark.parametrize("argv, words", [
    (lambda c, p, d: ["predict", str(d / "none.json"), "--program", p, "--out", str(d / "f")], ["no such file"]),
    (lambda c, p, d: ["predict", str(ALUMINA / "dataset.toml"), "--program", p, "--out", str(d / "f")], ["not JSON"]),
    (lambda c, p, d: ["predict", c, "--out", str(d / "f")], ["--program"]),
    (lambda c, p, d: ["predict", c, "--program", p, "--out", str(d / "f"), "--draws", "5"], ["--draws", "5 is outside"]),
    (lambda c, p, d: ["predict", c, "--program", p, "--out", str(d / "f"), "--seed", "-1"], ["--seed", "-1 is outside"]),
    (lambda c, p, d: ["predict", c, "--program", str(d / "bad.toml"), "--out", str(d / "f")], ["unknown key 'rate'"]),
    (lambda c, p, d: ["predict", c, "--program", p, "--out", str(d / "p.toml")], ["exists and is not a folder"]),
    (lambda c, p, d: ["predict", c, "--program", p, "--out", str(d / "f"), "--measured", str(d / "p.toml")],
     ["missing column(s)"]),
], ids=["calibration-missing", "calibration-not-json", "no-program", "draws-5", "seed-negative", "program-bad-key",
        "out-a-file", "measured-not-a-csv"])
def test_predict_cli_refuses(calibration_file, tmp_path, capsys, argv, words):
    (tmp_path / "p.toml").write_text(RAMP_10)
    (tmp_path / "bad.toml").write_text(RAMP_10.replace("rate_K_per_min", "rate"))
    assert cli(argv(str(calibration_file), str(tmp_path / "p.toml"), tmp_path)) == 2
    err = one_error(capsys)
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "f" / "predict.csv").exists()


# --- held-out coverage -----------------------------------------------------------------------------

@pytest.mark.slow
def test_heldout_alumina_coverage(tmp_path, capsys):
    """Calibrated on 5 and 20 C/min (emcee posterior), the 10 C/min forecast's 5-95 % predictive
    band holds at least 80 % of the measured 10 C/min points (the target is 90 %; the docs' number
    is docs/results/predict_alumina.json), and the parameter band alone fewer: it leaves out the
    residual scatter."""
    out = tmp_path / "loop"
    assert cli(["loop", str(ALUMINA / "dataset.toml"), "--fit", "5,20", "--validate", "10", "--dem-confirm", "0",
                "--posterior", "300", "--out", str(out)]) == 0
    (tmp_path / "p.toml").write_text(RAMP_10)
    assert cli(["predict", str(out / "calibration.json"), "--program", str(tmp_path / "p.toml"), "--out",
                str(tmp_path / "f"), "--measured", str(ALUMINA / "alumina_10Cpm.csv")]) == 0
    m = pd.read_csv(tmp_path / "f" / "predict_measured.csv")
    rho = pd.read_csv(ALUMINA / "alumina_10Cpm.csv").relative_density.to_numpy()
    inside = np.mean((rho >= m.relative_density_pred_p05) & (rho <= m.relative_density_pred_p95))
    inside_par = np.mean((rho >= m.relative_density_p05) & (rho <= m.relative_density_p95))
    assert inside >= 0.8, inside
    assert inside_par < inside
