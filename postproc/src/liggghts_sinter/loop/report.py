"""One markdown report per loop run (``DIR/report.md``) with its figures and CSVs: measured vs
model before and after, residuals before and after, the candidates, the chosen effect, its
parameters and their uncertainty, the residual diagnostics and the before/after table."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..plotting.common import pyplot, save_figure
from .calibrate import SEP, predict
from .candidates import effect_table

__all__ = ["write_report", "before_after_table", "md_table", "plot_curves", "plot_residuals"]


def before_after_table(points: pd.DataFrame) -> pd.DataFrame:
    """Per curve and role: RMSE and the largest absolute residual before (baseline) and after (chosen effects)."""
    rows = []
    for (label, role), g in points.groupby(["curve", "role"], sort=False):
        rows.append({"curve": label, "role": role, "n": len(g),
                     "rmse_before": float(np.sqrt(np.mean(g.residual_before ** 2))),
                     "rmse_after": float(np.sqrt(np.mean(g.residual_after ** 2))),
                     "max_abs_before": float(np.abs(g.residual_before).max()),
                     "max_abs_after": float(np.abs(g.residual_after).max())})
    for role, g in points.groupby("role", sort=False):
        rows.append({"curve": f"all {role}", "role": role, "n": len(g),
                     "rmse_before": float(np.sqrt(np.mean(g.residual_before ** 2))),
                     "rmse_after": float(np.sqrt(np.mean(g.residual_after ** 2))),
                     "max_abs_before": float(np.abs(g.residual_before).max()),
                     "max_abs_after": float(np.abs(g.residual_after).max())})
    return pd.DataFrame(rows)


def _dense_curves(result) -> pd.DataFrame:
    """Model curves on a fine temperature grid over each curve's data, before and after."""
    system = result.dataset.system()
    out = []
    for c in result.dataset.curves:
        if c.label not in result.fit_labels + result.validate_labels:
            continue
        t = np.linspace(c.data.time_s.min(), c.data.time_s.max(), 150)
        for which, fit in (("before", result.baseline), ("after", result.final)):
            m = predict(c, system, fit.values, fit.effects(), times_s=t)
            out.append(pd.DataFrame({"curve": c.label, "model": which, "time_s": t,
                                     "temperature_C": m.temperature_C, "relative_density": m.relative_density}))
    return pd.concat(out, ignore_index=True)


def _x_axis(points) -> tuple:
    """Temperature, unless a curve has a hold (then its points pile up at one temperature): time."""
    held = any((np.diff(g.temperature_C.to_numpy()) <= 0).any() for _, g in points.groupby("curve"))
    return ("time_s", 1 / 60.0, "time from the schedule's start [min]") if held else ("temperature_C", 1.0, "temperature [°C]")


def plot_curves(points, dense, path, dem_points=None):
    """Measured vs model before and after (``points.csv`` and ``fig_curves.csv`` of a report)."""
    plt = pyplot()
    labels = list(dict.fromkeys(points.curve))
    x, f, xlabel = _x_axis(points)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, which in zip(axes, ("before", "after")):
        for i, label in enumerate(labels):
            p = points[points.curve == label]
            d = dense[(dense.curve == label) & (dense.model == which)]
            role = p.role.iloc[0]
            ax.plot(p[x] * f, p.measured, "o" if role == "fitted" else "s", ms=3.5, color=colours[i % 10],
                    mfc="none" if role != "fitted" else colours[i % 10], label=f"{label} measured ({role})")
            ax.plot(d[x] * f, d.relative_density, "-", color=colours[i % 10], lw=1.2)
            if dem_points is not None:
                g = dem_points[dem_points.curve == label]
                ax.plot(g[x] * f, g[f"{which}_dem"], "--", color=colours[i % 10], lw=1.0,
                        label="DEM (dashed)" if i == 0 else None)
        ax.set_xlabel(xlabel)
        ax.set_title("baseline (no effect)" if which == "before" else "after (chosen effects)")
    axes[0].set_ylabel("relative density")
    axes[0].legend(fontsize=7)
    save_figure(fig, path)


def plot_residuals(points, sigma, path):
    """The residuals before and after, with the noise band (``points.csv`` of a report)."""
    plt = pyplot()
    x, f, xlabel = _x_axis(points)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, col, title in zip(axes, ("residual_before", "residual_after"), ("baseline", "after")):
        for label, g in points.groupby("curve", sort=False):
            ax.plot(g[x] * f, g[col], "o-", ms=3, lw=0.8, label=f"{label} ({g.role.iloc[0]})")
        ax.axhspan(-sigma, sigma, color="0.85", zorder=0, label=f"±σ = {sigma:g}")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel(xlabel)
        ax.set_title(f"residual model − measured, {title}")
    axes[0].set_ylabel("Δρ_rel")
    axes[0].legend(fontsize=7)
    save_figure(fig, path)


