"""The DEM stage's refit: output space mapping (defect correction) of the calibrated parameters.

The input space mapping of :mod:`.confirm` shifts one parameter (log10 δD0) so that the reduced
model densifies like the DEM specimen; a shift cannot carry over a difference in the curve's
*shape*, e.g. the reduced model's missing final-stage slowdown under pressure (A53), which drives
the reduced fit of a pressed curve to a bound of ΔH_gb (README, the paper's case). The refit
works on the DEM curve itself (Echeverría & Hemker, Comput. Methods Appl. Math. 5 (2005) 107:
defect correction with a surrogate). At the values p_k, with the DEM curves D(p_k) and the reduced
model's R(p_k) on the fitted curves, the defect d_k = D(p_k) − R(p_k) is a curve per fitted curve;
the reduced model corrected by it, R(p) + d_k, is calibrated on the data (the fit's parameters
except the green density, which the DEM specimen fixes; the search's bounds about the material
table's values), which gives
p_k+1. The corrected model equals the DEM at p_k and moves with the reduced model's sensitivities
around it, so a fixed point p = p_k+1 = p_k is a DEM fit to the data up to the difference of the
two models' sensitivities (first-order optimality with the reduced model's Jacobian). Each step
costs one DEM run per fitted curve (A71).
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
