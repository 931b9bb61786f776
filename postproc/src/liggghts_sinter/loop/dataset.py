"""A measured dataset: a description file (TOML) naming the material system, the powder, the
green density, the noise level and, per curve, its CSV and its furnace program — a constant-rate
ramp, an isothermal hold, segments (ramps, holds, pressure steps) or the curve's own measured
record — and, for a raw dilatometer log, its initial length and declared corrections.

:func:`load_dataset` reads and checks it (``ValueError`` naming the file, and the CSV line where a
point is outside its program). The format with every key: docs/loop-data.md (the keys and their
meaning are also :data:`DATASET_KEYS` and :data:`CURVE_KEYS`); the choices: A75.
"""
from __future__ import annotations

from typing import get_args
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import schema
from ..readers.dilatometer import read_dilatometer
from ..readers.measured import read_measured_curve

__all__ = ["Curve", "Dataset", "load_dataset", "curve_program", "on_schedule", "DATASET_KEYS", "CURVE_KEYS",
           "DILATOMETER_KEYS", "DATA_KINDS", "MAX_POINTS", "DEFAULT_NOISE"]

DEFAULT_NOISE = 0.005          # 1-sigma of a point when nothing else says (digitised, A59)
MAX_POINTS = 400               # points of a curve fitted at most (evenly in time, A75)
DATA_KINDS = get_args(schema.DatasetTable.model_fields["kind"].annotation)   # the schema's choices
# key -> (required, meaning)
DATASET_KEYS = {
    "name": (True, "what the dataset is"), "source": (True, "citation of the measurements"),
    "material": (True, "material table (TOML), relative to this file"),
    "types": (True, "particle types of the material table in the powder"),
    "diameters_um": (True, "mean particle diameter per type [um]"),
    "volume_fractions": (False, "volume fraction per type"),
    "green_density": (False, "relative density at the start of every curve that gives none"),
    "noise": (False, "1-sigma of a point in relative density"),
    "kind": (True, "how the points were made: " + ", ".join(DATA_KINDS)),
    "data_dir": (False, "folder of the CSV files, relative to this file"),
    "uncertainty": (False, "1-sigma of declared values, e.g. {green_density = 0.01, T_act_11 = 50.0}: priors of the fit"),
}
CURVE_KEYS = {
    "file": (True, "CSV file of the curve"), "label": (False, "name of the curve"),
    "green_density": (False, "relative density at the start of this curve (default: the dataset's)"),
    "T_start_C": (False, "start temperature of the program [degC]"),
    "T_end_C": (False, "end temperature of a constant-rate ramp [degC]"),
    "rate_K_per_min": (False, "heating (or cooling) rate of that ramp [K/min]"),
    "hold_min": (False, "hold after the ramp, or the whole program of an isothermal curve [min]"),
    "pressure_MPa": (False, "punch pressure at the start [MPa] (0 = pressureless)"),
    "segments": (False, "the program as ramps {to_C, rate_K_per_min} and holds {hold_min}, each with an optional pressure_MPa"),
    "program": (False, '"measured": the CSV\'s time_s, temperature_C[, pressure_MPa] columns are the furnace program'),
    "program_tolerance_K": (False, "a measured program follows the record within this [K] (default: from its noise)"),
    "dilatometer": (False, "a raw dilatometer record: {L0_mm, alpha_per_K, baseline}"),
    "max_points": (False, f"at most this many points are fitted, evenly in time (default {MAX_POINTS})"),
}
DILATOMETER_KEYS = {"L0_mm": (True, "initial specimen length [mm]"),
                    "alpha_per_K": (False, "thermal expansion to subtract, L0 alpha (T - T_first) [1/K] (default 0: none)"),
                    "baseline": (False, "calibration run of the instrument (temperature, dL) to subtract")}
_RAMP_KEYS = ("T_end_C", "rate_K_per_min", "hold_min")


