"""The DEM stage's refit (output space mapping, loop/refit.py, A71) against a known truth.

A stand-in for the DEM: the reduced model with grain growth on, a model whose curve shape the
fitted baseline cannot reproduce (as the reduced model cannot the DEM's final stage under
pressure). It makes the "measured" curves at known values (plus noise 0.001); the baseline's
reduced fit on them is biased. Each refit step runs the stand-in at the current values, corrects
the baseline by its defect and calibrates again: the values must come back to the truth, which
was never given to the refit, and the stand-in's error must fall to the noise."""
import json

import numpy as np
import pytest

from liggghts_sinter import materials
from liggghts_sinter.loop.calibrate import Model, calibrate, predict, reference_temperature_K, start_values
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.effects import resolve
from liggghts_sinter.loop.params import GAS_CONSTANT, pair_diffusion
from liggghts_sinter.loop.refit import defects_of, refit_model, refit_step
from liggghts_sinter.loop.synthetic import write_synthetic_dataset

from harness import REPO

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"
NOISE = 0.001
HIDDEN = {"grain_growth": {"log10_k0": 13.5}}     # the stand-in's structural difference


def _setup(tmp_path):
    ds = load_dataset(write_synthetic_dataset(tmp_path / "data", ALUMINA, effects=HIDDEN, noise=NOISE, seed=3))
    truth = json.loads((tmp_path / "data" / "truth.json").read_text())["values"]
    return ds, truth, ds.system(), materials.load(ds.material), reference_temperature_K(ds.curves)


def _diffusion(table, values, T_ref):
    """(log10 delta D_gb at T_ref [m^3/s], dH_gb [J/mol]) of pair 11: independent of the T_ref the values use."""
    D0, dH = pair_diffusion(table, values, 1, 1)
    return float(np.log10(table.pair("delta", 1, 1) * D0 * np.exp(-dH / (GAS_CONSTANT * T_ref)))), dH


def test_refit_brings_a_biased_calibration_back_to_the_truth(tmp_path):
    ds, truth, system, table, T_ref = _setup(tmp_path)
    hidden = {"grain_growth": resolve(HIDDEN)["grain_growth"]}

    def stand_in(values):
        return [predict(c, system, values, hidden) for c in ds.curves]

    def stand_in_rmse(values):
        return float(np.sqrt(np.mean(np.concatenate([d.relative_density.to_numpy() - c.data.relative_density.to_numpy()
                                                     for c, d in zip(ds.curves, stand_in(values))]) ** 2)))

    bounds = start_values(ds, T_ref)
    start = dict(bounds, green_density=truth["green_density"])
    fit = calibrate(ds, ds.curves, Model(("dH_gb_11", "log10_dD0_ref_11")), start, max_nfev=100)
    ref_true, dH_true = _diffusion(table, truth, T_ref)
    ref_fit, dH_fit = _diffusion(table, fit.values, T_ref)
    assert abs(dH_fit - dH_true) > 0.1 * dH_true, (dH_fit, dH_true)     # the premise: the baseline is biased
    values, errors = dict(fit.values), [stand_in_rmse(fit.values)]
    for _ in range(4):
        new, at_k = refit_step(ds, ds.curves, fit, stand_in(values), values, bounds)
        assert abs(at_k - errors[-1]) < 1e-12                 # the step reports the error of the values it started from
        values = dict(values, **{k: new.values[k] for k in new.result.var_names})
        errors.append(stand_in_rmse(values))
    ref_end, dH_end = _diffusion(table, values, T_ref)
    assert abs(dH_end - dH_true) < 0.01 * dH_true, (dH_end, dH_true, errors)
    assert abs(ref_end - ref_true) < 0.01, (ref_end, ref_true)
    assert all(b < a for a, b in zip(errors, errors[1:])), errors           # every step gains
    assert errors[-1] < 1.5 * NOISE and errors[-1] < 0.1 * errors[0], errors
    assert values["green_density"] == truth["green_density"]               # not refitted: the specimen's


