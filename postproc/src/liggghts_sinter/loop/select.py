"""The loop: calibrate, look at the residual, try every candidate effect, keep what the held-out
data and an information criterion both support, refit with it (A62, A76).

Every fit is multi-started and assessed; a candidate is judged only on a fit that worked and where
the dataset can identify it. The held-out gate (:func:`design`) leaves out each curve with three
or more fitted curves, else blocks of every curve; the validation curves must not get worse. Of
the candidates that pass, the smallest BIC wins if it falls by at least DELTA_BIC. Declared values
are priors; evidence against them, parameter pairs the data cannot separate and the table inputs
the residual points at are named (:func:`evidence`, :func:`degeneracies`, :func:`table_suspects`).
How to read the verdicts: docs/loop-data.md.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .calibrate import SEP, Fit, Model, calibrate, calibrate_best, default_params, predict, \
    reference_temperature_K, start_values
from .candidates import applicable_effects, identifiable
from .residuals import diagnose

__all__ = ["LoopResult", "run_loop", "design", "Gate", "H_GAIN", "DELTA_BIC", "BLOCKS", "CANDIDATE_STARTS",
           "BASELINE_STARTS", "CORRELATED", "EVIDENCE_SIGMA"]

H_GAIN = 0.8          # held-out RMSE must fall to <= 80 % of the current model's (A62)
DELTA_BIC = -6.0      # and BIC by >= 6 ("strong" evidence, Kass & Raftery 1995) (A62)
BLOCKS = 3            # blocks per curve of the held-out gate with fewer than three fitted curves (A76)
BASELINE_STARTS = 3   # multi-starts of the baseline (the best decades of the scan)
CANDIDATE_STARTS = 3  # of each candidate: its default and Latin-hypercube points of its bounds
CORRELATED = 0.95     # |r| above which two parameters are named as not separated by the data
EVIDENCE_SIGMA = 3.0  # a fitted declared value this many sigma from its declaration is evidence
SCAN_DECADES = np.arange(-6.0, 6.01, 0.5)    # coarse start of log10_dD0_ref around the table's value
MIN_POINTS = 5        # points of a curve at least: its residual's tests need a few


@dataclass(frozen=True)
class Gate:
    kind: str                  # "curves" | "blocks" | "validation" | "none"
    blocks: int = 0
    second: bool = False       # the validation curves as a second gate

    @property
    def text(self) -> str:
        first = {"curves": "each fitted curve left out in turn",
                 "blocks": f"each of {self.blocks} blocks (in time) of every fitted curve left out in turn",
                 "validation": "the validation curves", "none": "nothing: every point is fitted"}[self.kind]
        return first + ("; the validation curves must not get worse" if self.second else "")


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
    gate: Gate = Gate("none")
    evidence: list = field(default_factory=list)        # sentences: declared values the fit contradicts
    degeneracies: list = field(default_factory=list)    # dicts: a, b, r, reading, measure
    suspects: list = field(default_factory=list)        # sentences: table inputs the residual points at
    validation_rmse: dict = field(default_factory=dict)  # model label -> RMSE on the validation curves
    candidate_fits: dict = field(default_factory=dict)  # model label -> Fit of every candidate tried


def design(fit_curves, val_curves, blocks: int | None = None) -> Gate:
    """The held-out gate of these curves (module docstring); ``blocks``: None = BLOCKS, 0 = none."""
    blocks = BLOCKS if blocks is None else int(blocks)
    if len(fit_curves) >= 3:
        return Gate("curves", second=bool(val_curves))
    n_min = min(len(c.data) for c in fit_curves)
    blocks = min(blocks, n_min // 2)
    if blocks >= 2:
        return Gate("blocks", blocks, second=bool(val_curves))
    return Gate("validation") if val_curves else Gate("none")


def _blocks_of(curve, n: int) -> np.ndarray:
    """Block index (0 .. n-1) of every point of the curve, contiguous in time."""
    k = len(curve.data)
    return np.minimum((np.arange(k) * n) // k, n - 1)


def _curve_points(curves, system, fit: Fit, role: str) -> pd.DataFrame:
    out = []
    for c in curves:
        m = predict(c, system, fit.values, fit.effects())
        out.append(pd.DataFrame({"curve": c.label, "role": role, "rate_K_per_min": c.rate_K_per_min or np.nan,
                                 "time_s": c.data.time_s.to_numpy(), "temperature_C": c.data.temperature_C.to_numpy(),
                                 "measured": c.data.relative_density.to_numpy(),
                                 "model": m.relative_density.to_numpy()}))
    df = pd.concat(out, ignore_index=True)
    df["residual"] = df.model - df.measured
    return df


def _rmse(x) -> float:
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x ** 2))) if x.size else float("nan")


def _ic(fit: Fit, n_eff: float) -> tuple:
    base = n_eff * np.log(fit.rss / fit.n_points) + fit.prior_chi2
    return base + 2 * fit.n_varys, base + fit.n_varys * np.log(n_eff)


class _Search:
    """What every fit of one loop run shares: the curves, the system, the gate, the priors."""

    def __init__(self, dataset, fit_curves, val_curves, gate: Gate, sigma, priors, max_nfev):
        self.ds, self.fit_curves, self.val_curves, self.gate = dataset, fit_curves, val_curves, gate
        self.system, self.sigma, self.priors, self.max_nfev = dataset.system(), sigma, priors, max_nfev

    def fit(self, model, start, curves=None, masks=None, priors=True):
        return calibrate(self.ds, curves or self.fit_curves, model, start, system=self.system, noise=self.sigma,
                         max_nfev=self.max_nfev, masks=masks, priors=self.priors if priors else None)

    def declared_misses(self, fit: Fit) -> list:
        """A fold's declared values as held-out measurements (A76): the fitted value's distance from
        the declared one, in density units (times noise / its sigma), for every fitted one."""
        return [(fit.values[k] - v) * self.sigma / s for k, (v, s) in self.priors.items() if k in fit.result.var_names]

    def fit_best(self, model, starts):
        return calibrate_best(self.ds, self.fit_curves, model, starts, system=self.system, noise=self.sigma,
                              max_nfev=self.max_nfev, priors=self.priors)

    def heldout(self, model: Model, full: Fit) -> float | None:
        """The gate's held-out RMSE of ``model`` (None with nothing held out)."""
        g = self.gate
        if g.kind == "none":
            return None
        if g.kind == "validation":
            return _rmse(_curve_points(self.val_curves, self.system, full, "held-out").residual)
        # each fold is fitted without the declared values, which are held out with its points
        res = []
        if g.kind == "curves":
            for out in self.fit_curves:
                f = self.fit(model, full.values, curves=[c for c in self.fit_curves if c is not out], priors=False)
                res.append(_curve_points([out], self.system, f, "held-out").residual.to_numpy())
                res.append(self.declared_misses(f))
        else:
            for b in range(g.blocks):
                masks = {c.label: _blocks_of(c, g.blocks) != b for c in self.fit_curves}
                f = self.fit(model, full.values, masks=masks, priors=False)
                pts = _curve_points(self.fit_curves, self.system, f, "held-out")
                left = np.concatenate([_blocks_of(c, g.blocks) == b for c in self.fit_curves])
                res.append(pts.residual.to_numpy()[left])
                res.append(self.declared_misses(f))
        return _rmse(np.concatenate(res))

    def validation(self, fit: Fit) -> float | None:
        return _rmse(_curve_points(self.val_curves, self.system, fit, "held-out").residual) if self.val_curves else None