@dataclass(eq=False)          # a curve is itself: compared by identity, never by its data
class Curve:
    label: str
    path: Path
    schedule: object            # loop.schedule.Schedule
    rate_K_per_min: float | None    # the program's first ramp rate (None: no ramp)
    data: pd.DataFrame          # time_s, temperature_C, relative_density, pressure_MPa (time filled in)
    green_density: float = 0.6
    program: str = "ramp"       # "ramp" | "hold" | "segments" | "measured"
    notes: list = field(default_factory=list)    # what the reading did (for the report)
    noise_estimate: float | None = None          # from a dense record's rows (dilatometer)


@dataclass(eq=False)
class Dataset:
    path: Path
    name: str
    source: str
    material: Path
    types: tuple
    diameters_um: tuple
    volume_fractions: tuple
    green_density: float
    noise: float | None
    kind: str
    curves: list = field(default_factory=list)
    uncertainty: dict = field(default_factory=dict)     # name -> declared 1-sigma (priors, A76)

    def curve(self, key) -> Curve:
        """A curve by label, or by heating rate (a number or its text, e.g. "5") where only one
        curve has that rate; ValueError when none matches or the rate is ambiguous."""
        for c in self.curves:
            if key == c.label:
                return c
        by_rate = [c for c in self.curves if c.rate_K_per_min is not None and _same_rate(key, c.rate_K_per_min)]
        if len(by_rate) == 1:
            return by_rate[0]
        listing = ", ".join(f"{c.label!r}" + (f" ({c.rate_K_per_min:g} K/min)" if c.rate_K_per_min else "")
                            for c in self.curves)
        if by_rate:
            raise ValueError(f"{self.path}: {len(by_rate)} curves have the rate {key} K/min "
                             f"({', '.join(repr(c.label) for c in by_rate)}): name the curve by its label")
        raise ValueError(f"{self.path}: no curve {key!r} (curves: {listing})")

    @property
    def sigma(self) -> float:
        """1-sigma of a point: the declared noise; else, for dilatometer records, the largest of
        their curves' noise estimated from the rows; else DEFAULT_NOISE (A59, A75)."""
        return self.noise or self._estimated_noise() or DEFAULT_NOISE

    @property
    def noise_source(self) -> str:
        if self.noise:
            return "declared"
        return "estimated from the records' rows" if self._estimated_noise() else "default, none declared"

    def _estimated_noise(self) -> float | None:
        est = [c.noise_estimate for c in self.curves if c.noise_estimate]
        return max(est) if est else None

    def system(self):
        """The reduced model's system of this powder (loop-kernel's ReducedSystem)."""
        from .reduced import ReducedSystem
        return ReducedSystem.from_material_table(self.material, types=self.types,
                                                 diameters_um=list(self.diameters_um),
                                                 volume_fractions=list(self.volume_fractions),
                                                 green_density=self.green_density)

    @property
    def pair(self) -> str:
        """The type pair whose constants the loop calibrates: the like pair of a one-type powder,
        else the pair of the first two types (the mixed pair of a composite)."""
        a, b = (self.types[0], self.types[0]) if len(self.types) == 1 else self.types[:2]
        return f"{a}{b}"


def _same_rate(key, rate: float) -> bool:
    try:
        return abs(float(key) - rate) <= 1e-9 * max(1.0, rate)
    except (TypeError, ValueError):
        return False


def _meanings(keys: dict) -> dict:
    return {k: meaning for k, (_, meaning) in keys.items()}


