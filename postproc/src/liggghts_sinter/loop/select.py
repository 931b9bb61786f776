"""The loop: calibrate, look at the residual, try every candidate effect, keep what the held-out
data and an information criterion both support, refit with it.

Selection (A62): a candidate is refitted on the fitting curves (its parameters with the
calibrated ones) and scored by
* the held-out RMSE H: leave one heating rate out (fit on the other fitting curves, predict the
  left-out one; pooled over every fitting curve; a fold of one curve keeps dH_gb at the full
  fit's value); with a single fitting curve, the RMSE on the validation curves instead;
* AIC = n_eff ln(RSS/n) + 2k and BIC = n_eff ln(RSS/n) + k ln(n_eff), n_eff the independent
  points (A59) counted on the residual of the round's model with the smallest H, one count for
  every model of the round.
It is accepted when H falls to at most H_GAIN of the current model's and BIC falls by at least
DELTA_BIC; the accepted candidate with the smallest H is switched on and the search repeats on
top of it (up to ``max_effects``). The fitted error alone never decides. How sure: the Akaike
weights of the current model and every candidate of the round, and the held-out ratio.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .calibrate import DEFAULT_NOISE, Fit, Model, calibrate, default_params, predict, reference_temperature_K, \
    start_values
from .candidates import applicable_effects
from .residuals import diagnose

__all__ = ["LoopResult", "run_loop", "H_GAIN", "DELTA_BIC"]

H_GAIN = 0.8          # held-out RMSE must fall to <= 80 % of the current model's (A62)
DELTA_BIC = -6.0      # and BIC by >= 6 ("strong" evidence, Kass & Raftery 1995) (A62)
SCAN_DECADES = np.arange(-6.0, 6.01, 0.5)    # coarse start of log10_dD0_ref around the table's value


@dataclass
class LoopResult:
    dataset: object
    fit_labels: tuple
    validate_labels: tuple
    T_ref_K: float
    sigma: float
    baseline: Fit
    final: Fit
    rounds: list                        # per round: DataFrame of the candidates
    chosen: list                        # effect names switched on, in order
    confidence: list                    # one sentence per round
    n_eff: list                         # per round: independent points counted (A59)
    diagnostics_before: dict
    diagnostics_after: dict
    points: pd.DataFrame                # every point: curve, role, measured, before, after
    heldout_rmse: dict = field(default_factory=dict)    # model label -> H
    timing_s: dict = field(default_factory=dict)


def _curve_points(curves, system, fit: Fit, role: str) -> pd.DataFrame:
    out = []
    for c in curves:
        m = predict(c, system, fit.values, fit.effects())
        out.append(pd.DataFrame({"curve": c.label, "role": role, "rate_K_per_min": c.rate_K_per_min,
                                 "time_s": c.data.time_s.to_numpy(), "temperature_C": c.data.temperature_C.to_numpy(),
                                 "measured": c.data.relative_density.to_numpy(),
                                 "model": m.relative_density.to_numpy()}))
    df = pd.concat(out, ignore_index=True)
    df["residual"] = df.model - df.measured
    return df


def _rmse(x) -> float:
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x ** 2)))


def _ic(fit: Fit, n_eff: float) -> tuple:
    base = n_eff * np.log(fit.rss / fit.n_points)
    return base + 2 * fit.n_varys, base + fit.n_varys * np.log(n_eff)


def _heldout(dataset, fit_curves, val_curves, system, model: Model, full: Fit, sigma, max_nfev) -> tuple:
    """(H, per-curve RMSE) of ``model``: leave one heating rate out over the fitting curves, or
    the validation curves when only one curve is fitted."""
    if len(fit_curves) < 2:
        pts = _curve_points(val_curves, system, full, "held-out")
        return _rmse(pts.residual), pts.groupby("curve").residual.apply(_rmse).to_dict()
    res, per = [], {}
    for out in fit_curves:
        rest = [c for c in fit_curves if c is not out]
        # one heating rate does not identify an activation enthalpy (it trades off against every
        # other temperature dependence): a fold of one curve keeps dH_gb at the full fit's (A62)
        fold = model if len(rest) > 1 else Model(tuple(p for p in model.params if not p.startswith("dH_gb_")),
                                                  model.effects)
        f = calibrate(dataset, rest, fold, full.values, system=system, noise=sigma, max_nfev=max_nfev)
        r = _curve_points([out], system, f, "held-out").residual.to_numpy()
        res.append(r)
        per[out.label] = _rmse(r)
    return _rmse(np.concatenate(res)), per


def _scan_start(dataset, curves, system, model, start, sigma) -> dict:
    """Start of log10_dD0_ref: the best of a coarse scan (the literature value can be decades off
    for another powder)."""
    key = next((k for k in model.params if k.startswith("log10_dD0_ref_")), None)
    if key is None:
        return start
    best, best_sse = start, np.inf
    for dec in SCAN_DECADES:
        trial = dict(start, **{key: start[key] + dec})
        try:
            sse = sum(float(np.sum((predict(c, system, trial, {}).relative_density.to_numpy()
                                    - c.data.relative_density.to_numpy()) ** 2)) for c in curves)
        except ValueError as exc:          # outside what the forward model accepts
            if not str(exc).startswith("reduced model:"):
                raise
            continue
        if np.isfinite(sse) and sse < best_sse:
            best, best_sse = trial, sse
    return best


def run_loop(dataset, fit=None, validate=None, params=None, effects="all", max_effects: int = 2,
             max_nfev: int = 200, posterior: dict | None = None, log=print) -> LoopResult:
    """The whole loop on ``dataset`` (:func:`~.dataset.load_dataset`). ``fit`` / ``validate``:
    curves by label or heating rate (default: fit all but the middle rate, validate that one)."""
    import time
    t0 = time.time()
    curves = dataset.curves
    if fit is None:
        order = sorted(curves, key=lambda c: c.rate_K_per_min)
        val = [order[len(order) // 2]] if len(order) >= 3 else []
        fit_curves = [c for c in curves if c not in val]
    else:
        fit_curves = [dataset.curve(k) for k in fit]
        val = [dataset.curve(k) for k in validate] if validate else [c for c in curves if c not in fit_curves]
    val_curves = [c for c in val if c not in fit_curves]
    if len(fit_curves) < 2 and not val_curves:
        raise ValueError(f"{dataset.path}: held-out data needed: fit at least two curves (leave one heating "
                         "rate out) or name validation curves")
    system = dataset.system()
    sigma = dataset.noise or DEFAULT_NOISE
    T_ref = reference_temperature_K(fit_curves)
    base_model = Model(default_params(dataset.pair, params))
    start = _scan_start(dataset, fit_curves, system, base_model, start_values(dataset, T_ref), sigma)
    log(f"loop: {dataset.name}: fit {', '.join(c.label for c in fit_curves)}; validate "
        f"{', '.join(c.label for c in val_curves) or 'none'}; T_ref {T_ref:.0f} K")
    baseline = calibrate(dataset, fit_curves, base_model, start, system=system, noise=sigma, max_nfev=max_nfev)
    n_effs = []
    cands = applicable_effects(effects, [c.schedule.pressure_MPa(0.0) for c in curves])
    current, chosen, rounds, confidence, H = baseline, [], [], [], {}
    H[baseline.model.label], _ = _heldout(dataset, fit_curves, val_curves, system, baseline.model, baseline,
                                          sigma, max_nfev)
    log(f"loop: baseline RMSE {np.sqrt(baseline.rss / baseline.n_points):.4f}, held-out {H[baseline.model.label]:.4f} "
        f"({time.time() - t0:.0f} s)")
    while len(chosen) < max_effects:
        fits = {"(none)": current}
        for e in cands:
            if e.name in chosen:
                continue
            m = Model(current.model.params, current.model.effects + (e.name,))
            fits[e.name] = calibrate(dataset, fit_curves, m, current.values, system=system, noise=sigma,
                                     max_nfev=max_nfev)
            H[m.label], _ = _heldout(dataset, fit_curves, val_curves, system, m, fits[e.name], sigma, max_nfev)
            log(f"loop: + {e.name}: RMSE {np.sqrt(fits[e.name].rss / fits[e.name].n_points):.4f}, held-out "
                f"{H[m.label]:.4f} ({time.time() - t0:.0f} s)")
        # one count of independent points for every model of the round: on the residual of the
        # model closest to the data out of sample (its residual is the nearest to the noise) (A59)
        best = min(fits.values(), key=lambda f: H[f.model.label])
        n_eff = float(sum(diagnose(_curve_points(fit_curves, system, best, "fitted"), sigma,
                                   best.n_varys)["per_curve"].n_eff))
        n_effs.append(n_eff)
        rows = []
        for added, f in fits.items():
            aic, bic = _ic(f, n_eff)
            rows.append({"model": f.model.label, "added": added, "rmse_fit": np.sqrt(f.rss / f.n_points),
                         "heldout_rmse": H[f.model.label], "aic": aic, "bic": bic, "k": f.n_varys})
        aic0, bic0, h0 = rows[0]["aic"], rows[0]["bic"], rows[0]["heldout_rmse"]
        table = pd.DataFrame(rows)
        table["d_aic"], table["d_bic"] = table.aic - aic0, table.bic - bic0
        w = np.exp(-0.5 * (table.aic - table.aic.min()))
        table["akaike_weight"] = w / w.sum()
        table["heldout_ratio"] = table.heldout_rmse / h0
        table["accepted"] = (table.added != "(none)") & (table.heldout_ratio <= H_GAIN) & (table.d_bic <= DELTA_BIC)
        rounds.append(table)
        if not table.accepted.any():
            best = table[table.added != "(none)"].sort_values("heldout_rmse").head(1)
            if best.empty:
                confidence.append("no candidate effect applies")
            else:
                b = best.iloc[0]
                confidence.append(
                    f"no {'further ' if chosen else ''}effect found: the best candidate ({b.added}) changes the held-out "
                    f"RMSE by x{b.heldout_ratio:.2f} (needs <= x{H_GAIN}) and BIC by {b.d_bic:+.1f} (needs <= {DELTA_BIC:+.0f}); "
                    f"Akaike weight of the current model {table.akaike_weight.iloc[0]:.2f}")
            break
        acc = table[table.accepted].sort_values("heldout_rmse")
        b = acc.iloc[0]
        others = table[(table.added != b.added)].sort_values("akaike_weight", ascending=False)
        runner = others.iloc[0]
        confidence.append(
            f"{b.added}: held-out RMSE x{b.heldout_ratio:.2f} ({h0:.4f} -> {b.heldout_rmse:.4f}), BIC {b.d_bic:+.1f}, "
            f"Akaike weight {b.akaike_weight:.2f} (next: {runner.model}, {runner.akaike_weight:.2f})"
            + ("" if len(acc) == 1 else f"; also accepted: {', '.join(acc.added.iloc[1:])}"))
        chosen.append(b.added)
        current = fits[b.added]
    final = current
    if posterior:
        final = calibrate(dataset, fit_curves, final.model, final.values, system=system, noise=sigma,
                          max_nfev=max_nfev, posterior=posterior)
    for f in (baseline, final):      # uncertainties widened for correlated points (A59)
        ne = float(sum(diagnose(_curve_points(fit_curves, system, f, "fitted"), sigma, f.n_varys)["per_curve"].n_eff))
        f.n_eff = ne
        f.stderr_widened = {k: (None if v is None else v * np.sqrt(f.n_points / ne)) for k, v in f.stderr.items()}
    pts_b = pd.concat([_curve_points(fit_curves, system, baseline, "fitted"),
                       _curve_points(val_curves, system, baseline, "held-out")] if val_curves else
                      [_curve_points(fit_curves, system, baseline, "fitted")], ignore_index=True)
    pts_a = pd.concat([_curve_points(fit_curves, system, final, "fitted"),
                       _curve_points(val_curves, system, final, "held-out")] if val_curves else
                      [_curve_points(fit_curves, system, final, "fitted")], ignore_index=True)
    points = pts_b.rename(columns={"model": "before", "residual": "residual_before"})
    points["after"], points["residual_after"] = pts_a.model.to_numpy(), pts_a.residual.to_numpy()
    diag_b = diagnose(pts_b[pts_b.role == "fitted"], sigma, baseline.n_varys)
    diag_a = diagnose(pts_a[pts_a.role == "fitted"], sigma, final.n_varys)
    return LoopResult(dataset, tuple(c.label for c in fit_curves), tuple(c.label for c in val_curves), T_ref,
                      sigma, baseline, final, rounds, chosen, confidence, n_effs, diag_b, diag_a, points, H,
                      {"loop": time.time() - t0})