def _scan_starts(search: _Search, model: Model, start: dict, n: int) -> list:
    """Starts of the baseline: the ``n`` best decades of a coarse scan of log10_dD0_ref (local
    minima of the squared error, a decade apart at least): the literature value can be decades off
    for another powder, and one scan minimum can be a local one."""
    key = next((k for k in model.params if k.startswith("log10_dD0_ref_")), None)
    if key is None:
        return [start]
    sse = []
    for dec in SCAN_DECADES:
        trial = dict(start, **{key: start[key] + dec})
        try:
            sse.append(sum(float(np.sum((predict(c, search.system, trial, {}).relative_density.to_numpy()
                                         - c.data.relative_density.to_numpy()) ** 2)) for c in search.fit_curves))
        except ValueError as exc:          # outside what the forward model accepts
            if not str(exc).startswith("reduced model:"):
                raise
            sse.append(np.inf)
    sse = np.asarray(sse)
    order = [int(i) for i in np.argsort(sse) if np.isfinite(sse[i])]
    picked = []
    for i in order:
        if all(abs(SCAN_DECADES[i] - SCAN_DECADES[j]) >= 1.0 for j in picked):
            picked.append(i)
        if len(picked) == n:
            break
    return [dict(start, **{key: start[key] + SCAN_DECADES[i]}) for i in picked] or [start]


