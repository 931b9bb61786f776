"""Calibration of a forward model on measured curves (lmfit: bounded least squares, covariance,
AIC/BIC; optionally its emcee sampler for a posterior).

What is fitted (:class:`Model`): parameters of the forward model by the contract's names — by
default the pair's ``dH_gb_IJ`` and ``log10_dD0_ref_IJ`` (log10 of delta*D0gb*exp(-dH/(R T_ref)):
only the product delta*D0gb is identifiable, parameterised at T_ref inside the data so that the
two are nearly uncorrelated) and ``green_density`` as a nuisance parameter; on request
``T_act_IJ``, ``psi_IJ``, ``diameter_um_I``, ``closure_density`` — plus the parameters of the
effects switched on (``EFFECT__PARAM``, bounds from ``data/effects.toml``). The residual of a
point is (model - measured) / sigma, sigma the dataset's (:attr:`.dataset.Dataset.sigma`); a
declared value with an uncertainty (the green density always) adds (value - declared) / its sigma
(A76). Every fit says whether it worked (:attr:`Fit.problems`, :func:`assess`); :func:`calibrate_best`
multi-starts. Uncertainties: lmfit's covariance (scaled by the reduced chi-square) widened by
sqrt(n / n_eff) for correlated points (A59).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import lmfit
import numpy as np
import pandas as pd
from scipy.constants import R

from .. import materials
from .candidates import effect_table
from .dataset import DEFAULT_NOISE
from .measurement import apply_measurement
from .params import PAIR_PARAMS, TABLE_KEY

__all__ = ["Model", "Fit", "calibrate", "calibrate_best", "assess", "predict", "predict_program", "effects_of",
           "default_params", "start_values", "parameter_bounds", "DEFAULT_NOISE", "reference_temperature_K", "SEP"]

DEFAULT_FIT = ("dH_gb", "log10_dD0_ref", "green_density")
SEP = "__"                     # effect parameter names: EFFECT__PARAM
BOUND_TOLERANCE = 1e-3         # a value within this fraction of its range from a bound is "at the bound"
GRADIENT_CHI2 = 1.0            # a fit whose chi-square still falls by more than this within 1 sigma is not at a minimum


@dataclass(frozen=True)
class Model:
    params: tuple              # forward-model parameter names fitted, e.g. ("dH_gb_11", ...)
    effects: tuple = ()        # effect names switched on (their parameters fitted)

    @property
    def label(self) -> str:
        return " + ".join(self.effects) if self.effects else "no effect (baseline)"


@dataclass
class Fit:
    model: Model
    curves: tuple              # labels of the curves fitted
    values: dict               # every parameter (fixed ones too), effect parameters as EFFECT__PARAM
    stderr: dict               # fitted parameters -> 1-sigma (None where the covariance failed)
    correl: dict               # (a, b) -> correlation of fitted parameters
    n_points: int
    n_varys: int
    rss: float                 # sum of squared residuals of the points [relative density^2]
    nfev: int
    result: object = field(repr=False, default=None)
    n_eff: float | None = None            # independent points of the residual (A59), set by the loop
    stderr_widened: dict | None = None    # stderr * sqrt(n / n_eff), set by the loop
    posterior: dict | None = None         # name -> (median, half 16-84 % range), emcee
    samples: pd.DataFrame | None = None  # emcee's flat chain (burn-in dropped), one column per fitted parameter
    prior_chi2: float = 0.0               # the declared values' terms (A76)
    problems: list = field(default_factory=list)       # why the fit did not work (empty: it did)
    unidentified: dict = field(default_factory=dict)   # parameter -> why the data do not fix it
    at_bound: dict = field(default_factory=dict)       # parameter -> "lower" | "upper"
    starts: int = 1
    reached: int = 1                      # starts that ended at the best fit (within 1 in chi-square)
    descent: tuple | None = None          # (chi-square gain in reduced units, along which) of the probe step

    @property
    def converged(self) -> bool:
        return not self.problems

    def effects(self) -> dict:
        """name -> parameters, the effects dict of the forward models."""
        return effects_of(self.values, self.model.effects)

    def forward_params(self) -> dict:
        return {k: v for k, v in self.values.items() if SEP not in k}


def default_params(dataset, names=None) -> tuple:
    """Full parameter names, e.g. "dH_gb" -> "dH_gb_11" (the dataset's pair), "diameter_um" ->
    "diameter_um_I" for every type; full names, ``green_density``, ``closure_density`` and effect
    parameters (``EFFECT__PARAM``) stay as they are. ValueError names one that cannot be calibrated."""
    pair = dataset.pair
    out = []
    for n in names or DEFAULT_FIT:
        if n in PAIR_PARAMS:
            out.append(f"{n}_{pair}")
        elif n == "diameter_um":
            out += [f"diameter_um_{t}" for t in dataset.types]
        else:
            out.append(n)
    table = effect_table()
    allowed = [f"{p}_{pair}" for p in PAIR_PARAMS] + [f"diameter_um_{t}" for t in dataset.types] + \
        ["green_density", "closure_density"]
    for n in out:
        if SEP in n:
            e, _, p = n.partition(SEP)
            if e not in table or p not in table[e].parameters:
                raise ValueError(f"cannot calibrate {n!r}: no effect parameter of that name (effects.toml)")
        elif n not in allowed:
            raise ValueError(f"cannot calibrate {n!r}: the parameters are {', '.join(allowed)} and EFFECT__PARAM")
    if len(set(out)) != len(out):
        raise ValueError(f"--params names a parameter twice: {', '.join(out)}")
    return tuple(out)


def reference_temperature_K(curves) -> float:
    """T_ref inside the data: the median temperature of the points that densify (the middle 90 %
    of the density change of each curve), rounded to 10 K."""
    T = []
    for c in curves:
        rho = c.data.relative_density.to_numpy()
        lo, hi = rho.min() + 0.05 * np.ptp(rho), rho.max() - 0.05 * np.ptp(rho)
        T.extend(c.data.temperature_C.to_numpy()[(rho >= lo) & (rho <= hi)])
    if not T:                        # no density change: the middle of the curves' temperatures
        T = np.concatenate([c.data.temperature_C.to_numpy() for c in curves])
    return round((float(np.median(T)) + 273.15) / 10.0) * 10.0


def start_values(dataset, T_ref_K: float, names=()) -> dict:
    """The material table's values of the calibrated pair in the contract's parameters, and the
    dataset's (or the model's) value of each further parameter in ``names``."""
    table = materials.load(dataset.material)
    i, j = int(dataset.pair[0]), int(dataset.pair[1])
    dH, D0, delta = (table.pair(k, i, j) for k in ("dH", "D0", "delta"))
    out = {f"dH_gb_{dataset.pair}": dH,
           f"log10_dD0_ref_{dataset.pair}": float(np.log10(delta * D0 * np.exp(-dH / (R * T_ref_K)))),
           "green_density": dataset.green_density, "T_ref_K": T_ref_K}
    for n in names:
        if n in out or SEP in n:
            continue
        if n.startswith("diameter_um_"):
            out[n] = float(dataset.diameters_um[dataset.types.index(int(n[-1]))])
        elif n == "closure_density":
            from .reduced import default_closure_density
            out[n] = default_closure_density()
        else:
            out[n] = float(table.pair(TABLE_KEY[n[:-3]], i, j))
    return out


def parameter_bounds(name: str, start: float) -> tuple:
    """The search range of a forward parameter about its start (the table's or the dataset's
    value) or of an effect parameter (effects.toml)."""
    if SEP in name:
        e, p = name.split(SEP)
        spec = effect_table()[e].parameters[p]
        return float(spec["lower"]), float(spec["upper"])
    if name.startswith("dH_gb_"):
        return 0.3 * start, 3.0 * start          # a factor 3 either way of the literature value
    if name.startswith("log10_dD0_ref_"):
        return start - 8.0, start + 8.0          # eight decades either way
    if name.startswith("T_act_"):
        return max(300.0, start - 500.0), start + 300.0
    if name.startswith("psi_"):
        return 60.0, 180.0                       # below 60 deg a neck stops at a quarter of the radius
    if name.startswith("diameter_um_"):
        return start / 5.0, start * 5.0
    if name == "closure_density":
        return 0.80, 0.99
    if name == "green_density":
        return max(0.3, start - 0.1), min(0.949, start + 0.1)
    raise ValueError(f"no bounds for {name}")


def _fixed_value(dataset, effect: str, p: str, spec: dict) -> float:
    """An effect parameter the loop does not fit (candidates.FIXED_IN_LOOP): its table default,
    the initial grain size the dataset's mean particle size (A62)."""
    if effect == "grain_growth" and p == "G0_um":
        return float(np.clip(dataset.diameters_um[0], spec["lower"], spec["upper"]))
    return float(spec["default"])


