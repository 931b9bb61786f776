"""The loop's battery of hidden effects (A76): curves made by tests/hidden_effects.py — the
reduced model with each effect implemented there, independently of the library's effect code —
on two and three fitted rates, pressed and pressureless, at noise 0.002-0.006. Each case asserts
the right verdict: the right effect(s) with the parameter within 3 sigma of the truth (or named
not identifiable), "no effect found" for no effect and for an effect outside the library (a
thermocouple offset), "indistinguishable" where the dataset cannot tell (a pressure deficit under
one pressure). ``python bench/battery.py`` writes the table of these results (docs)."""
import math

import pytest

from hidden_effects import hidden_effect_dataset, isothermal_grain_dataset
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.loop.report import write_report
from liggghts_sinter.loop.select import run_loop


def beta_of(factor: float) -> float:
    """Janssen's friction number whose mean pressure factor (1 - e^-b)/b is ``factor``."""
    from scipy.optimize import brentq
    return brentq(lambda b: (1 - math.exp(-b)) / b - factor, 1e-6, 50.0)


# name -> (hidden effect, dataset keywords, expected effects, {parameter: truth})
CASES = {
    "lag, 3 rates": ({"lag": 300.0}, dict(rates=(5.0, 10.0, 20.0)), ["thermal_lag"], {"thermal_lag__tau_s": 300.0}),
    "lag, 2 rates, 0.006": ({"lag": 300.0}, dict(rates=(5.0, 20.0), noise=0.006), ["thermal_lag"],
                            {"thermal_lag__tau_s": 300.0}),
    "lag, pressed 30 MPa": ({"lag": 200.0}, dict(rates=(5.0, 10.0, 20.0), pressures=(30.0,) * 3), ["thermal_lag"],
                            {"thermal_lag__tau_s": 200.0}),
    "grain growth, 3 rates": ({"grain": {"log10_k0": 13.5, "m": 1.0}}, dict(rates=(5.0, 10.0, 20.0)), ["grain_growth"],
                              {"grain_growth__log10_k0": 13.5, "grain_growth__m": 1.0}),
    "density factor 0.97": ({"density_factor": 0.97}, dict(rates=(5.0, 10.0, 20.0)), ["theoretical_density"],
                            {"theoretical_density__factor": 0.97}),
    "density factor, 2 rates, 0.002": ({"density_factor": 0.97}, dict(rates=(5.0, 20.0), noise=0.002),
                                       ["theoretical_density"], {"theoretical_density__factor": 0.97}),
    "expansion left in": ({"expansion": 1e-5}, dict(rates=(5.0, 10.0, 20.0), noise=0.002), ["dilatometer_expansion"],
                          {"dilatometer_expansion__alpha_per_K": 1e-5}),
    "pressure deficit, 3 pressures": ({"pressure_factor": 0.75}, dict(rates=(10.0,) * 3, pressures=(10.0, 30.0, 60.0)),
                                      ["die_friction"], {"die_friction__beta": beta_of(0.75)}),
    "lag + density factor": ({"lag": 300.0, "density_factor": 0.97}, dict(rates=(5.0, 10.0, 20.0)),
                             ["thermal_lag", "theoretical_density"],
                             {"thermal_lag__tau_s": 300.0, "theoretical_density__factor": 0.97}),
    "none, 3 rates": ({}, dict(rates=(5.0, 10.0, 20.0)), [], {}),
    "none, 2 rates, pressed, 0.006": ({}, dict(rates=(5.0, 20.0), pressures=(30.0, 30.0), noise=0.006, seed=3), [], {}),
    "thermocouple offset +15 K": ({"offset_K": 15.0}, dict(rates=(5.0, 10.0, 20.0)), [], {}),
}


def check_parameters(r, truth: dict) -> list:
    """The rows (parameter, truth, fitted, sigma, verdict) of the fitted effect parameters."""
    rows = []
    for k, x in truth.items():
        v, se = r.final.values[k], (r.final.stderr_widened or {}).get(k)
        if k in r.final.unidentified:
            rows.append((k, x, v, se, "not identifiable"))
            continue
        assert se is not None and abs(v - x) <= 3 * se, (k, x, v, se)
        rows.append((k, x, v, se, f"{abs(v - x) / se:.1f} sigma"))
    return rows


# 10-60 s each: the whole suite runs them, the fast one (-m "not slow") none
@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_battery_case(tmp_path, name):
    effect, kw, expected, truth = CASES[name]
    path, _ = hidden_effect_dataset(tmp_path / "data", effect, **kw)
    ds = load_dataset(path)
    r = run_loop(ds, fit=[c.label for c in ds.curves], max_effects=2, log=lambda s: None)
    assert sorted(r.chosen) == sorted(expected), r.confidence
    check_parameters(r, truth)
    assert r.baseline.converged or expected, r.baseline.problems
    text = write_report(r, tmp_path / "report").read_text()
    assert "## What to measure next" in text and "converged" in text


@pytest.mark.slow
def test_battery_pressure_deficit_under_one_pressure_is_indistinguishable(tmp_path):
    """A 25 % lower effective pressure under one applied pressure: a shift of the mobility on this
    dataset. The loop must say so, and name the measurement that separates them."""
    path, _ = hidden_effect_dataset(tmp_path / "data", {"pressure_factor": 0.75}, rates=(5.0, 10.0, 20.0),
                                    pressures=(30.0,) * 3)
    ds = load_dataset(path)
    r = run_loop(ds, fit=[c.label for c in ds.curves], max_effects=1, log=lambda s: None)
    assert r.chosen == [], r.confidence
    row = r.rounds[0].set_index("added").loc["die_friction"]
    assert row.identifiable.startswith("no: needs two applied pressures") and row.judged.startswith("not judged")
    text = write_report(r, tmp_path / "report").read_text()
    assert "die_friction is indistinguishable on this dataset" in text and "two applied pressures" in text


@pytest.mark.slow
def test_battery_grain_growth_on_one_isothermal_curve(tmp_path):
    """One isothermal curve (a 4 h hold at 1350 C): the block split holds out its later parts, grain
    growth is named; the hold cannot fix the activation enthalpy, which the report calls not
    identifiable."""
    path, _ = isothermal_grain_dataset(tmp_path / "data")
    ds = load_dataset(path)
    r = run_loop(ds, max_effects=1, log=lambda s: None)
    assert r.gate.kind == "blocks" and r.chosen == ["grain_growth"], r.confidence
    check_parameters(r, {"grain_growth__log10_k0": 14.0, "grain_growth__m": 1.0})
    assert "dH_gb_11" in r.final.unidentified
    text = write_report(r, tmp_path / "report").read_text()
    assert "dH_gb_11 | " in text and "not identifiable" in text


@pytest.mark.slow
def test_a_fit_that_cannot_converge_says_so(tmp_path):
    """Ten model evaluations cannot fit three parameters: the baseline reports that it did not
    converge, and no candidate is judged on such a fit."""
    path, _ = hidden_effect_dataset(tmp_path / "data", {"lag": 300.0}, rates=(5.0, 10.0, 20.0))
    ds = load_dataset(path)
    r = run_loop(ds, fit=[c.label for c in ds.curves], max_effects=1, max_nfev=10, log=lambda s: None)
    assert not r.baseline.converged and any("cap of 10" in p for p in r.baseline.problems)
    assert r.chosen == [] and all(j != "judged" for j in r.rounds[0].judged.iloc[1:]), r.rounds[0]
    assert "did not converge" in write_report(r, tmp_path / "report").read_text()