def _candidate_starts(current: Fit, effect, n: int, seed: int = 7) -> list:
    """The current fit's values with the effect's fitted parameters at their defaults, and n - 1
    Latin-hypercube points of their bounds."""
    names = [p for p in effect.fitted]
    out = [dict(current.values)]
    if n <= 1 or not names:
        return out
    rng = np.random.default_rng(seed)
    u = (np.argsort(rng.random((n - 1, len(names))), axis=0) + rng.random((n - 1, len(names)))) / (n - 1)
    for row in u:
        s = dict(current.values)
        for p, x in zip(names, row):
            spec = effect.parameters[p]
            s[f"{effect.name}{SEP}{p}"] = float(spec["lower"] + x * (spec["upper"] - spec["lower"]))
        out.append(s)
    return out


def _priors(dataset, sigma: float, start: dict) -> dict:
    """parameter -> (declared value, 1-sigma): the green density (its declared uncertainty, else
    the noise of a point: it is the curves' first point), and every quantity of the dataset's
    ``uncertainty`` table at its declared (start) value (A76)."""
    unc = dict(getattr(dataset, "uncertainty", {}) or {})
    out = {"green_density": (float(dataset.green_density), float(unc.pop("green_density", sigma)))}
    for k, s in unc.items():
        if k in start:
            out[k] = (float(start[k]), float(s))
    return out