def load_dataset(path) -> Dataset:
    """Read and check a dataset description and every curve it names (``ValueError`` / ReadError)."""
    path = Path(path)
    doc = schema.read_toml(path, "dataset description",
                           hint="write a dataset.toml that names this file as a [[curve]] with its columns and "
                                "units (docs/loop-data.md; e.g. examples/measured/alumina/dataset.toml)")
    extra = [k for k in doc if k not in ("dataset", "curve")]
    if extra or "dataset" not in doc or "curve" not in doc:
        raise ValueError(f"{path}: needs a [dataset] table and [[curve]] entries"
                         + (f"; unknown section(s) {', '.join(extra)}" if extra else ""))
    if not isinstance(doc["dataset"], dict):
        raise ValueError(f"{path}: dataset must be a table [dataset]")
    d = schema.validate(path, "[dataset]", schema.DatasetTable, doc["dataset"], _meanings(DATASET_KEYS))
    here = path.parent
    material = (here / d["material"]).resolve()
    if material.is_dir() or not material.is_file():
        raise ValueError(f"{path}: [dataset] material {d['material']!r} "
                         + ("is a folder" if material.is_dir() else "not found") + f" ({material}): give the material table")
    types = tuple(d["types"])
    diam = tuple(d["diameters_um"])
    fracs = tuple(d.get("volume_fractions", [1.0] if len(types) == 1 else []))
    if not types or len(diam) != len(types) or len(fracs) != len(types):
        raise ValueError(f"{path}: [dataset] types, diameters_um and volume_fractions need one value per type "
                         f"(got {len(types)}, {len(diam)}, {len(fracs)})")
    if abs(sum(fracs) - 1) > 1e-6:
        raise ValueError(f"{path}: [dataset] volume_fractions must add up to 1 (got {sum(fracs):g})")
    green, noise, kind = d.get("green_density"), d.get("noise"), d["kind"]
    data_dir = (here / d.get("data_dir", ".")).resolve()
    if not data_dir.is_dir():
        raise ValueError(f"{path}: [dataset] data_dir {d.get('data_dir')!r} is not a folder ({data_dir})")
    if not isinstance(doc["curve"], list) or not doc["curve"]:
        raise ValueError(f"{path}: needs at least one [[curve]]")
    curves = []
    for i, c in enumerate(doc["curve"], 1):
        where = f"[[curve]] {i}"
        if not isinstance(c, dict):
            raise ValueError(f"{path}: {where} must be a table")
        c = schema.validate(path, where, schema.CurveTable, c, _meanings(CURVE_KEYS))
        g = c.get("green_density", green)
        if g is None:
            raise ValueError(f"{path}: {where} needs a green_density (or [dataset] green_density for every curve)")
        curves.append(_curve(path, where, c, data_dir, g))
    labels = [c.label for c in curves]
    if len(set(labels)) != len(labels):
        raise ValueError(f"{path}: curve labels must differ (got {', '.join(labels)})")
    unc = d.get("uncertainty", {})
    return Dataset(path, str(d["name"]), str(d["source"]), material, types, diam, fracs,
                   green if green is not None else curves[0].green_density, noise, kind, curves, unc)


def _curve(path: Path, where: str, c: dict, data_dir: Path, green: float) -> Curve:
    from ..readers.common import ReadError
    file = c["file"]
    csv = data_dir / file
    if csv.is_dir():
        raise ValueError(f"{path}: {where} file {file!r} is a folder ({csv.resolve()}), not a CSV")
    if not csv.is_file():
        raise ValueError(f"{path}: {where} file {file!r} not found ({csv.resolve()})")
    label = c.get("label", Path(file).stem)
    notes, noise = [], None
    if "dilatometer" in c:
        dil = c["dilatometer"]
        base = dil.get("baseline")
        if base is not None:
            base = data_dir / base
            if not base.is_file():
                raise ValueError(f"{path}: {where} dilatometer baseline {dil['baseline']!r} not found ({base.resolve()})")
        try:
            data = read_dilatometer(csv, dil["L0_mm"], green, dil.get("alpha_per_K", 0.0), base)
        except ReadError as exc:
            raise ValueError(str(exc)) from None
        rho = data.relative_density.to_numpy()
        if rho.size >= 20:       # dense rows: the noise from their second differences (robust)
            d2 = np.diff(rho, 2)
            noise = float(np.median(np.abs(d2 - np.median(d2)))) / 0.6745 / np.sqrt(6.0) or None
        alpha = dil.get("alpha_per_K", 0.0)
        notes.append(f"density from the dilatometer's dL (L0 {dil['L0_mm']:g} mm, green density {green:g} at the first row; "
                     + ("corrections: " + ", ".join(x for x in (f"expansion {alpha:g} /K subtracted" if alpha else "",
                                                                  f"baseline {Path(base).name} subtracted" if base else "") if x)
                        if alpha or base else "no expansion correction: an expansion left in is a candidate effect") + ")")
    else:
        data = read_measured_curve(csv)
    schedule, kind, rate = curve_program(path, where, c, data)
    if kind == "measured":
        notes.append(f"program: the measured record, followed within {schedule.record_tolerance_K:.2g} K "
                     f"({schedule.temperature_points[0].size} breakpoints from {len(data)} rows)")
    data = on_schedule(data, csv, path, label, schedule, kind, "pressure_MPa" in _columns(csv))
    n_max = c.get("max_points", MAX_POINTS)
    if len(data) > n_max:
        t = data.time_s.to_numpy()
        keep = np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], n_max)).clip(0, len(t) - 1))
        notes.append(f"{keep.size} of {len(data)} rows fitted (evenly in time; max_points {n_max})")
        data = data.iloc[keep].reset_index(drop=True)
    return Curve(label, csv, schedule, rate, data, green, kind, notes, noise)


