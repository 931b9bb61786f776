"""Measured relative density of a hot-pressing experiment (CSV), placed on a run's time axis."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .common import ReadError, require_columns

__all__ = ["read_measured", "read_measured_curve", "DEFAULT_MEASURED_ERR", "MEASURED_COLUMNS"]

DEFAULT_MEASURED_ERR = 0.005     # error bar of a point when the CSV gives none
#: columns of a measured densification curve: required, then optional (absent pressure = pressureless)
MEASURED_COLUMNS = {"required": ("temperature_C", "relative_density"), "optional": ("time_s", "pressure_MPa")}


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




def read_measured_curve(path) -> pd.DataFrame:
    """A measured densification curve, strictly checked: columns ``temperature_C``,
    ``relative_density`` and, where known, ``time_s`` and ``pressure_MPa`` (absent: NaN time,
    pressure 0 = pressureless). Unknown columns are ignored.

    Raises :class:`ReadError` naming the file and the 1-based line (the header is line 1) of the
    first problem: a missing column, a non-numeric or empty value, a relative density outside
    (0, 1], a time that does not increase, a negative pressure."""
    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (OSError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ReadError(path, None, f"cannot read measured CSV: {exc}") from None
    except pd.errors.EmptyDataError:
        raise ReadError(path, 1, "measured CSV is empty (no header)") from None
    raw.columns = [c.strip() for c in raw.columns]
    require_columns(raw, MEASURED_COLUMNS["required"], path, line=1)
    if raw.empty:
        raise ReadError(path, 2, "measured CSV has a header but no rows")
    cols = [c for c in (*MEASURED_COLUMNS["required"], *MEASURED_COLUMNS["optional"]) if c in raw]
    out = {}
    for c in cols:
        values = np.empty(len(raw))
        for i, text in enumerate(raw[c]):
            try:
                values[i] = float(text)
            except ValueError:
                raise ReadError(path, i + 2, f"{c} is not a number: {text!r}") from None
            if not np.isfinite(values[i]):
                raise ReadError(path, i + 2, f"{c} is not a finite number: {text!r}")
        out[c] = values
    rho = out["relative_density"]
    bad = np.flatnonzero((rho <= 0) | (rho > 1))
    if bad.size:
        raise ReadError(path, int(bad[0]) + 2, f"relative_density {rho[bad[0]]:g} is outside (0, 1]")
    if "time_s" in out:
        step = np.flatnonzero(np.diff(out["time_s"]) <= 0)
        if step.size:
            raise ReadError(path, int(step[0]) + 3, f"time_s {out['time_s'][step[0] + 1]:g} does not increase "
                                                   f"(previous row {out['time_s'][step[0]]:g})")
    else:
        out["time_s"] = np.full(len(rho), np.nan)
    if "pressure_MPa" in out:
        neg = np.flatnonzero(out["pressure_MPa"] < 0)
        if neg.size:
            raise ReadError(path, int(neg[0]) + 2, f"pressure_MPa {out['pressure_MPa'][neg[0]]:g} is negative")
    else:
        out["pressure_MPa"] = np.zeros(len(rho))
    df = pd.DataFrame({c: out[c] for c in ("time_s", "temperature_C", "relative_density", "pressure_MPa")})
    df.attrs["source"] = str(path)
    return df