def run_loop(dataset, fit=None, validate=None, params=None, effects="all", max_effects: int = 2,
             max_nfev: int = 400, posterior: dict | None = None, blocks: int | None = None,
             jobs: int | None = None, log=print) -> LoopResult:
    """The whole loop on ``dataset`` (:func:`~.dataset.load_dataset`). ``fit`` / ``validate``:
    curves by label or heating rate (default: with three or more curves, fit all but the middle
    rate and validate that one; else fit all); ``blocks``: the held-out blocks per curve with fewer
    than three fitted curves (None: BLOCKS; 0: none); ``jobs``: candidates judged at a time
    (default: the machine's cores, at most 4)."""
    jobs = min(4, os.cpu_count() or 1) if jobs is None else int(jobs)
    import time
    t0 = time.time()
    curves = dataset.curves
    if fit is None:
        order = sorted(curves, key=lambda c: c.rate_K_per_min or 0.0)
        val = [order[len(order) // 2]] if len(order) >= 3 and validate is None else []
        fit_curves = [c for c in curves if c not in val]
    else:
        fit_curves = _unique(dataset.curve(k) for k in fit)
        val = None
    if validate is not None:
        val = _unique(dataset.curve(k) for k in validate)
        both = [c.label for c in val if c in fit_curves]
        if both:
            raise ValueError(f"curve(s) {', '.join(both)} both fitted (--fit) and held out (--validate): a held-out "
                             "curve must not be fitted")
        if fit is None:
            fit_curves = [c for c in curves if c not in val]
    elif val is None:
        val = [c for c in curves if c not in fit_curves]
    if not fit_curves:
        raise ValueError(f"{dataset.path}: no curve left to fit")
    if blocks is not None and len(fit_curves) >= 3:     # the gate holds out whole curves then: blocks unused
        raise ValueError(f"--validate-blocks applies with fewer than three fitted curves; {len(fit_curves)} are fitted, "
                         "and each of them is held out in turn")
    few = [f"{c.label!r} ({len(c.data)})" for c in fit_curves + val if len(c.data) < MIN_POINTS]
    if few:
        raise ValueError(f"{dataset.path}: curve(s) {', '.join(few)} have fewer than {MIN_POINTS} points: too few to "
                         "fit or test a curve")
    val_curves = list(val)
    gate = design(fit_curves, val_curves, blocks)
    sigma = dataset.sigma
    T_ref = reference_temperature_K(fit_curves)
    base_model = Model(default_params(dataset, params))
    start = start_values(dataset, T_ref, base_model.params)
    search = _Search(dataset, fit_curves, val_curves, gate, sigma, _priors(dataset, sigma, start), max_nfev)
    log(f"loop: {dataset.name}: fit {', '.join(c.label for c in fit_curves)}; validate "
        f"{', '.join(c.label for c in val_curves) or 'none'}; held out: {gate.text}; T_ref {T_ref:.0f} K")
    baseline = search.fit_best(base_model, _scan_starts(search, base_model, start, BASELINE_STARTS))
    cands = applicable_effects(effects, [float(np.max(c.schedule.pressure_points[1])) for c in curves])
    current, chosen, rounds, confidence, H, V, tried = baseline, [], [], [], {}, {}, {}
    H[baseline.model.label] = search.heldout(baseline.model, baseline)
    V[baseline.model.label] = search.validation(baseline)
    log(f"loop: baseline RMSE {np.sqrt(baseline.rss / baseline.n_points):.4f}, held-out "
        f"{_fmt(H[baseline.model.label])} ({time.time() - t0:.0f} s)" + _problem_text(baseline))
    while len(chosen) < max_effects:
        def judge(e, current=current):
            """The candidate's row: identifiable, its multi-started fit, judged or why not, H and V."""
            m = Model(current.model.params, current.model.effects + (e.name,))
            why = identifiable(e, fit_curves)
            row = {"model": m.label, "added": e.name, "identifiable": "yes" if not why else "no: " + why}
            if why:
                log(f"loop: + {e.name}: not judged ({why})")
                return dict(row, judged=f"not judged: {why}")
            f = search.fit_best(m, _candidate_starts(current, e, CANDIDATE_STARTS))
            if f.problems:
                log(f"loop: + {e.name}: not judged ({'; '.join(f.problems)})")
                return dict(row, judged="not judged: " + "; ".join(f.problems), fit=f)
            h, v = search.heldout(m, f), search.validation(f)
            log(f"loop: + {e.name}: RMSE {np.sqrt(f.rss / f.n_points):.4f}, held-out {_fmt(h)} ({time.time() - t0:.0f} s)")
            return dict(row, judged="judged", fit=f, H=h, V=v)

        # the kernel releases the GIL: candidates side by side on the machine's cores
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            rows = list(pool.map(judge, [e for e in cands if e.name not in chosen]))
        fits = {"(none)": current}
        for r in rows:
            if "fit" in r:
                fits[r["added"]] = tried[r["model"]] = r["fit"]
            if r["judged"] == "judged":
                H[r["model"]], V[r["model"]] = r["H"], r["V"]
        judged = [r for r in rows if r["judged"] == "judged"]
        best = min([current] + [r["fit"] for r in judged],
                   key=lambda f: H[f.model.label] if H.get(f.model.label) is not None else f.rss)
        n_eff = float(sum(diagnose(_curve_points(fit_curves, search.system, best, "fitted"), sigma,
                                   best.n_varys)["per_curve"].n_eff))
        table = _round_table(current, rows, H, V, n_eff, gate)
        rounds.append(table)
        acc = table[table.accepted]
        if acc.empty:
            confidence.append(_no_effect_sentence(table, chosen, gate))
            break
        b = acc.sort_values("bic").iloc[0]
        confidence.append(_chosen_sentence(table, b, acc, gate))
        chosen.append(b.added)
        current = fits[b.added]
    final = current
    if posterior:
        final = calibrate(dataset, fit_curves, final.model, final.values, system=search.system, noise=sigma,
                          max_nfev=max_nfev, posterior=posterior, priors=search.priors)
    for f in (baseline, final):      # uncertainties widened for correlated points (A59)
        ne = float(sum(diagnose(_curve_points(fit_curves, search.system, f, "fitted"), sigma, f.n_varys)["per_curve"].n_eff))
        f.n_eff = ne
        f.stderr_widened = {k: (None if v is None else v * np.sqrt(f.n_points / ne)) for k, v in f.stderr.items()}
        if f.n_varys > ne:
            f.unidentified["all"] = (f"{f.n_varys} free parameters on {ne:.1f} independent points of the residual "
                                     "(A59): fit fewer (--params) or add curves")
    parts = [(fit_curves, "fitted")] + ([(val_curves, "held-out")] if val_curves else [])
    pts_b = pd.concat([_curve_points(c, search.system, baseline, r) for c, r in parts], ignore_index=True)
    pts_a = pd.concat([_curve_points(c, search.system, final, r) for c, r in parts], ignore_index=True)
    points = pts_b.rename(columns={"model": "before", "residual": "residual_before"})
    points["after"], points["residual_after"] = pts_a.model.to_numpy(), pts_a.residual.to_numpy()
    diag_b = diagnose(pts_b[pts_b.role == "fitted"], sigma, baseline.n_varys)
    diag_a = diagnose(pts_a[pts_a.role == "fitted"], sigma, final.n_varys)
    result = LoopResult(dataset, tuple(c.label for c in fit_curves), tuple(c.label for c in val_curves), T_ref,
                        sigma, baseline, final, rounds, chosen, confidence, [float(r.attrs["n_eff"]) for r in rounds],
                        diag_b, diag_a, points, H, {"loop": time.time() - t0}, gate, validation_rmse=V,
                        candidate_fits=tried)
    result.evidence = evidence(result, search.priors)
    result.degeneracies = degeneracies(result)
    result.suspects = table_suspects(result)
    return result


def _unique(curves) -> list:
    out = []
    for c in curves:
        if all(c is not x for x in out):
            out.append(c)
    return out


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.4f}"


def _problem_text(fit: Fit) -> str:
    return "" if fit.converged else " — did not converge: " + "; ".join(fit.problems)


def _round_table(current: Fit, rows: list, H: dict, V: dict, n_eff: float, gate: Gate) -> pd.DataFrame:
    """One row per model of the round (the current one first): fit, held-out and validation
    RMSE and their ratios, AIC/BIC and their change, Akaike weight, identifiable, judged, accepted."""
    out = []
    for added, f, row in [("(none)", current, {"identifiable": "-", "judged": "current model"})] + \
            [(r["added"], r.get("fit"), r) for r in rows]:
        label = f.model.label if f is not None else row["model"]
        judged = row["judged"] == "judged" or added == "(none)"
        aic, bic = _ic(f, n_eff) if f is not None else (np.nan, np.nan)
        out.append({"model": label, "added": added, "k": f.n_varys if f is not None else np.nan,
                    "rmse_fit": np.sqrt(f.rss / f.n_points) if f is not None else np.nan,
                    "heldout_rmse": H.get(label) if judged and H.get(label) is not None else np.nan,
                    "validation_rmse": V.get(label) if judged and V.get(label) is not None else np.nan,
                    "aic": aic if judged else np.nan, "bic": bic if judged else np.nan,
                    "identifiable": row["identifiable"], "judged": row["judged"],
                    "starts": f"{f.reached}/{f.starts}" if f is not None else "-"})
    t = pd.DataFrame(out)
    h0, v0 = t.heldout_rmse.iloc[0], t.validation_rmse.iloc[0]
    t["d_aic"], t["d_bic"] = t.aic - t.aic.iloc[0], t.bic - t.bic.iloc[0]
    w = np.exp(-0.5 * (t.aic - t.aic.min()))
    t["akaike_weight"] = (w / w.sum()).fillna(0.0)
    t["heldout_ratio"] = t.heldout_rmse / h0 if np.isfinite(h0) else np.nan
    t["validation_ratio"] = t.validation_rmse / v0 if np.isfinite(v0) else np.nan
    ok = (t.added != "(none)") & (t.judged == "judged") & (t.d_bic <= DELTA_BIC)
    if gate.kind != "none":
        ok &= t.heldout_ratio <= H_GAIN
    if gate.second:
        ok &= t.validation_ratio <= 1.0
    t["accepted"] = ok
    t.attrs["n_eff"] = n_eff
    return t


def _no_effect_sentence(table: pd.DataFrame, chosen: list, gate: Gate) -> str:
    judged = table[(table.added != "(none)") & (table.judged == "judged")]
    further = "further " if chosen else ""
    if judged.empty:
        n = int((table.added != "(none)").sum())
        return f"no {further}effect found: no candidate could be judged ({n} tried; see the candidates' table)" if n \
            else "no candidate effect applies"
    b = judged.sort_values("bic").iloc[0]
    held = f"the held-out RMSE by x{b.heldout_ratio:.2f} (needs <= x{H_GAIN}), " if gate.kind != "none" else ""
    return (f"no {further}effect found: the best judged candidate ({b.added}) changes {held}BIC by {b.d_bic:+.1f} "
            f"(needs <= {DELTA_BIC:+.0f}); Akaike weight of the current model {table.akaike_weight.iloc[0]:.2f}"
            + ("; nothing was held out: BIC alone decides" if gate.kind == "none" else ""))


def _chosen_sentence(table: pd.DataFrame, b, acc: pd.DataFrame, gate: Gate) -> str:
    others = table[(table.added != b.added)].sort_values("akaike_weight", ascending=False)
    runner = others.iloc[0]
    held = (f"held-out RMSE x{b.heldout_ratio:.2f} ({table.heldout_rmse.iloc[0]:.4f} -> {b.heldout_rmse:.4f}), "
            if gate.kind != "none" else "nothing held out (BIC alone decides), ")
    val = f"validation x{b.validation_ratio:.2f}, " if gate.second else ""
    return (f"{b.added}: {held}{val}BIC {b.d_bic:+.1f}, Akaike weight {b.akaike_weight:.2f} (next: {runner.model}, "
            f"{runner.akaike_weight:.2f})" + ("" if len(acc) == 1 else
                                            f"; also passed the gates: {', '.join(x for x in acc.added if x != b.added)}"))


# --- what the fit says about the inputs --------------------------------------------------------

#: parameter kind -> what it is, for the readings of degeneracies and evidence
_KIND = {"dH_gb": "the activation enthalpy", "log10_dD0_ref": "the mobility (delta D0gb at T_ref)",
         "green_density": "the green density", "T_act": "the activation temperature", "psi": "the dihedral angle",
         "diameter_um": "the particle size", "closure_density": "the pore-closure density",
         "thermal_lag__tau_s": "a thermal lag", "die_friction__beta": "the die friction (effective pressure)",
         "theoretical_density__factor": "the density measure (theoretical density)",
         "dilatometer_expansion__alpha_per_K": "an expansion left in the record",
         "grain_growth__log10_k0": "grain growth", "grain_growth__m": "grain growth's slowing of the mobility"}
#: frozenset of two kinds -> the measurement that separates them
_SEPARATE = {
    frozenset({"log10_dD0_ref", "die_friction__beta"}): "a second applied pressure",
    frozenset({"theoretical_density__factor", "green_density"}): "the green density measured (by geometry and mass)",
    frozenset({"dH_gb", "log10_dD0_ref"}): "another heating rate, or an isothermal hold",
    frozenset({"thermal_lag__tau_s", "dH_gb"}): "a third heating rate, or a hold (the lag shows where the rate changes)",
    frozenset({"thermal_lag__tau_s", "log10_dD0_ref"}): "another heating rate, or a hold",
    frozenset({"grain_growth__log10_k0", "log10_dD0_ref"}): "an isothermal hold, or the grain size measured after the run",
    frozenset({"grain_growth__log10_k0", "dH_gb"}): "an isothermal hold, or the grain size measured after the run",
    frozenset({"dilatometer_expansion__alpha_per_K", "dH_gb"}): "the record's expansion on cooling (no sintering there)",
    frozenset({"T_act", "log10_dD0_ref"}): "points below the present onset (the start of densification)",
    frozenset({"diameter_um", "log10_dD0_ref"}): "the particle size measured (it enters only with the mobility here)",
}


def _kind(name: str) -> str:
    if SEP in name:
        return name
    for k in ("dH_gb", "log10_dD0_ref", "T_act", "psi", "diameter_um"):
        if name.startswith(k + "_"):
            return k
    return name


def degeneracies(result: LoopResult) -> list:
    """Pairs of parameters the data cannot separate, |r| > CORRELATED in the final fit or between a
    rejected candidate's parameter and another, with the reading and the measurement that separates
    them."""
    out, seen = [], set()
    rejected = {row.model for t in result.rounds for row in t.itertuples() if row.judged == "judged" and not row.accepted}
    fits = [(result.final, None)] + [(f, f.model.effects[-1]) for label, f in result.candidate_fits.items()
                                     if label in rejected]
    for f, effect in fits:
        for (a, b), r in (f.correl or {}).items():
            if r is None or not np.isfinite(r) or abs(r) < CORRELATED:
                continue
            if effect is not None and not (a.startswith(effect + SEP) or b.startswith(effect + SEP)):
                continue                  # a rejected candidate: only its own parameter's trade-offs
            key = frozenset({_kind(a), _kind(b)})
            if key in seen:
                continue
            seen.add(key)
            out.append({"a": a, "b": b, "r": float(r), "model": f.model.label,
                        "reading": f"{_KIND.get(_kind(a), a)} and {_KIND.get(_kind(b), b)} trade off",
                        "measure": _SEPARATE.get(key, "data where the two act differently (another rate, pressure or a hold)")})
    return out


def evidence(result: LoopResult, priors: dict) -> list:
    """Sentences: each fitted declared value more than EVIDENCE_SIGMA from its declaration, with
    the effects that would explain it (A76)."""
    out = []
    for k, (v, s) in priors.items():
        if k not in result.final.result.var_names:
            continue
        x = result.final.values[k]
        z = (x - v) / s
        if abs(z) <= EVIDENCE_SIGMA:
            continue
        why = {"green_density": "the density measure (theoretical_density: a theoretical density off by a factor), an "
                                "expansion in the record (dilatometer_expansion), or the declared green density itself"}.get(
            k, "the declared value, or an effect outside the model")
        out.append(f"the fitted {k} {x:.4g} is {abs(z):.1f} sigma {'above' if z > 0 else 'below'} the declared {v:.4g} "
                   f"(sigma {s:.2g}): explained by {why}"
                   + (f"; the chosen {', '.join(result.chosen)} did not remove it" if result.chosen else ""))
    return out


def table_suspects(result: LoopResult) -> list:
    """Sentences naming a table input as the first suspect where the residual points at it:
    the model flat while the data rise (T_act), the model saturating below the data (Psi or the
    closure density), the model densifying within a kelvin of T_act (T_act above the powder's
    onset)."""
    from .. import materials
    ds = result.dataset
    table = materials.load(ds.material)
    i, j = int(ds.pair[0]), int(ds.pair[1])
    vals = result.final.values
    Tact = vals.get(f"T_act_{ds.pair}", table.pair("Tact", i, j)) - 273.15
    psi = vals.get(f"psi_{ds.pair}", table.pair("psi", i, j))
    s = result.sigma
    out = []
    pts = result.points[result.points.role == "fitted"]
    early = pts[pts.temperature_C < Tact]
    if len(early):
        rise = (early.measured - early.groupby("curve").measured.transform("first")).max()
        if rise > 3 * s and f"T_act_{ds.pair}" not in result.final.result.var_names:
            out.append(f"T_act ({Tact:.0f} degC, the table's) is the first suspect: the data rise by {rise:.3f} below it "
                       f"while the model cannot; calibrate it (--params ...,T_act)")
    for label, g in pts.groupby("curve", sort=False):
        gap = g.measured.max() - g.after.max()
        tail = g.after.to_numpy()[-max(3, len(g) // 5):]
        if gap > 3 * s and np.ptp(tail) < s:
            out.append(f"psi ({psi:g} deg) or the closure density is the first suspect on {label}: the model saturates "
                       f"at {g.after.max():.3f}, {gap:.3f} below the data; calibrate them (--params ...,psi,closure_density)")
            break
    for c in ds.curves:
        if c.label not in result.fit_labels:
            continue
        T = c.schedule.temperature_points
        if not (T[1].min() < Tact < T[1].max()):
            continue
        t_act = float(np.interp(Tact, T[1], T[0])) if np.all(np.diff(T[1]) > 0) else None
        if t_act is None:
            continue
        rate = max(c.rate_K_per_min or 1.0, 1e-3) / 60.0          # K/s
        m = predict(c, result.dataset.system(), vals, result.final.effects(), times_s=[t_act, t_act + 1.0 / rate])
        jump = float(np.ptp(m.relative_density))
        if jump > 5 * s:
            out.append(f"T_act ({Tact:.0f} degC) is above where this powder starts to sinter: the model densifies by "
                       f"{jump:.3f} within 1 K of it ({c.label}); a lower T_act lets the densification start earlier")
            break
    return out