def md_table(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A DataFrame as a markdown table."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        cells = [format(v, floatfmt) if isinstance(v, (float, np.floating)) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _param_rows(fit) -> pd.DataFrame:
    rows = []
    for k in fit.result.var_names:
        se = (fit.stderr_widened or {}).get(k)
        rows.append({"parameter": k, "value": fit.values[k], "at bound": fit.at_bound.get(k, "-"),
                     "1σ (covariance)": _sigma_text(fit, k, fit.stderr.get(k)),
                     "1σ widened (n/n_eff)": _sigma_text(fit, k, se),
                     **({"posterior median ± 1σ": "{:.4g} ± {:.2g}".format(*fit.posterior[k])} if fit.posterior else {})})
    return pd.DataFrame(rows)


def _sigma_text(fit, k, se) -> str:
    """An uncertainty, or "not identifiable" where the data do not fix the parameter (A76)."""
    par = fit.result.params[k]
    if se is None and getattr(fit.result, "aborted", False):
        return "- (not converged)"
    if k in fit.unidentified or se is None or not np.isfinite(se) or (np.isfinite(par.max - par.min) and se > par.max - par.min):
        return "not identifiable"
    return f"{se:.3g}"


def _fit_status(name: str, fit) -> str:
    starts = f"best of {fit.starts} starts, {fit.reached} reached it" if fit.starts > 1 else "one start"
    if fit.converged:
        text = f"**{name}**: converged ({starts}, {fit.nfev} evaluations)."
    else:
        text = f"**{name}: did not converge** — " + "; ".join(fit.problems) + f" ({starts})."
    if fit.unidentified:
        text += " Not identifiable: " + "; ".join(f"{k} ({why})" for k, why in fit.unidentified.items()) + "."
    return text


def _curve_rows(result) -> pd.DataFrame:
    rows = []
    for c in result.dataset.curves:
        role = "fitted" if c.label in result.fit_labels else "held-out" if c.label in result.validate_labels else "unused"
        rows.append({"curve": c.label, "role": role, "program": c.program, "points": len(c.data),
                     "green density": c.green_density, "notes": "; ".join(c.notes) or "-"})
    return pd.DataFrame(rows)


def _next_measurements(result) -> list:
    """What to measure next: the degeneracies' separating measurements and what the candidates
    that this dataset cannot identify need."""
    out = [f"- {d['reading']} (r = {d['r']:+.2f} in the fit with {d['model']}): measure {d['measure']}."
           for d in result.degeneracies]
    for r in result.rounds:
        for row in r.itertuples():
            if str(row.identifiable).startswith("no: "):
                line = f"- {row.added} is indistinguishable on this dataset: it {row.identifiable[4:]}."
                if line not in out:
                    out.append(line)
    return out


def _heldout_line(result) -> str:
    H = result.heldout_rmse
    b, a = H.get(result.baseline.model.label), H.get(result.final.model.label)
    if b is None:
        return "Held-out RMSE: none (nothing held out)."
    return f"Held-out RMSE of the gate ({result.gate.text}): before {b:.4f}, after {a:.4f}."


def write_report(result, out_dir, extra_sections: list[str] | None = None, dem=None) -> Path:
    """Write ``out_dir/report.md`` with its figures and CSVs; returns its path. ``dem``: the DEM
    stage (:func:`~.confirm.dem_confirm`), whose before/after table then leads the report."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ds, pts = result.dataset, result.points
    pts.to_csv(out / "points.csv", index=False)
    dense = _dense_curves(result)
    dense.to_csv(out / "fig_curves.csv", index=False)
    plot_curves(pts, dense, out / "fig_curves.png", dem.points if dem is not None else None)
    pts[["curve", "role", "time_s", "temperature_C", "residual_before", "residual_after"]].to_csv(out / "fig_residuals.csv",
                                                                                         index=False)
    plot_residuals(pts, result.sigma, out / "fig_residuals.png")
    table = before_after_table(pts)
    table.to_csv(out / "before_after.csv", index=False)
    for i, r in enumerate(result.rounds, 1):
        r.to_csv(out / f"candidates_round{i}.csv", index=False)
    effects = effect_table()
    L = [f"# Loop report: {ds.name}", "",
         f"Dataset `{ds.path}` ({ds.kind}; {ds.source}). Material table `{ds.material.name}`, types "
         f"{list(ds.types)}, mean diameter {list(ds.diameters_um)} µm, green density {ds.green_density}. "
         f"Noise σ = {result.sigma:g} ({ds.noise_source}).", "",
         md_table(_curve_rows(result)), "",
         f"Fitted: {', '.join(result.fit_labels)}. Held out: {', '.join(result.validate_labels) or 'none'}. "
         f"The held-out gate: {result.gate.text}."
         + (" **Nothing was held out: the choice of an effect rests on BIC alone.**" if result.gate.kind == "none" else "")
         + f" T_ref = {result.T_ref_K:.0f} K. Forward model of the search: reduced"
         + ("; the reported numbers: DEM runs (first table)" if dem is not None else " (no DEM stage run)")
         + f". Run time {result.timing_s.get('loop', 0) + (dem.wall_s if dem is not None else 0):.0f} s.", "",
         "## Result", ""]
    if result.chosen:
        L.append(f"**Effect(s) found: {', '.join(result.chosen)}.**")
    else:
        L.append("**No effect found**: the baseline calibration is kept.")
    L += [""] + [f"- round {i}: {c}" for i, c in enumerate(result.confidence, 1)] + [""]
    L += [_fit_status("baseline", result.baseline), ""]
    if result.final is not result.baseline:
        L += [_fit_status("after", result.final), ""]
    if result.evidence:
        L += ["**Declared values the fit contradicts:**", ""] + [f"- {e}" for e in result.evidence] + [""]
    if result.suspects:
        L += ["**Table inputs the residual points at:**", ""] + [f"- {s}" for s in result.suspects] + [""]
    if dem is not None:
        from .confirm import dem_verdict
        verdict = dem_verdict(result, dem)
        L += [f"**{verdict}**", ""] if verdict else []
    for name in result.chosen:
        e = effects[name]
        pars = ", ".join(f"{p} = {result.final.values[f'{name}{SEP}{p}']:.4g} {s['unit']}"
                         + ("" if p in e.fitted else " (kept, A62)") for p, s in e.parameters.items())
        L += [f"- **{name}** ({e.where}): {e.physics} Source: {e.source}. Fitted: {pars}."]
    if dem is not None:
        from .confirm import dem_section
        dem.points.to_csv(out / "dem_points.csv", index=False)
        L += [""] + dem_section(result, dem)
    L += ["", "## Before / after, reduced model (the search)" if dem is not None else "## Before / after", "",
          "RMSE and max |Δρ_rel| of model − measured per curve, baseline (no effect) and after (chosen effects)"
          + (", reduced model (solid lines of the figure; DEM dashed)." if dem is not None else "."), "",
          md_table(table), "",
          _heldout_line(result), "",
          "![measured vs model](fig_curves.png)", "", "![residuals](fig_residuals.png)", "",
          "## Parameters", "", "Baseline:", "", md_table(_param_rows(result.baseline)), "",
          "After:", "", md_table(_param_rows(result.final)), "",
          f"T_ref_K = {result.T_ref_K:.0f} K (fixed). Uncertainties: lmfit covariance scaled by the reduced "
          "chi-square; widened by sqrt(n / n_eff) for correlated points (A59).", "",
          "## What to measure next", ""] + (_next_measurements(result) or ["- nothing this dataset leaves open."]) + [
          "", "## Residual: noise or systematic?", ""]
    for which, d in (("baseline", result.diagnostics_before), ("after", result.diagnostics_after)):
        L += [f"**{which}** — {d['verdict']}. n = {d['n']} points, counted as n_eff = {d['n_eff']:.1f} independent "
              f"(lag-1 autocorrelation, A59); chi-square {d['chi2']:.1f} on {d['dof']:.1f} dof (p = {d['p_chi2']:.2g}).", "",
              md_table(d["per_curve"]), ""]
        if len(d["trends"]):
            L += ["Trends of the residual (OLS, HAC errors):", "", md_table(d["trends"]), ""]
    L += ["## Candidates", "",
          "Each candidate refitted with the calibrated parameters from several starts; judged only on a fit that "
          "converged with no parameter at a bound, and only where this dataset can identify it; accepted when it "
          "passes the held-out gate (RMSE ≤ 0.8×; the validation curves not worse) and, of those, has the smallest "
          "BIC, at least 6 below the current model's (A62, A76). n_eff per round: "
          + ", ".join(f"{n:.1f}" for n in result.n_eff) + ".", ""]
    for i, r in enumerate(result.rounds, 1):
        cols = ["model", "k", "starts", "rmse_fit", "heldout_rmse", "heldout_ratio", "validation_ratio", "d_bic",
                "akaike_weight", "identifiable", "judged", "accepted"]
        L += [f"Round {i}:", "", md_table(r[cols]), ""]
    L += ["Candidate library (data/effects.toml):", "",
          md_table(pd.DataFrame([{"effect": e.name, "where": e.where, "physics": e.physics, "source": e.source}
                            for e in effects.values()])), ""]
    L += list(extra_sections or [])
    path = out / "report.md"
    path.write_text("\n".join(L) + "\n")
    return path
