"""Measured relative density of a hot-pressing experiment (CSV), placed on a run's time axis."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import schema
from .common import ReadError, read_csv_text

__all__ = ["read_measured", "read_measured_curve", "read_furnace_record", "DEFAULT_MEASURED_ERR",
           "MEASURED_COLUMNS", "RECORD_COLUMNS"]

DEFAULT_MEASURED_ERR = 0.005     # error bar of a point when the CSV gives none
#: columns of a measured densification curve: required, then optional (absent pressure = pressureless)
MEASURED_COLUMNS = {"required": ("temperature_C", "relative_density"), "optional": ("time_s", "pressure_MPa")}
#: columns of a furnace record (a program to predict, no density needed)
RECORD_COLUMNS = {"required": ("time_s", "temperature_C"), "optional": ("pressure_MPa",)}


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
    raw = read_csv_text(path, "measured CSV", ["relative_density"])
    if raw.empty:
        raise ReadError(path, 2, "measured CSV has no rows")
    if not (isinstance(default_err, (int, float)) and np.isfinite(default_err) and default_err >= 0):
        raise ValueError(f"the measured points' error bar must be a number >= 0, got {default_err!r}")
    df = pd.DataFrame({c: schema.column_values(path, c, raw[c], schema.MEASURED[c]) for c in raw.columns
                       if c in schema.MEASURED})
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
                                    + ", ".join(raw.columns))
    err = (df.relative_density_err.to_numpy(dtype=float) if "relative_density_err" in df
           else np.full(len(df), float(default_err)))
    out = pd.DataFrame({"time_s": t, "time_min": t / 60.0,
                        "rho_rel": df.relative_density.to_numpy(dtype=float), "rho_rel_err": err,
                        "T_C": df.temperature_C.to_numpy(dtype=float) if "temperature_C" in df else np.nan})
    return out


def read_furnace_record(path) -> pd.DataFrame:
    """A measured furnace record (the program of a curve to predict): columns ``time_s``,
    ``temperature_C`` and optionally ``pressure_MPa`` (absent: 0). ReadError naming the file and
    line of a bad value or a time that does not increase."""
    raw = read_csv_text(path, "furnace record CSV", RECORD_COLUMNS["required"])
    if len(raw) < 2:
        raise ReadError(path, 2, "furnace record CSV needs at least two rows (time_s, temperature_C)")
    cols = [c for c in (*RECORD_COLUMNS["required"], *RECORD_COLUMNS["optional"]) if c in raw]
    out = {c: schema.column_values(path, c, raw[c], schema.MEASURED[c]) for c in cols}
    _increasing(path, raw, out["time_s"])
    if "pressure_MPa" not in out:
        out["pressure_MPa"] = np.zeros(len(raw))
    return pd.DataFrame({c: out[c] for c in ("time_s", "temperature_C", "pressure_MPa")})


def _increasing(path, raw: pd.DataFrame, t: np.ndarray) -> None:
    step = np.flatnonzero(np.diff(t) <= 0)
    if step.size:
        raise ReadError(path, int(raw.index[step[0] + 1]), f"time_s {t[step[0] + 1]:g} does not increase "
                                                           f"(previous row {t[step[0]]:g})")


def read_measured_curve(path) -> pd.DataFrame:
    """A measured densification curve, strictly checked: columns ``temperature_C``,
    ``relative_density`` and, where known, ``time_s`` and ``pressure_MPa`` (absent: NaN time,
    pressure 0 = pressureless). Unknown columns are ignored.

    Raises :class:`ReadError` naming the file and the 1-based line (the header is line 1) of the
    first problem: a missing column, a non-numeric or empty value, a relative density outside
    (0, 1], a time that does not increase, a negative pressure."""
    raw = read_csv_text(path, "measured CSV", MEASURED_COLUMNS["required"])
    if raw.empty:
        raise ReadError(path, 2, "measured CSV has a header but no rows")
    cols = [c for c in (*MEASURED_COLUMNS["required"], *MEASURED_COLUMNS["optional"]) if c in raw]
    out = {c: schema.column_values(path, c, raw[c], schema.MEASURED[c]) for c in cols}
    rho = out["relative_density"]
    if "time_s" in out:
        _increasing(path, raw, out["time_s"])
    else:
        out["time_s"] = np.full(len(rho), np.nan)
    if "pressure_MPa" not in out:
        out["pressure_MPa"] = np.zeros(len(rho))
    df = pd.DataFrame({c: out[c] for c in ("time_s", "temperature_C", "relative_density", "pressure_MPa")})
    df.attrs["source"] = str(path)
    return df