def predict(curve, system, values: dict, effects: dict, times_s=None) -> pd.DataFrame:
    """The measured curve as the model (forward model, then measurement effects) predicts it at
    the curve's times (or ``times_s``)."""
    t = curve.data.time_s.to_numpy() if times_s is None else times_s
    return predict_program(curve.schedule, system, values, effects, t, getattr(curve, "green_density", None))


def predict_program(schedule, system, values: dict, effects: dict, times_s, green_density: float | None = None) -> pd.DataFrame:
    """A curve of ``schedule`` as the model (forward model, then measurement effects) predicts it
    at ``times_s``; ``green_density``: the curve's own (default the system's, i.e. the dataset's)."""
    from .reduced import simulate_reduced
    forward = {k: v for k, v in effects.items() if k not in _measurement_names()}
    params = {k: v for k, v in values.items() if SEP not in k}
    # a curve's own green density moves with the fitted one (a shift common to every curve)
    g_ref = system.green_density
    g = g_ref if green_density is None else green_density
    params["green_density"] = g + params.get("green_density", g_ref) - g_ref
    model = simulate_reduced(schedule, system, params, effects=forward or None, times_s=np.asarray(times_s, float))
    return apply_measurement(model, effects, float(schedule.temperature_C(0.0)))


def _measurement_names() -> set:
    return {n for n, e in effect_table().items() if e.is_measurement}


