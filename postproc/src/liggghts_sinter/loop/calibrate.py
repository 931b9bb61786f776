"""Calibration of a forward model on measured curves (lmfit: bounded least squares, covariance,
AIC/BIC; optionally its emcee sampler for a posterior).

What is fitted (:class:`Model`): parameters of the forward model by the contract's names — by
default the pair's ``dH_gb_IJ`` and ``log10_dD0_ref_IJ`` (log10 of delta*D0gb*exp(-dH/(R T_ref)):
only the product delta*D0gb is identifiable, parameterised at T_ref inside the data so that the
two are nearly uncorrelated) and ``green_density`` as a nuisance parameter — plus the parameters
of the effects switched on (``EFFECT__PARAM``, bounds from ``data/effects.toml``). The residual of
a point is (model - measured) / sigma, sigma the dataset's noise (or DEFAULT_NOISE). Parameter
uncertainties are lmfit's covariance (scaled by the reduced chi-square) widened by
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
from .measurement import apply_measurement

__all__ = ["Model", "Fit", "calibrate", "predict", "effects_of", "default_params", "start_values", "DEFAULT_NOISE",
           "reference_temperature_K"]

DEFAULT_NOISE = 0.005          # 1-sigma of a point when the dataset declares none (digitised, A59)
DEFAULT_FIT = ("dH_gb", "log10_dD0_ref", "green_density")
SEP = "__"                     # effect parameter names: EFFECT__PARAM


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
    rss: float                 # sum of squared residuals [relative density^2]
    nfev: int
    result: object = field(repr=False, default=None)
    n_eff: float | None = None            # independent points of the residual (A59), set by the loop
    stderr_widened: dict | None = None    # stderr * sqrt(n / n_eff), set by the loop
    posterior: dict | None = None         # name -> (median, half 16-84 % range), emcee

    def effects(self) -> dict:
        """name -> parameters, the effects dict of the forward models."""
        return effects_of(self.values, self.model.effects)

    def forward_params(self) -> dict:
        return {k: v for k, v in self.values.items() if SEP not in k}


def default_params(pair: str, names=None) -> tuple:
    """Full parameter names for the pair, e.g. "dH_gb" -> "dH_gb_11"; ``green_density`` and full
    names stay as they are."""
    out = []
    for n in names or DEFAULT_FIT:
        out.append(n if n == "green_density" or n[-2:].isdigit() else f"{n}_{pair}")
    allowed = (f"dH_gb_{pair}", f"log10_dD0_ref_{pair}", "green_density")
    for n in out:
        if not (n.startswith("dH_gb_") or n.startswith("log10_dD0_ref_") or n == "green_density"):
            raise ValueError(f"cannot calibrate {n!r}: the parameters are {', '.join(allowed)} (pair {pair})")
    return tuple(out)


def reference_temperature_K(curves) -> float:
    """T_ref inside the data: the median temperature of the points that densify (the middle 90 %
    of the density change of each curve), rounded to 10 K."""
    T = []
    for c in curves:
        rho = c.data.relative_density.to_numpy()
        lo, hi = rho.min() + 0.05 * np.ptp(rho), rho.max() - 0.05 * np.ptp(rho)
        T.extend(c.data.temperature_C.to_numpy()[(rho >= lo) & (rho <= hi)])
    return round((float(np.median(T)) + 273.15) / 10.0) * 10.0


def start_values(dataset, T_ref_K: float) -> dict:
    """The material table's values of the calibrated pair in the contract's parameters."""
    table = materials.load(dataset.material)
    i, j = int(dataset.pair[0]), int(dataset.pair[1])
    dH, D0, delta = (table.pair(k, i, j) for k in ("dH", "D0", "delta"))
    return {f"dH_gb_{dataset.pair}": dH,
            f"log10_dD0_ref_{dataset.pair}": float(np.log10(delta * D0 * np.exp(-dH / (R * T_ref_K)))),
            "green_density": dataset.green_density, "T_ref_K": T_ref_K}


def _bounds(name: str, start: float, table: dict) -> tuple:
    if SEP in name:
        e, p = name.split(SEP)
        spec = table[e].parameters[p]
        return float(spec["lower"]), float(spec["upper"])
    if name.startswith("dH_gb_"):
        return 0.3 * start, 3.0 * start          # a factor 3 either way of the literature value
    if name.startswith("log10_dD0_ref_"):
        return start - 8.0, start + 8.0          # eight decades either way
    if name == "green_density":
        return max(0.05, start - 0.1), min(0.95, start + 0.1)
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
    from .reduced import simulate_reduced
    forward = {k: v for k, v in effects.items() if k not in _measurement_names()}
    params = {k: v for k, v in values.items() if SEP not in k}
    t = curve.data.time_s.to_numpy() if times_s is None else np.asarray(times_s, float)
    model = simulate_reduced(curve.schedule, system, params, effects=forward or None, times_s=t)
    return apply_measurement(model, effects, float(curve.schedule.temperature_C(0.0)))


def _measurement_names() -> set:
    return {n for n, e in effect_table().items() if e.is_measurement}


def effects_of(values: dict, names) -> dict:
    """name -> parameters of the effects ``names``, from values with EFFECT__PARAM keys."""
    out = {e: {} for e in names}
    for k, v in values.items():
        if SEP in k:
            e, p = k.split(SEP)
            out[e][p] = float(v)
    return out


def calibrate(dataset, curves, model: Model, start: dict, system=None, noise: float | None = None,
              max_nfev: int = 200, posterior: dict | None = None, defects: dict | None = None,
              bounds_from: dict | None = None) -> Fit:
    """Least-squares fit of ``model`` on ``curves`` (dataset curves) from ``start`` (values of
    every forward parameter, incl. T_ref_K; effect parameters missing there start at their table
    default). ``posterior`` (e.g. ``{"steps": 300, "nwalkers": 16, "burn": 100}``): also sample
    with emcee and report the posterior median and half the 16-84 % range as the uncertainty.
    ``defects``: curve label -> values added to the model's curve at the curve's points (the
    output space mapping of the DEM stage, :mod:`.refit`); ``bounds_from``: the values the
    forward parameters' bounds are taken from (default ``start``)."""
    system = system or dataset.system()
    defects = defects or {}
    bounds_from = bounds_from or start
    sigma = noise or dataset.noise or DEFAULT_NOISE
    table = effect_table()
    pars = lmfit.Parameters()
    for k, v in start.items():
        if SEP in k and k.split(SEP)[0] not in model.effects:
            continue
        vary = k in model.params or (SEP in k and k.split(SEP)[1] in table[k.split(SEP)[0]].fitted)
        lo, hi = _bounds(k, bounds_from.get(k, v), table) if vary else (-np.inf, np.inf)
        pars.add(k, value=float(np.clip(v, lo, hi)) if vary else float(v), vary=vary,
                 min=lo if vary else -np.inf, max=hi if vary else np.inf)
    for e in model.effects:
        for p, spec in table[e].parameters.items():
            k = f"{e}{SEP}{p}"
            if k in pars:
                continue
            if p in table[e].fitted:
                pars.add(k, value=float(spec["default"]), min=float(spec["lower"]), max=float(spec["upper"]))
            else:
                pars.add(k, value=float(_fixed_value(dataset, e, p, spec)), vary=False)
    for k in model.params:
        if k not in pars:
            raise ValueError(f"no start value for {k}")
    data = [(c, c.data.relative_density.to_numpy() - np.asarray(defects.get(c.label, 0.0), dtype=float)) for c in curves]
    n_data = sum(len(rho) for _, rho in data)

    def residual(p):
        values = p.valuesdict()
        effects = effects_of(values, model.effects)
        try:
            out = [(predict(c, system, values, effects).relative_density.to_numpy() - rho) / sigma for c, rho in data]
        except ValueError as exc:          # parameters the forward model refuses count as far off
            if not str(exc).startswith("reduced model:"):
                raise
            return np.full(n_data, 1e3)
        r = np.concatenate(out)
        return np.where(np.isfinite(r), r, 1e3)   # a failed model point counts as very far off

    mini = lmfit.Minimizer(residual, pars, scale_covar=True)
    # finite-difference steps of 1e-3 (relative): the forward models integrate in steps, so a
    # smaller step would differentiate their discretisation, not the physics
    with warnings.catch_warnings():      # a singular covariance gives stderr None, reported as such
        warnings.simplefilter("ignore", RuntimeWarning)
        res = mini.minimize(method="least_squares", max_nfev=max_nfev, x_scale="jac", diff_step=1e-3)
    values = dict(res.params.valuesdict())
    n = len(res.residual)
    stderr = {k: (None if res.params[k].stderr is None or not np.isfinite(res.params[k].stderr)
                  else float(res.params[k].stderr)) for k in res.var_names}
    correl = {(a, b): res.params[a].correl.get(b) for a in res.var_names for b in res.var_names
              if a < b and res.params[a].correl}
    fit = Fit(model, tuple(c.label for c in curves), values, stderr, correl, n, res.nvarys,
              float(np.sum((res.residual * sigma) ** 2)), res.nfev, res)
    if posterior:
        mc = mini.minimize(method="emcee", params=res.params, is_weighted=True, progress=False,
                           **{"steps": 300, "nwalkers": max(16, 2 * res.nvarys + 2), "burn": 100, "seed": 1,
                              **posterior})
        fit.posterior = {k: (float(np.median(mc.flatchain[k])),
                             float(0.5 * np.diff(np.percentile(mc.flatchain[k], [16, 84]))[0]))
                         for k in mc.var_names}
    return fit
