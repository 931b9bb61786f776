"""A raw push-rod dilatometer record (CSV) as a densification curve.

Columns name their unit: a time (``time_s``, ``time_min``, ``time_h``), a temperature
(``temperature_C``, ``temperature_K``), the length change ΔL = L − L0 (``dL_um``, ``dL_mm``,
``dL_m``, ``dL_percent``, ``dL_over_L0``), optionally ``pressure_MPa``; ``#`` lines are comments;
commas, semicolons or tabs separate. ρ = ρ0 (L0 / L)³ (isotropic shrinkage from L0 at the first row,
ASTM E228) with L the sintering length after the declared corrections only: ``baseline`` (a
calibration run of the instrument, its ΔL(T) subtracted) and ``alpha_per_K`` (the specimen's own
expansion, which scales its present length: L = (L0 + ΔL) / (1 + α (T − T_first))). docs/loop-data.md.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pandas as pd

from .common import ReadError

__all__ = ["read_dilatometer", "TIME_COLUMNS", "TEMPERATURE_COLUMNS", "LENGTH_COLUMNS", "MAX_DILATOMETER_DENSITY"]

#: column -> factor to SI (s, m) or to a fraction of L0; temperature columns -> offset to degC
TIME_COLUMNS = {"time_s": 1.0, "time_min": 60.0, "time_h": 3600.0}
TEMPERATURE_COLUMNS = {"temperature_C": 0.0, "temperature_K": -273.15}
LENGTH_COLUMNS = {"dL_um": ("m", 1e-6), "dL_mm": ("m", 1e-3), "dL_m": ("m", 1.0),
                  "dL_percent": ("L0", 0.01), "dL_over_L0": ("L0", 1.0)}
#: a converted density above this is an input error (L0, green density, unit or sign of dL), not
#: scatter (A75)
MAX_DILATOMETER_DENSITY = 1.02


def _table(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """Header and (1-based line, cells) of every data row; comments and blank lines skipped."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ReadError(path, None, f"cannot read dilatometer record: {getattr(exc, 'strerror', None) or exc}") from None
    rows = [(n, line) for n, line in enumerate(text.splitlines(), 1) if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise ReadError(path, 1, "dilatometer record is empty (no header)")
    head_line, head = rows[0]
    sep = max((",", ";", "\t"), key=head.count)
    parse = lambda s: next(csv.reader([s], delimiter=sep, skipinitialspace=True))   # noqa: E731
    header = [c.strip() for c in parse(head)]
    body = [(n, [c.strip() for c in parse(line)]) for n, line in rows[1:]]
    if not body:
        raise ReadError(path, head_line + 1, "dilatometer record has a header but no rows")
    return header, body


def _column(path, header, body, names: dict, what: str) -> tuple[str, np.ndarray]:
    found = [c for c in names if c in header]
    if len(found) != 1:
        raise ReadError(path, 1, (f"needs one {what} column ({', '.join(names)})" if not found else
                                  f"has several {what} columns ({', '.join(found)}): keep one"))
    k = header.index(found[0])
    out = np.empty(len(body))
    for i, (line, cells) in enumerate(body):
        try:
            out[i] = float(cells[k])
        except (IndexError, ValueError):
            raise ReadError(path, line, f"{found[0]} is not a number: {cells[k] if k < len(cells) else ''!r}") from None
        if not np.isfinite(out[i]):
            raise ReadError(path, line, f"{found[0]} is not a finite number: {cells[k]!r}")
    return found[0], out


def _length_change(path, header, body, L0_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(temperature_C, dL [m]) of a record or a baseline."""
    tname, T = _column(path, header, body, TEMPERATURE_COLUMNS, "temperature")
    lname, dL = _column(path, header, body, LENGTH_COLUMNS, "length-change")
    unit, f = LENGTH_COLUMNS[lname]
    return T + TEMPERATURE_COLUMNS[tname], dL * f * (L0_m if unit == "L0" else 1.0)


def read_dilatometer(path, L0_mm: float, green_density: float, alpha_per_K: float = 0.0, baseline=None) -> pd.DataFrame:
    """The record as columns ``time_s`` (from the record's first row), ``temperature_C``,
    ``relative_density``, ``pressure_MPa`` (0 without the column), plus ``dL_over_L0`` (after the
    corrections). ReadError names file and line: a missing column, a value that is not a number,
    a time that does not increase, a density beyond (0, MAX_DILATOMETER_DENSITY]."""
    path = Path(path)
    for name, v, ok, allowed in (("L0_mm", L0_mm, lambda x: x > 0, "> 0"),
                                 ("green_density", green_density, lambda x: 0 < x < 1, "in (0, 1)"),
                                 ("alpha_per_K", alpha_per_K, lambda x: abs(x) <= 1e-3, "in [-1e-3, 1e-3] 1/K")):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or not ok(v):
            raise ReadError(path, None, f"dilatometer {name} = {v!r} must be {allowed}")
    L0 = L0_mm * 1e-3
    header, body = _table(path)
    tname, t = _column(path, header, body, TIME_COLUMNS, "time")
    t = t * TIME_COLUMNS[tname]
    step = np.flatnonzero(np.diff(t) <= 0)
    if step.size:
        raise ReadError(path, body[step[0] + 1][0], f"{tname} does not increase ({t[step[0] + 1]:g} s after {t[step[0]]:g} s)")
    T, dL = _length_change(path, header, body, L0)
    if baseline is not None:
        Tb, dLb = _length_change(Path(baseline), *_table(Path(baseline)), L0)
        order = np.argsort(Tb)
        Tb, dLb = Tb[order], dLb[order]
        out = np.flatnonzero((T < Tb[0] - 1e-9) | (T > Tb[-1] + 1e-9))
        if out.size:
            raise ReadError(path, body[out[0]][0], f"temperature {T[out[0]]:g} degC is outside the baseline "
                                                   f"{baseline} ({Tb[0]:g} .. {Tb[-1]:g} degC)")
        dL = dL - (np.interp(T, Tb, dLb) - np.interp(T[0], Tb, dLb))
    # the specimen's own expansion scales its present length: L = L_sinter (1 + alpha (T - T_first))
    L = (L0 + dL) / (1.0 + alpha_per_K * (T - T[0]))
    bad = np.flatnonzero(L <= 0)
    if bad.size:
        raise ReadError(path, body[bad[0]][0], f"the length L0 + dL = {L[bad[0]]:g} m is not > 0 (L0_mm, the dL unit?)")
    rho = green_density * (L0 / L) ** 3
    bad = np.flatnonzero(rho > MAX_DILATOMETER_DENSITY)
    if bad.size:
        raise ReadError(path, body[bad[0]][0], f"relative density {rho[bad[0]]:.4f} from dL is above "
                                               f"{MAX_DILATOMETER_DENSITY}: check L0_mm, green_density, the dL unit "
                                               "and its sign (shrinkage is negative)")
    if "pressure_MPa" in header:
        _, p = _column(path, header, body, {"pressure_MPa": 1.0}, "pressure")
        neg = np.flatnonzero(p < 0)
        if neg.size:
            raise ReadError(path, body[neg[0]][0], f"pressure_MPa {p[neg[0]]:g} is negative")
    else:
        p = np.zeros(t.size)
    df = pd.DataFrame({"time_s": t - t[0], "temperature_C": T, "relative_density": rho, "pressure_MPa": p,
                       "dL_over_L0": L / L0 - 1.0})
    df.attrs.update(source=str(path), lines=[n for n, _ in body])
    return df