def _columns(csv: Path) -> list[str]:
    try:
        return [x.strip() for x in pd.read_csv(csv, nrows=0, comment="#", sep=None, engine="python").columns]
    except (ValueError, OSError):
        return []


def curve_program(path: Path, where: str, c: dict, data: pd.DataFrame | None):
    """(Schedule, kind, first ramp rate) of a curve's program keys (checked by schema.ProgramTable);
    ``data``: the curve's rows (time_s, temperature_C, pressure_MPa), the program of ``program =
    "measured"``, or None where there is no record. ValueError names ``path`` and ``where``."""
    from .schedule import Schedule
    has = lambda *keys: [k for k in keys if k in c]   # noqa: E731
    p0 = c.get("pressure_MPa", 0.0)
    try:
        if "program" in c:
            if c["program"] != "measured":
                raise ValueError(f"program = {c['program']!r}: the only named program is \"measured\" "
                                 "(else give T_start_C with a ramp, a hold or segments)")
            clash = has("T_start_C", "segments", *_RAMP_KEYS, "pressure_MPa")
            if clash:
                raise ValueError(f"program = \"measured\" takes the program from the record: remove {', '.join(clash)}")
            return _measured(path, where, c, data)
        if "T_start_C" not in c:
            if data is not None and ("program_tolerance_K" in c or (data.time_s.notna().all()
                                                                    and not has("segments", *_RAMP_KEYS))):
                return _measured(path, where, c, data)
            raise ValueError("needs a program: T_start_C with T_end_C and rate_K_per_min (a ramp), T_start_C with "
                             "hold_min (isothermal), T_start_C with segments, or program = \"measured\" (a CSV with time_s)")
        T0 = c["T_start_C"]
        if "program_tolerance_K" in c:
            raise ValueError("program_tolerance_K belongs to program = \"measured\"")
        if "segments" in c:
            clash = has(*_RAMP_KEYS)
            if clash:
                raise ValueError(f"segments is the whole program: remove {', '.join(clash)}")
            s = Schedule.from_segments(T0, c["segments"], p0)
            ramps = [seg for seg in c["segments"] if isinstance(seg, dict) and "rate_K_per_min" in seg]
            return s, "segments", (float(ramps[0]["rate_K_per_min"]) if ramps else None)
        hold = c.get("hold_min", 0.0)
        if "T_end_C" not in c and "rate_K_per_min" not in c or c.get("T_end_C") == T0:
            if "rate_K_per_min" in c:
                raise ValueError(f"rate_K_per_min without a ramp: T_end_C is missing or equals T_start_C ({T0:g})")
            if not hold > 0:
                raise ValueError("an isothermal curve (no T_end_C) needs hold_min > 0")
            return Schedule([0.0, hold * 60.0], [T0, T0], p0), "hold", None
        missing = [k for k in ("T_end_C", "rate_K_per_min") if k not in c]
        if missing:
            raise ValueError(f"a ramp needs T_end_C and rate_K_per_min (missing {', '.join(missing)})")
        T1, rate = c["T_end_C"], c["rate_K_per_min"]
        return Schedule.constant_rate(T0, T1, rate, hold_min=hold, pressure_MPa=p0), "ramp", rate
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith(str(path)) else f"{path}: {where}: {msg}") from None