def effects_of(values: dict, names) -> dict:
    """name -> parameters of the effects ``names``, from values with EFFECT__PARAM keys."""
    out = {e: {} for e in names}
    for k, v in values.items():
        if SEP in k:
            e, p = k.split(SEP)
            if e in out:
                out[e][p] = float(v)
    return out


def assess(fit: Fit, max_nfev: int) -> None:
    """Fill ``fit.problems`` (not converged: the optimiser's status, the evaluation cap, a
    parameter at a bound, a gradient that is not near zero), ``fit.at_bound`` and
    ``fit.unidentified`` (a singular covariance, an uncertainty not finite or wider than the
    parameter's range) (A76)."""
    res = fit.result
    fit.problems, fit.unidentified, fit.at_bound = [], {}, {}
    if res is None:
        return
    if res.nfev >= max_nfev or getattr(res, "aborted", False):
        fit.problems.append(f"not converged: stopped at the cap of {max_nfev} model evaluations (--max-nfev)")
    elif not getattr(res, "success", True) or getattr(res, "status", 1) == 0:
        fit.problems.append(f"not converged: {getattr(res, 'message', '') or 'the optimiser stopped'}")
    names = list(res.var_names)
    for k in names:
        par = res.params[k]
        span = par.max - par.min
        if np.isfinite(span) and span > 0:
            if par.value <= par.min + BOUND_TOLERANCE * span:
                fit.at_bound[k] = "lower"
            elif par.value >= par.max - BOUND_TOLERANCE * span:
                fit.at_bound[k] = "upper"
    for k, side in fit.at_bound.items():
        fit.problems.append(f"{k} at its {side} bound ({res.params[k].value:.4g})")
    if fit.descent is not None and fit.descent[0] > GRADIENT_CHI2:
        gain, lead = fit.descent
        fit.problems.append(f"not at a minimum: a step along {lead} lowers the chi-square by {gain:.2g} (reduced units)")
    if getattr(res, "aborted", False) or getattr(res, "covar", None) is None and res.nfev >= max_nfev:
        return                       # stopped at the cap: no covariance to judge, the fit did not converge
    for k in names:
        se = fit.stderr.get(k)
        par = res.params[k]
        if se is None or not np.isfinite(se):
            fit.unidentified[k] = "the covariance is singular: the data do not fix it"
        elif np.isfinite(par.max - par.min) and se > (par.max - par.min):
            fit.unidentified[k] = f"its uncertainty ±{se:.3g} is wider than its range ({par.min:.4g} .. {par.max:.4g})"


