"""Measurement effects: what the instrument or the data reduction does to a true densification
curve, applied to a forward model's curve (``time_s, temperature_C, relative_density``) after the
model. Their names, physics, sources, parameters and bounds are the ``where = "measurement"``
entries of ``data/effects.toml`` (the one source); each has one function here.

* ``dilatometer_expansion`` (``alpha_per_K``): a push-rod dilatometer records the specimen's
  length change including its thermal expansion; density from the length under isotropic
  shrinkage is rho = rho_0 (L_0 / L)^3, so an expansion alpha left in (not subtracted, or
  subtracted with the wrong coefficient) reads rho_meas = rho / (1 + alpha (T - T_0))^3, T_0 the
  schedule's start where rho_0 was measured (A60).
* ``theoretical_density`` (``factor``): relative density = bulk density / theoretical density;
  a theoretical density that is off by a factor (phase content, dopant, impurity) scales every
  point: rho_meas = factor * rho (A61).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["MEASUREMENT_EFFECTS", "apply_measurement"]


def _dilatometer_expansion(curve: pd.DataFrame, T0_C: float, alpha_per_K: float) -> np.ndarray:
    strain = 1.0 + alpha_per_K * (curve.temperature_C.to_numpy() - T0_C)
    return curve.relative_density.to_numpy() / strain ** 3


def _theoretical_density(curve: pd.DataFrame, T0_C: float, factor: float) -> np.ndarray:
    return factor * curve.relative_density.to_numpy()


#: name -> function(curve, T0_C, **parameters) -> measured relative density
MEASUREMENT_EFFECTS = {"dilatometer_expansion": _dilatometer_expansion,
                       "theoretical_density": _theoretical_density}


def apply_measurement(curve: pd.DataFrame, effects: dict, T0_C: float) -> pd.DataFrame:
    """``curve`` as the instrument would report it: every measurement effect of ``effects``
    (name -> parameters) applied in the order given; other effects are ignored (the forward
    model has applied them). ``T0_C``: the schedule's start temperature."""
    out = curve.copy()
    for name, pars in (effects or {}).items():
        if name in MEASUREMENT_EFFECTS:
            try:
                out["relative_density"] = MEASUREMENT_EFFECTS[name](out, T0_C, **pars)
            except TypeError:
                raise ValueError(f"measurement effect {name}: parameters {', '.join(pars) or 'none'} "
                                 "do not match its entry in effects.toml") from None
    return out
