"""The DEM stage's refit: output space mapping (defect correction) of the calibrated parameters (A71).

A shift of log10 δD0 (the input space mapping of :mod:`.confirm`) cannot carry over a difference
in the curve's shape. The refit works on the DEM curve itself (Echeverría & Hemker, Comput. Methods
Appl. Math. 5 (2005) 107): at p_k the defect d_k = D(p_k) − R(p_k) of the DEM curves against the
reduced model corrects the reduced model, and R(p) + d_k is calibrated on the data (the fit's
parameters except the green density, which the DEM specimen fixes), which gives p_k+1. A fixed point
is a DEM fit to the data up to the two models' different sensitivities. One DEM run per fitted
curve and step.
"""
from __future__ import annotations

import numpy as np

from .calibrate import Model, calibrate, predict

__all__ = ["defects_of", "refit_step", "refit_model"]


def refit_model(fit) -> Model:
    """The fit's model without the green density (the DEM specimen's packing sets the DEM curve's start)."""
    return Model(tuple(p for p in fit.model.params if p != "green_density"), fit.model.effects)


def defects_of(dataset, curves, dem_curves, values: dict, effects: dict, system=None) -> dict:
    """curve label -> D(p) − R(p) at the curve's points (``dem_curves``: DataFrames with
    ``relative_density`` at the data's times, in the order of ``curves``)."""
    system = system or dataset.system()
    out = {}
    for c, d in zip(curves, dem_curves):
        dem = d.relative_density.to_numpy()
        red = predict(c, system, values, effects).relative_density.to_numpy()
        if dem.shape != red.shape:
            raise ValueError(f"curve {c.label!r}: the DEM curve has {dem.size} points, the data {red.size}")
        out[c.label] = dem - red
    return out


def refit_step(dataset, curves, fit, dem_curves, values: dict, bounds_from: dict, noise: float | None = None,
               max_nfev: int = 100, system=None):
    """One defect-correction step from ``values`` (p_k) with the DEM curves at p_k: the Fit of the
    corrected reduced model on the data (its ``values`` are p_k+1) and the DEM curves' RMSE against
    the data at p_k."""
    system = system or dataset.system()
    effects = fit.effects()
    d = defects_of(dataset, curves, dem_curves, values, effects, system)
    res = np.concatenate([dem.relative_density.to_numpy() - c.data.relative_density.to_numpy()
                          for c, dem in zip(curves, dem_curves)])
    new = calibrate(dataset, curves, refit_model(fit), values, system=system, noise=noise, max_nfev=max_nfev,
                    defects=d, bounds_from=bounds_from)
    return new, float(np.sqrt(np.mean(res ** 2)))