def _probe_descent(residual, res) -> tuple | None:
    """Is the fit at a minimum? One damped Gauss-Newton step from the end point (Levenberg-Marquardt
    with lambda = 1, within the bounds), tried at full, half and a quarter length on the model
    itself (the finite-difference Jacobian of a stepping integrator can mislead the optimiser's
    own test): (the chi-square it gains in units of the reduced chi-square, the parameters it
    moves most), or None when it cannot be formed."""
    names = list(res.var_names)
    jac, grad = getattr(res, "jac", None), getattr(res, "grad", None)
    if jac is None or grad is None or np.ndim(jac) != 2 or jac.shape[1] != len(names):
        return None
    J, g = np.asarray(jac), np.asarray(grad)
    H = J.T @ J
    try:
        d = -np.linalg.solve(H + np.diag(np.diag(H)) + 1e-300, g)
    except np.linalg.LinAlgError:
        return None
    x0 = np.array([res.params[k].value for k in names])
    lo = np.array([res.params[k].min for k in names])
    hi = np.array([res.params[k].max for k in names])
    chi0 = float(np.sum(np.asarray(res.residual) ** 2))
    best = 0.0
    for a in (1.0, 0.5, 0.25):
        x = np.clip(x0 + a * d, lo, hi)
        p = res.params.copy()
        for k, v in zip(names, x):
            p[k].value = float(v)
        best = max(best, chi0 - float(np.sum(residual(p) ** 2)))
    lead = [names[i] for i in np.argsort(-np.abs(d) / np.maximum(hi - lo, 1e-300))[:2]]
    return best / max(1.0, float(getattr(res, "redchi", 1.0))), ", ".join(lead)


def calibrate(dataset, curves, model: Model, start: dict, system=None, noise: float | None = None,
              max_nfev: int = 400, posterior: dict | None = None, defects: dict | None = None,
              bounds_from: dict | None = None, masks: dict | None = None, priors: dict | None = None) -> Fit:
    """Least-squares fit of ``model`` on ``curves`` (dataset curves) from ``start`` (values of
    every forward parameter, incl. T_ref_K; effect parameters missing there start at their table
    default). ``posterior`` (e.g. ``{"steps": 300, "nwalkers": 16, "burn": 100}``): also sample
    with emcee and report the posterior median and half the 16-84 % range as the uncertainty.
    ``defects``: curve label -> values added to the model's curve at the curve's points (the
    output space mapping of the DEM stage, :mod:`.refit`); ``bounds_from``: the values the
    forward parameters' bounds are taken from (default ``start``); ``masks``: curve label -> the
    points to fit (default all); ``priors``: parameter -> (declared value, 1-sigma), a term of the
    residual where the parameter is fitted (A76). The Fit is assessed (:func:`assess`)."""
    system = system or dataset.system()
    defects = defects or {}
    masks = masks or {}
    bounds_from = bounds_from or start
    sigma = noise or dataset.sigma
    table = effect_table()
    pars = lmfit.Parameters()
    for k, v in start.items():
        if SEP in k and k.split(SEP)[0] not in model.effects:
            continue
        vary = k in model.params or (SEP in k and k.split(SEP)[1] in table[k.split(SEP)[0]].fitted)
        lo, hi = parameter_bounds(k, bounds_from.get(k, v)) if vary else (-np.inf, np.inf)
        pars.add(k, value=float(np.clip(v, lo, hi)) if vary else float(v), vary=vary,
                 min=lo if vary else -np.inf, max=hi if vary else np.inf)
    for e in model.effects:
        for p, spec in table[e].parameters.items():
            k = f"{e}{SEP}{p}"
            if k in pars:
                continue
            if p in table[e].fitted or k in model.params:
                pars.add(k, value=float(spec["default"]), min=float(spec["lower"]), max=float(spec["upper"]))
            else:
                pars.add(k, value=float(_fixed_value(dataset, e, p, spec)), vary=False)
    for k in model.params:
        if k not in pars and (SEP not in k or k.split(SEP)[0] in model.effects):
            raise ValueError(f"no start value for {k}")
    data = []
    for c in curves:
        m = np.asarray(masks.get(c.label, np.ones(len(c.data), bool)), bool)
        rho = c.data.relative_density.to_numpy() - np.asarray(defects.get(c.label, 0.0), dtype=float)
        data.append((c, m, rho[m]))
    n_data = sum(len(rho) for _, _, rho in data)
    n_free = sum(1 for p in pars.values() if p.vary)
    if n_free >= n_data:
        raise ValueError(f"{n_free} free parameters on {n_data} points: nothing is left to test the fit; fit fewer "
                         "parameters (--params) or more points")
    prior_terms = [(k, float(v), float(s)) for k, (v, s) in (priors or {}).items() if k in pars and pars[k].vary]

    def residual(p):
        values = p.valuesdict()
        effects = effects_of(values, model.effects)
        prior = [(values[k] - v) / s for k, v, s in prior_terms]
        try:
            out = [(predict(c, system, values, effects).relative_density.to_numpy()[m] - rho) / sigma for c, m, rho in data]
        except ValueError as exc:          # parameters the forward model refuses count as far off
            if not str(exc).startswith("reduced model:"):
                raise
            return np.full(n_data + len(prior), 1e3)
        r = np.concatenate(out + [np.asarray(prior, float)])
        return np.where(np.isfinite(r), r, 1e3)   # a failed model point counts as very far off

    mini = lmfit.Minimizer(residual, pars, scale_covar=True)
    # finite-difference steps of 1e-3 (relative): the forward models integrate in steps, so a
    # smaller step would differentiate their discretisation, not the physics
    with warnings.catch_warnings():      # a singular covariance gives stderr None, reported as such
        warnings.simplefilter("ignore", RuntimeWarning)
        res = mini.minimize(method="least_squares", max_nfev=max_nfev, x_scale="jac", diff_step=1e-3)
    descent = _probe_descent(residual, res)
    values = dict(res.params.valuesdict())
    stderr = {k: (None if res.params[k].stderr is None or not np.isfinite(res.params[k].stderr)
                  else float(res.params[k].stderr)) for k in res.var_names}
    correl = {(a, b): res.params[a].correl.get(b) for a in res.var_names for b in res.var_names
              if a < b and res.params[a].correl}
    r = np.asarray(res.residual)
    fit = Fit(model, tuple(c.label for c in curves), values, stderr, correl, n_data, res.nvarys,
              float(np.sum((r[:n_data] * sigma) ** 2)), res.nfev, res, prior_chi2=float(np.sum(r[n_data:] ** 2)),
              descent=descent)
    assess(fit, max_nfev)
    if posterior:
        mc = mini.minimize(method="emcee", params=res.params, is_weighted=True, progress=False,
                           **{"steps": 300, "nwalkers": max(16, 2 * res.nvarys + 2), "burn": 100, "seed": 1,
                              **posterior})
        fit.samples = mc.flatchain[list(mc.var_names)].reset_index(drop=True)
        fit.posterior = {k: (float(np.median(mc.flatchain[k])),
                             float(0.5 * np.diff(np.percentile(mc.flatchain[k], [16, 84]))[0]))
                         for k in mc.var_names}
    return fit