def _measured(path: Path, where: str, c: dict, data: pd.DataFrame):
    from .schedule import Schedule
    if data is None:
        raise ValueError("program = \"measured\" needs the record: file = \"RECORD.csv\" (time_s, temperature_C)")
    if data.time_s.isna().any():
        raise ValueError("program = \"measured\" needs a time_s column in the CSV")
    tol = c.get("program_tolerance_K")
    p = data.pressure_MPa.to_numpy() if data.pressure_MPa.any() else None
    s = Schedule.from_record(data.time_s.to_numpy(), data.temperature_C.to_numpy(), p, tolerance_K=tol)
    T = data.temperature_C.to_numpy()
    rising = np.flatnonzero(np.diff(T) > 0)
    rate = float((T[rising[-1] + 1] - T[0]) / (data.time_s.iloc[rising[-1] + 1] - data.time_s.iloc[0]) * 60.0) \
        if rising.size and T[-1] > T[0] + 10 else None
    return s, "measured", rate


def on_schedule(df: pd.DataFrame, csv: Path, desc: Path, label: str, schedule, kind: str, has_pressure: bool) -> pd.DataFrame:
    """Fill in the process time of points without one (on a rising program) and check that the
    program covers every point: its duration, its temperature (within 5 K), its pressure."""
    df = df.copy()
    if kind == "measured":            # the record is the program; times from its first row
        df["time_s"] = df.time_s - df.time_s.iloc[0]
        df["pressure_MPa"] = schedule.pressure_MPa(df.time_s.to_numpy())
        return df
    T = df.temperature_C.to_numpy()
    tT, TT = schedule.temperature_points
    no_time = df.time_s.isna().to_numpy()
    if no_time.any():
        if not no_time.all():
            k = int(np.flatnonzero(no_time)[0])
            raise ValueError(f"{csv}, line {k + 2}: time_s missing on some rows only")
        if np.any(np.diff(TT) <= 0):
            raise ValueError(f"{csv}: has no time_s column, and the program of curve {label!r} in {desc} holds or "
                             "cools, so the temperature does not give the time: add a time_s column")
        out = np.flatnonzero((T < TT[0] - 1e-9) | (T > TT[-1] + 1e-9))
        if out.size:
            k = int(out[0])
            raise ValueError(f"{csv}, line {k + 2}: temperature_C {T[k]:g} is outside the program of curve "
                             f"{label!r} in {desc} ({TT[0]:g} -> {TT[-1]:g} degC)")
        df["time_s"] = np.interp(T, TT, tT)
        if np.any(np.diff(df.time_s.to_numpy()) <= 0):
            k = int(np.flatnonzero(np.diff(df.time_s.to_numpy()) <= 0)[0])
            raise ValueError(f"{csv}, line {k + 3}: temperature_C does not increase, so the time on the "
                             f"heating ramp of {desc} does not either (give time_s)")
    t = df.time_s.to_numpy()
    late = np.flatnonzero((t < 0) | (t > schedule.end_s * (1 + 1e-9)))
    if late.size:
        k = int(late[0])
        raise ValueError(f"{csv}, line {k + 2}: time_s {t[k]:g} is outside the program of curve {label!r} in "
                         f"{desc} (0 -> {schedule.end_s:g} s)")
    off = np.flatnonzero(np.abs(np.asarray(schedule.temperature_C(t)) - T) > 5.0)
    if off.size:
        k = int(off[0])
        raise ValueError(f"{csv}, line {k + 2}: temperature_C {T[k]:g} at time_s {t[k]:g} differs from the "
                         f"program of curve {label!r} in {desc} by more than 5 K (a measured furnace record: "
                         "program = \"measured\")")
    p = np.asarray(schedule.pressure_MPa(t))
    bad_p = np.flatnonzero(np.abs(df.pressure_MPa.to_numpy() - p) > 1e-6 * np.maximum(1.0, p))
    if bad_p.size and has_pressure:
        k = int(bad_p[0])
        raise ValueError(f"{csv}, line {k + 2}: pressure_MPa {df.pressure_MPa.iloc[k]:g} differs from the "
                         f"program's {p[k]:g} MPa of curve {label!r} in {desc}")
    df["pressure_MPa"] = p      # a CSV without the column: the program's pressure
    return df