def test_the_defect_makes_the_corrected_model_equal_the_stand_in(tmp_path):
    """At p_k the corrected model R(p_k) + d_k is the stand-in's curve, point for point; a stand-in
    equal to the reduced model gives a zero defect, and the refit is then the plain calibration."""
    ds, truth, system, _, _ = _setup(tmp_path)
    hidden = {"grain_growth": resolve(HIDDEN)["grain_growth"]}
    dems = [predict(c, system, truth, hidden) for c in ds.curves]
    d = defects_of(ds, ds.curves, dems, truth, {}, system)
    for c, dem in zip(ds.curves, dems):
        red = predict(c, system, truth, {}).relative_density.to_numpy()
        assert np.allclose(red + d[c.label], dem.relative_density.to_numpy(), rtol=0, atol=1e-15)
        assert np.abs(d[c.label]).max() > 0.01                                 # grain growth shows
    same = [predict(c, system, truth, {}) for c in ds.curves]
    assert all(np.all(v == 0.0) for v in defects_of(ds, ds.curves, same, truth, {}, system).values())
    fit = calibrate(ds, ds.curves, Model(("dH_gb_11", "log10_dD0_ref_11", "green_density")), truth, max_nfev=30)
    assert refit_model(fit).params == ("dH_gb_11", "log10_dD0_ref_11")


@pytest.mark.slow
def test_dem_stage_wires_the_refit_through_to_the_report(tmp_path, monkeypatch):
    """dem_confirm with refits on the same stand-in in place of the DEM runs (the runner and the
    specimen generator replaced; everything else the stage's own code): the steps are recorded with
    falling DEM errors, the final runs use the last values, and the report shows them."""
    import sys
    import pandas as pd
    from liggghts_sinter.loop import confirm
    from liggghts_sinter.loop.select import run_loop
    ds, truth, system, table, _ = _setup(tmp_path)
    hidden = {"grain_growth": resolve(HIDDEN)["grain_growth"]}

    def fake_run(task):
        curve, values, effects = task.curve, task.values, task.effects
        assert effects == {}                                          # the baseline's effects: none
        d = predict(curve, system, dict(values, green_density=truth["green_density"]), hidden)
        return pd.DataFrame({"time_s": curve.data.time_s.to_numpy(), "relative_density": d.relative_density}), 1e-3, 0.0, 0

    monkeypatch.setattr(confirm, "_run_dem", fake_run)
    monkeypatch.setattr(confirm, "_specimen", lambda folder, *a, **k: folder)
    r = run_loop(ds, fit=["5", "20"], validate=["10"], params=["dH_gb", "log10_dD0_ref"], max_effects=0,
                 max_nfev=60, log=lambda s: None)
    stage = confirm.dem_confirm(r, 0.1, tmp_path / "out", halving=False, liggghts=sys.executable, refits=3,
                                log=lambda s: None)
    m = stage.mapping["before"]
    errors = [x["dem_rmse"] for x in m["refits"]]
    assert len(errors) == 3 and all(b < a for a, b in zip(errors, errors[1:])), errors
    assert [x.step for x in stage.runs if x.step.startswith("refit")] == ["refit1", "refit1", "refit2", "refit2",
                                                                          "refit3", "refit3"]
    _, dH_true = _diffusion(table, truth, r.T_ref_K)
    assert abs(m["run_values"]["dH_gb_11"] - dH_true) < 0.02 * dH_true, (m, dH_true)
    t = confirm.dem_tables(r, stage)[0].set_index("curve")
    assert t.loc["all fitted", "rmse_before"] < 0.3 * errors[0] and t.loc["all held-out", "rmse_before"] < 0.005, t
    assert m["run_rmse"] == pytest.approx(t.loc["all fitted", "rmse_before"]) and m["refit_settled"] is True
    text = "\n".join(confirm.dem_section(r, stage))
    assert "Refit (output space mapping, A71)" in text and "| before | refit 3 |" in text and "| before | run |" in text