def calibrate_best(dataset, curves, model: Model, starts: list, max_nfev: int = 400, **kw) -> Fit:
    """The best of :func:`calibrate` from several starts: the first with the full budget, the
    others with a short one (8 evaluations per free parameter and one more); where one of those
    ends lower in chi-square, it goes on with the full budget. ``fit.starts`` and ``fit.reached``
    say how many starts there were and how many ended within 1 in chi-square of the best."""
    sigma = kw.get("noise") or dataset.sigma

    def chi2(f):
        return f.rss / sigma ** 2 + f.prior_chi2

    best = calibrate(dataset, curves, model, starts[0], max_nfev=max_nfev, **kw)
    others = [calibrate(dataset, curves, model, s, max_nfev=min(max_nfev, 8 * (best.n_varys + 1)), **kw)
              for s in starts[1:]]
    if others:
        lead = min(others, key=chi2)
        if chi2(lead) < chi2(best) - GRADIENT_CHI2 or (best.problems and not lead.problems):
            lead = calibrate(dataset, curves, model, lead.values, max_nfev=max_nfev, **kw)
            if (bool(lead.problems), chi2(lead)) < (bool(best.problems), chi2(best)):
                best = lead
    for _ in range(2):               # a fit that stopped short of its minimum goes on from there
        if not any(x.startswith("not at a minimum") for x in best.problems):
            break
        more = calibrate(dataset, curves, model, best.values, max_nfev=max_nfev, **kw)
        if chi2(more) <= chi2(best):
            best = more
    best.starts = len(starts)
    best.reached = sum(1 for f in [best] + others if chi2(f) <= chi2(best) + GRADIENT_CHI2)
    best.reached = min(best.reached, best.starts)
    return best
