"""Measured relative density of a hot-pressing experiment (CSV), placed on a run's time axis."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .common import ReadError, require_columns

__all__ = ["read_measured", "DEFAULT_MEASURED_ERR"]

DEFAULT_MEASURED_ERR = 0.005     # error bar of a point when the CSV gives none


def read_measured(path, heating_rate_C_per_min: float | None = None, T_start_C: float | None = None,
                  t_heat_start_s: float = 0.0, default_err: float = DEFAULT_MEASURED_ERR) -> pd.DataFrame:
    """Measured relative density as columns time_s, time_min (process time of the cycle),
    rho_rel, rho_rel_err and T_C (NaN when not given).

    The CSV needs ``relative_density`` and either ``time_min`` / ``time_s`` (process time, the
    origin of the simulation's ``time``) or ``temperature_C`` with ``heating_rate_C_per_min``:
    then t = t_heat_start_s + (T - T_start_C) / rate, T_start_C defaulting to the CSV's first
    temperature (with the run's temperature at the start of heating, a measurement at the same
    heating rate lines up with the simulated program). ``relative_density_err`` is optional
    (else ``default_err`` for every point)."""
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ReadError(path, None, f"cannot read measured CSV: {exc}") from None
    require_columns(df, ["relative_density"], path)
    if df.empty:
        raise ReadError(path, None, "measured CSV has no rows")
    if "time_min" in df:
        t = df.time_min.to_numpy(dtype=float) * 60.0
    elif "time_s" in df:
        t = df.time_s.to_numpy(dtype=float)
    elif "temperature_C" in df:
        if heating_rate_C_per_min is None or heating_rate_C_per_min <= 0:
            raise ValueError(f"{path}: has temperature_C but no time column; give a positive "
                             f"heating rate [degC/min] to convert temperature to time")
        T = df.temperature_C.to_numpy(dtype=float)
        t0 = T[0] if T_start_C is None else T_start_C
        t = t_heat_start_s + (T - t0) / heating_rate_C_per_min * 60.0
    else:
        raise ReadError(path, None, "need a time_min, time_s or temperature_C column; available: "
                                    + ", ".join(df.columns))
    err = (df.relative_density_err.to_numpy(dtype=float) if "relative_density_err" in df
           else np.full(len(df), float(default_err)))
    out = pd.DataFrame({"time_s": t, "time_min": t / 60.0,
                        "rho_rel": df.relative_density.to_numpy(dtype=float), "rho_rel_err": err,
                        "T_C": df.temperature_C.to_numpy(dtype=float) if "temperature_C" in df else np.nan})
    if out[["time_s", "rho_rel"]].isna().any().any():
        raise ReadError(path, None, "non-numeric or missing time / relative_density values")
    return out


