"""A measured dataset: a description file (TOML) naming the material system, the powder, the
green density, the noise level and, per curve, its CSV and its schedule.

Format (``examples/measured/*/dataset.toml``; paths relative to the description file)::

    [dataset]
    name = "..."                      # what it is
    source = "..."                    # where the measurements come from (citation)
    material = "../../materials/alumina.toml"
    types = [1]                       # particle types of the table in the powder
    diameters_um = [0.3]              # mean particle diameter per type [um]
    volume_fractions = [1.0]          # per type (optional for one type)
    green_density = 0.587             # relative density at the start of the schedule
    noise = 0.005                     # 1-sigma of a point in relative density (optional: estimated)
    kind = "digitised"                # "digitised" | "dilatometer" | "model" (how the points were made)
    data_dir = "../../../../shared/data/measured"   # folder of the CSVs (optional, default: here)

    [[curve]]
    file = "alumina_5Cpm.csv"
    label = "5 C/min"                 # optional (default: the file name)
    T_start_C = 1000.0                # schedule: constant heating from T_start_C to T_end_C
    T_end_C = 1525.0
    rate_K_per_min = 5.0
    hold_min = 0.0                    # optional hold at T_end_C
    pressure_MPa = 0.0                # optional (0 = pressureless)

Points without ``time_s`` lie on the heating ramp: t = (T - T_start_C) / rate. Every problem
raises ``ValueError`` naming the file (and the CSV line where a point is outside its schedule).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..readers.measured import read_measured_curve

__all__ = ["Curve", "Dataset", "load_dataset", "DATASET_KEYS", "CURVE_KEYS", "DATA_KINDS"]

# key -> (required, meaning)
DATASET_KEYS = {
    "name": (True, "what the dataset is"), "source": (True, "citation of the measurements"),
    "material": (True, "material table (TOML), relative to this file"),
    "types": (True, "particle types of the material table in the powder"),
    "diameters_um": (True, "mean particle diameter per type [um]"),
    "volume_fractions": (False, "volume fraction per type"),
    "green_density": (True, "relative density at the start of the schedule"),
    "noise": (False, "1-sigma of a point in relative density"),
    "kind": (True, "how the points were made: " + ", ".join(("digitised", "dilatometer", "model"))),
    "data_dir": (False, "folder of the CSV files, relative to this file"),
}
CURVE_KEYS = {
    "file": (True, "CSV file of the curve"), "label": (False, "name of the curve"),
    "T_start_C": (True, "start temperature of the schedule [degC]"),
    "T_end_C": (True, "end temperature of the heating ramp [degC]"),
    "rate_K_per_min": (True, "heating rate [K/min]"), "hold_min": (False, "hold at T_end_C [min]"),
    "pressure_MPa": (False, "applied pressure [MPa] (0 = pressureless)"),
}
DATA_KINDS = ("digitised", "dilatometer", "model")


@dataclass
class Curve:
    label: str
    path: Path
    schedule: object            # loop.schedule.Schedule
    rate_K_per_min: float
    data: pd.DataFrame          # time_s, temperature_C, relative_density, pressure_MPa (time filled in)


@dataclass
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

    def curve(self, key) -> Curve:
        """A curve by label or by heating rate (a number or its text, e.g. "5")."""
        for c in self.curves:
            if key == c.label or _same_rate(key, c.rate_K_per_min):
                return c
        raise ValueError(f"{self.path}: no curve {key!r} (curves: "
                         + ", ".join(f"{c.label} ({c.rate_K_per_min:g} K/min)" for c in self.curves) + ")")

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


def _number(path, where: str, key: str, value, check=lambda x: True, allowed: str = "") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{path}: {where} {key} = {value!r} is not a number")
    if not check(float(value)):
        raise ValueError(f"{path}: {where} {key} = {value!r} must be {allowed}")
    return float(value)


def _check_keys(path, where: str, table: dict, keys: dict) -> None:
    unknown = [k for k in table if k not in keys]
    if unknown:
        raise ValueError(f"{path}: {where} has unknown key(s) {', '.join(unknown)}; allowed: {', '.join(keys)}")
    missing = [k for k, (req, _) in keys.items() if req and k not in table]
    if missing:
        raise ValueError(f"{path}: {where} is missing " + ", ".join(f"{k} ({keys[k][1]})" for k in missing))


def load_dataset(path) -> Dataset:
    """Read and check a dataset description and every curve it names (``ValueError`` / ReadError)."""
    from .schedule import Schedule
    path = Path(path)
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read dataset description: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    extra = [k for k in doc if k not in ("dataset", "curve")]
    if extra or "dataset" not in doc or "curve" not in doc:
        raise ValueError(f"{path}: needs a [dataset] table and [[curve]] entries"
                         + (f"; unknown section(s) {', '.join(extra)}" if extra else ""))
    d = doc["dataset"]
    _check_keys(path, "[dataset]", d, DATASET_KEYS)
    here = path.parent
    material = (here / d["material"]).resolve()
    if not material.is_file():
        raise ValueError(f"{path}: [dataset] material {d['material']!r} not found ({material})")
    types = tuple(int(_number(path, "[dataset]", "types", t, lambda x: x == int(x) and x >= 1, "an integer >= 1"))
                  for t in d["types"])
    diam = tuple(_number(path, "[dataset]", "diameters_um", x, lambda x: x > 0, "> 0") for x in d["diameters_um"])
    fracs = tuple(_number(path, "[dataset]", "volume_fractions", x, lambda x: 0 < x <= 1, "in (0, 1]")
                  for x in d.get("volume_fractions", [1.0] if len(types) == 1 else []))
    if not types or len(diam) != len(types) or len(fracs) != len(types):
        raise ValueError(f"{path}: [dataset] types, diameters_um and volume_fractions need one value per type "
                         f"(got {len(types)}, {len(diam)}, {len(fracs)})")
    if abs(sum(fracs) - 1) > 1e-6:
        raise ValueError(f"{path}: [dataset] volume_fractions must add up to 1 (got {sum(fracs):g})")
    green = _number(path, "[dataset]", "green_density", d["green_density"], lambda x: 0 < x < 1, "in (0, 1)")
    noise = (_number(path, "[dataset]", "noise", d["noise"], lambda x: x > 0, "> 0") if "noise" in d else None)
    if d["kind"] not in DATA_KINDS:
        raise ValueError(f"{path}: [dataset] kind = {d['kind']!r} must be one of {', '.join(DATA_KINDS)}")
    data_dir = (here / d.get("data_dir", ".")).resolve()
    ds = Dataset(path, str(d["name"]), str(d["source"]), material, types, diam, fracs, green, noise, d["kind"])
    if not isinstance(doc["curve"], list) or not doc["curve"]:
        raise ValueError(f"{path}: needs at least one [[curve]]")
    for i, c in enumerate(doc["curve"], 1):
        where = f"[[curve]] {i}"
        _check_keys(path, where, c, CURVE_KEYS)
        csv = data_dir / c["file"]
        if not csv.is_file():
            raise ValueError(f"{path}: {where} file {c['file']!r} not found ({csv.resolve()})")
        T0 = _number(path, where, "T_start_C", c["T_start_C"])
        T1 = _number(path, where, "T_end_C", c["T_end_C"], lambda x: x > T0, f"> T_start_C ({T0:g})")
        rate = _number(path, where, "rate_K_per_min", c["rate_K_per_min"], lambda x: x > 0, "> 0")
        hold = _number(path, where, "hold_min", c.get("hold_min", 0.0), lambda x: x >= 0, ">= 0")
        p = _number(path, where, "pressure_MPa", c.get("pressure_MPa", 0.0), lambda x: x >= 0, ">= 0")
        try:
            schedule = Schedule.constant_rate(T0, T1, rate, hold_min=hold, pressure_MPa=p)
        except ValueError as exc:
            raise ValueError(f"{path}: {where}: {exc}") from None
        label = str(c.get("label", Path(c["file"]).stem))
        data = _on_schedule(read_measured_curve(csv), csv, path, label, schedule, T0, T1, rate, p)
        ds.curves.append(Curve(label, csv, schedule, rate, data))
    labels = [c.label for c in ds.curves]
    if len(set(labels)) != len(labels):
        raise ValueError(f"{path}: curve labels must differ (got {', '.join(labels)})")
    return ds


def _on_schedule(df: pd.DataFrame, csv: Path, desc: Path, label: str, schedule, T0, T1, rate, p) -> pd.DataFrame:
    """Fill in the process time of points without one (on the ramp) and check that the schedule
    covers every point: its temperature range, its duration, its pressure."""
    df = df.copy()
    T = df.temperature_C.to_numpy()
    out = np.flatnonzero((T < T0 - 1e-9) | (T > T1 + 1e-9))
    if out.size:
        k = int(out[0])
        raise ValueError(f"{csv}, line {k + 2}: temperature_C {T[k]:g} is outside the schedule of curve "
                         f"{label!r} in {desc} ({T0:g} -> {T1:g} degC)")
    no_time = df.time_s.isna().to_numpy()
    if no_time.any():
        if not no_time.all():
            k = int(np.flatnonzero(no_time)[0])
            raise ValueError(f"{csv}, line {k + 2}: time_s missing on some rows only")
        df["time_s"] = (T - T0) / rate * 60.0
        if np.any(np.diff(df.time_s.to_numpy()) <= 0):
            k = int(np.flatnonzero(np.diff(df.time_s.to_numpy()) <= 0)[0])
            raise ValueError(f"{csv}, line {k + 3}: temperature_C does not increase, so the time on the "
                             f"heating ramp of {desc} does not either (give time_s)")
    t = df.time_s.to_numpy()
    late = np.flatnonzero((t < 0) | (t > schedule.end_s * (1 + 1e-9)))
    if late.size:
        k = int(late[0])
        raise ValueError(f"{csv}, line {k + 2}: time_s {t[k]:g} is outside the schedule of curve {label!r} in "
                         f"{desc} (0 -> {schedule.end_s:g} s)")
    off = np.flatnonzero(np.abs(np.asarray(schedule.temperature_C(t)) - T) > 5.0)
    if off.size:
        k = int(off[0])
        raise ValueError(f"{csv}, line {k + 2}: temperature_C {T[k]:g} at time_s {t[k]:g} differs from the "
                         f"schedule of curve {label!r} in {desc} by more than 5 K")
    bad_p = np.flatnonzero(np.abs(df.pressure_MPa.to_numpy() - p) > 1e-6 * max(1.0, p))
    if bad_p.size and "pressure_MPa" in pd.read_csv(csv, nrows=0).columns:
        k = int(bad_p[0])
        raise ValueError(f"{csv}, line {k + 2}: pressure_MPa {df.pressure_MPa.iloc[k]:g} differs from the "
                         f"schedule's {p:g} MPa of curve {label!r} in {desc}")
    df["pressure_MPa"] = p      # a CSV without the column: the schedule's pressure
    return df
