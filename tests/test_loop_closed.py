"""The closed loop end to end on the reduced model: synthetic "measured" curves made with the
project's own model, an effect switched on that the loop is not told about, noise sigma = 0.004
— the loop must name the effect and cut the held-out RMSE at least in half; two effects at once;
noise only ("no effect found"); and the real shared alumina data through the CLI."""
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.report import before_after_table, write_report
from liggghts_sinter.loop.select import run_loop
from liggghts_sinter.loop.synthetic import write_synthetic_dataset

from harness import REPO

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"
NOISE = 0.004
FEW = dict(max_nfev=40, log=lambda s: None)     # few evaluations, the real code paths


def synthetic_loop(tmp_path, effects, max_effects=1, seed=1):
    ds = load_dataset(write_synthetic_dataset(tmp_path / "data", ALUMINA, effects=effects, noise=NOISE, seed=seed))
    return run_loop(ds, fit=["5", "10", "20"], max_effects=max_effects, **FEW)


def heldout_cut(r):
    return r.heldout_rmse[r.final.model.label] / r.heldout_rmse[r.baseline.model.label]


@pytest.mark.parametrize("effect", [{"grain_growth": {"log10_k0": 13.5}}, {"thermal_lag": {"tau_s": 400.0}}],
                         ids=["grain_growth", "thermal_lag"])
def test_loop_names_an_undeclared_effect(tmp_path, effect):
    r = synthetic_loop(tmp_path, effect)
    assert r.chosen == list(effect), r.confidence
    assert heldout_cut(r) <= 0.5, r.heldout_rmse
    assert r.diagnostics_before["systematic"] and r.final.rss < 0.5 * r.baseline.rss
    if "thermal_lag" in effect:                  # the time constant comes back within its uncertainty band
        tau, se = r.final.values["thermal_lag__tau_s"], r.final.stderr_widened["thermal_lag__tau_s"]
        assert abs(tau - 400.0) <= max(3 * se, 40.0), (tau, se)


@pytest.mark.slow
def test_loop_names_two_effects(tmp_path):
    effects = {"grain_growth": {"log10_k0": 13.5}, "thermal_lag": {"tau_s": 300.0}}
    r = synthetic_loop(tmp_path, effects, max_effects=2)
    assert sorted(r.chosen) == sorted(effects), r.confidence
    assert heldout_cut(r) <= 0.5, r.heldout_rmse
    assert r.diagnostics_after["per_curve"].rmse.max() < 1.5 * NOISE


def test_loop_noise_only_finds_no_effect(tmp_path):
    r = synthetic_loop(tmp_path, {}, max_effects=1, seed=2)
    assert r.chosen == [] and r.confidence[0].startswith("no effect found"), r.confidence
    assert r.final is r.baseline
    # the calibration recovers the truth of the synthetic curves (the table's dH, green density 0.587)
    v, se = r.baseline.values, r.baseline.stderr_widened
    assert abs(v["dH_gb_11"] - 389e3) <= 3 * se["dH_gb_11"] and se["dH_gb_11"] < 0.1 * 389e3, (v, se)
    assert abs(v["green_density"] - 0.587) <= max(3 * se["green_density"], 0.003), (v, se)
    assert r.diagnostics_before["per_curve"].rmse.max() < 1.5 * NOISE
    path = write_report(r, tmp_path / "report")
    assert "**No effect found**" in path.read_text()


def test_loop_on_shared_alumina_cli(tmp_path, capsys):
    out = tmp_path / "loop"
    assert cli(["loop", str(REPO / "examples/measured/alumina/dataset.toml"), "--out", str(out), "--fit", "5,20",
                "--validate", "10", "--max-nfev", "40", "--max-effects", "1"]) == 0
    text = (out / "report.md").read_text()
    for name in ("fig_curves.png", "fig_residuals.png", "before_after.csv", "points.csv", "candidates_round1.csv"):
        assert (out / name).is_file()
    assert "## Before / after" in text and "10 C/min | held-out" in text
    ds = load_dataset(REPO / "examples/measured/alumina/dataset.toml")
    import pandas as pd
    t = pd.read_csv(out / "before_after.csv")
    assert set(t.role) == {"fitted", "held-out"} and (t.rmse_after <= t.rmse_before + 1e-3).all()
    assert len(ds.curves) == 3


def test_loop_paper_case_mixed_pair(tmp_path):
    """The paper's case: the mixed pair NiAl-Al2O3 (dH_gb_12, delta*D0gb_12) and the green density
    calibrated on the cycle's 1400 C curve predict its 1350 and 1300 C curves (30 MPa, 30 min)."""
    import pandas as pd
    out = tmp_path / "paper"
    assert cli(["loop", str(REPO / "examples/measured/nial_al2o3_paper/dataset.toml"), "--out", str(out),
                "--fit", "1400C", "--validate", "1350C,1300C", "--max-nfev", "40", "--max-effects", "1"]) == 0
    text = (out / "report.md").read_text()
    assert "dH_gb_12" in text and "log10_dD0_ref_12" in text and "die_friction" in text   # pressed: Janssen tried
    t = pd.read_csv(out / "before_after.csv").set_index("curve")
    assert t.loc["1400C", "rmse_before"] < 0.03
    assert t.loc["1350C", "rmse_before"] < 0.03 and t.loc["1300C", "rmse_before"] < 0.05


@pytest.mark.slow
def test_dem_confirmation_short(tmp_path):
    """The DEM confirmation on its real path, short: a synthetic pressureless composite heated at
    50 / 100 K/min to 1000 C, calibrated with the reduced model, confirmed by one DEM run of the
    495-particle specimen; both models follow the same curve within 0.03."""
    import re
    from liggghts_sinter.loop.confirm import dem_confirm
    from harness import liggghts_binary
    ds = load_dataset(write_synthetic_dataset(tmp_path / "data", REPO / "examples/materials/nial_al2o3.toml",
                                              types=(1, 2), diameters_um=(3.97, 2.48), rates=(50.0, 100.0),
                                              T_start_C=20.0, T_end_C=1000.0, green_density=0.6, n_points=20,
                                              end_density=None, noise=NOISE))
    r = run_loop(ds, fit=["50"], validate=["100"], max_effects=0, max_nfev=20, log=lambda s: None)
    lines = dem_confirm(r, 0.1, tmp_path / "out", liggghts=liggghts_binary())
    text = "\n".join(lines)
    dem_rmse = float(re.search(r"\| DEM \| ([0-9.]+) \|", text).group(1))
    assert dem_rmse < 0.03, text
    assert (tmp_path / "out" / "dem_confirm.csv").is_file()
