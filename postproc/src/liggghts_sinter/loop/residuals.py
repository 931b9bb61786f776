"""Is a residual noise or systematic? Per curve: RMSE, max |residual|, Durbin-Watson, Ljung-Box
(statsmodels), lag-1 autocorrelation and the effective number of independent points; pooled:
chi-square against the noise level and trends against temperature, density, time (OLS with
HAC standard errors, so that correlated neighbours do not fake significance) and heating rate.

Counting points (A59): neighbouring points of a digitised or dilatometer curve are not
independent (the digitiser follows one printed line, a dilatometer one specimen). A curve of n
points with lag-1 autocorrelation r1 of the residual counts as n_eff = n (1 - r1) / (1 + r1)
independent points (AR(1) effective sample size), between 1 and n; r1 <= 0 counts all n.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import statsmodels.api as sm
from scipy import stats
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.stats.stattools import durbin_watson

__all__ = ["effective_points", "diagnose", "ALPHA"]

ALPHA = 0.01        # significance level of every test here (A59)


def effective_points(r: np.ndarray) -> float:
    """n_eff = n (1 - r1)/(1 + r1) of one curve's residual (A59)."""
    r = np.asarray(r, float)
    n = len(r)
    if n < 3 or np.allclose(r, r.mean()):
        return float(n)
    d = r - r.mean()
    r1 = float(np.sum(d[1:] * d[:-1]) / np.sum(d * d))
    return float(np.clip(n * (1 - r1) / (1 + r1), 1.0, n)) if r1 > 0 else float(n)


def diagnose(table: pd.DataFrame, sigma: float, n_params: int) -> dict:
    """``table``: one row per point with columns curve, rate_K_per_min, time_s, temperature_C,
    measured, residual (model - measured). Returns per-curve rows, pooled trend tests and the
    verdict ("consistent with noise" or "systematic: ...")."""
    rows, n_eff = [], 0.0
    for label, g in table.groupby("curve", sort=False):
        r = g.residual.to_numpy()
        lags = max(1, min(5, len(r) // 4))
        lb = acorr_ljungbox(r, lags=[lags], return_df=True)
        ne = effective_points(r)
        n_eff += ne
        rows.append({"curve": label, "n": len(r), "n_eff": ne, "rmse": float(np.sqrt(np.mean(r ** 2))),
                     "max_abs": float(np.abs(r).max()), "mean": float(r.mean()),
                     "durbin_watson": float(durbin_watson(r)), "ljung_box_lag": lags,
                     "ljung_box_p": float(lb.lb_pvalue.iloc[0])})
    per_curve = pd.DataFrame(rows)
    r = table.residual.to_numpy()
    n = len(r)
    chi2 = float(np.sum((r / sigma) ** 2)) * n_eff / n           # chi-square on the independent count
    dof = max(1.0, n_eff - n_params)
    p_chi2 = float(stats.chi2.sf(chi2, dof))
    trends = []
    maxlags = max(1, int(round(n / max(n_eff, 1.0))))             # the correlation length in points
    for col, unit in (("temperature_C", "1/K"), ("measured", "1/(rel. density)"), ("time_s", "1/s")):
        x = table[col].to_numpy(float)
        if np.ptp(x) == 0:
            continue
        ols = sm.OLS(r, sm.add_constant(x)).fit(cov_type="HAC", cov_kwds={"maxlags": maxlags})
        trends.append({"against": col, "slope": float(ols.params[1]), "unit": unit, "p": float(ols.pvalues[1])})
    means = per_curve.set_index("curve")["mean"]
    rates = table.groupby("curve", sort=False).rate_K_per_min.first()
    if rates.nunique() >= 3:
        lr = stats.linregress(np.log(rates.to_numpy()), means.loc[rates.index].to_numpy())
        trends.append({"against": "ln(heating rate)", "slope": float(lr.slope), "unit": "per ln(K/min)",
                       "p": float(lr.pvalue)})
    trends = pd.DataFrame(trends)
    reasons = []
    if p_chi2 < ALPHA:
        reasons.append(f"RMSE {np.sqrt(np.mean(r ** 2)):.4f} above the noise {sigma:.4f} (chi-square p = {p_chi2:.1e})")
    corr = per_curve[per_curve.ljung_box_p < ALPHA]
    if len(corr):
        reasons.append(f"autocorrelated on {len(corr)} of {len(per_curve)} curves (Ljung-Box p < {ALPHA})")
    for t in trends.itertuples():
        if t.p < ALPHA:
            reasons.append(f"trend against {t.against} (p = {t.p:.1e})")
    verdict = "systematic: " + "; ".join(reasons) if reasons else "consistent with noise"
    return {"per_curve": per_curve, "trends": trends, "n": n, "n_eff": n_eff, "chi2": chi2, "dof": dof,
            "p_chi2": p_chi2, "sigma": sigma, "verdict": verdict, "systematic": bool(reasons)}
