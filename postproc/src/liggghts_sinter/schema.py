"""Schemas of the files the user writes: types, units and physical ranges in one place.

The TOML files (material tables, dataset descriptions, furnace-program segments) are pydantic 2
models (:func:`validate` turns the first problem into one line naming the file, the section, the
key, the value and what was expected); the columns of the CSV files (measured curves, size files)
are :class:`Num` specs checked row by row (:func:`column_values`). Bounds shared with the C++
headers come from :mod:`liggghts_sinter.bounds`. The checks, file by file: docs/inputs.md.
"""
from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError

from .bounds import MAX_PRESSURE_MPA, MAX_TEMPERATURE_C, PAIR_CONSTANTS, ZERO_C_K

__all__ = ["Num", "validate", "column_values", "MaterialSintering", "MaterialContact", "ParticleType", "WallType",
           "PairEntry", "DatasetTable", "ProgramTable", "ProgramFile", "CurveTable", "DilatometerTable", "Segment",
           "ClusterTable", "MEASURED", "SIZES", "TEMPERATURE_C", "RELATIVE_DENSITY", "DIAMETER_UM"]


def _g(x: float) -> str:
    return f"{x:g}"


class Num:
    """A number with its unit and range (``lo_open`` / ``hi_open``: bound excluded); ``hints``:
    (factor, unit) pairs: a value that is in range once multiplied by factor was likely typed in
    that unit. ``integer``: a whole number; ``choices``: the only values allowed."""

    def __init__(self, lo=None, hi=None, *, lo_open=False, hi_open=False, unit="", meaning="", hints=(),
                 integer=False, choices=None):
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.unit, self.meaning, self.hints, self.integer, self.choices = unit, meaning, hints, integer, choices

    @classmethod
    def pair_constant(cls, prop: str, unit: str, meaning: str, hints=()) -> "Num":
        """The range of a per-pair constant of sinter_pair_constants.h (through bounds.py)."""
        lo, hi, lo_open, switch = PAIR_CONSTANTS[prop]
        if switch:
            return cls(unit=unit, meaning=meaning, integer=True, choices=(0, 1))
        return cls(lo, hi, lo_open=lo_open, unit=unit, meaning=meaning, hints=hints)

    @property
    def expected(self) -> str:
        """What is allowed, e.g. ``in (0, 1e+12] m^2/s``."""
        unit = f" {self.unit}" if self.unit and self.unit != "-" else ""
        if self.choices is not None:
            return " or ".join(map(str, self.choices))
        kind = "an integer" if self.integer else "a number"
        if self.lo is not None and self.hi is not None:
            return f"in {'(' if self.lo_open else '['}{_g(self.lo)}, {_g(self.hi)}{')' if self.hi_open else ']'}{unit}"
        if self.lo is not None:
            return f"{kind} {'>' if self.lo_open else '>='} {_g(self.lo)}{unit}"
        if self.hi is not None:
            return f"{kind} {'<' if self.hi_open else '<='} {_g(self.hi)}{unit}"
        return f"a finite {'integer' if self.integer else 'number'}{unit}"

    def ok(self, x: float) -> bool:
        if not math.isfinite(x):
            return False
        if self.choices is not None:
            return x in self.choices
        if self.integer and x != int(x):
            return False
        if self.lo is not None and (x <= self.lo if self.lo_open else x < self.lo):
            return False
        return self.hi is None or (x < self.hi if self.hi_open else x <= self.hi)

    def problem(self, x: float) -> str:
        """Why x (finite or not) is refused: the range, the unit, a likely unit slip."""
        if not math.isfinite(x):
            return f"is not a finite number: must be {self.expected}"
        what = f" ({self.meaning})" if self.meaning else ""
        if self.choices is not None:
            return f"must be {self.expected}{what}"
        if self.integer and x != int(x) and self.ok(round(x)):
            return f"must be a whole number {self.expected}{what}"
        slip = next((u for f, u in self.hints if self.ok(x * f)), None)
        bound = self.expected
        return (f"is outside {bound[3:]}" if bound.startswith("in ") else f"must be {bound}") + what + \
            (f": a value in {slip}?" if slip else "")

    def check(self, value):
        """``value`` as a float (an int if ``integer``), or ValueError saying why not."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError("is not a number" + (f": must be {self.expected}" if self.expected else ""))
        x = float(value)
        if not self.ok(x):
            raise ValueError(self.problem(x))
        return int(x) if self.integer else x


def num(*args, **kw):
    """A pydantic field type of a :class:`Num` spec."""
    return _field(Num(*args, **kw))


def _field(spec: Num):
    return Annotated[int if spec.integer else float, BeforeValidator(spec.check), spec]


def _text(value):
    if not isinstance(value, str):
        raise ValueError("must be a text in quotes")
    if not value.strip():
        raise ValueError("must not be empty")
    return value


Text = Annotated[str, BeforeValidator(_text)]
_STRICT = ConfigDict(extra="forbid")
MAX_TYPES = 9           # atom types: the include's pair variables are KEY_IJ, one digit per type
TYPE_ID = Num(1, MAX_TYPES, integer=True)

# --- shared quantities ---------------------------------------------------------------------------
TEMPERATURE_C = Num(-ZERO_C_K, MAX_TEMPERATURE_C, lo_open=True, unit="degC")
RELATIVE_DENSITY = Num(0, 1, lo_open=True, unit="", meaning="a relative density", hints=((1e-2, "percent"),))
DIAMETER_UM = Num(1e-3, 1e4, unit="um", hints=((1e6, "m"), (1e-3, "nm")))
PRESSURE_MPA = Num(0, MAX_PRESSURE_MPA, unit="MPa", hints=((1e-6, "Pa"),))
RATE_K_PER_MIN = Num(0, 1e4, lo_open=True, unit="K/min", hints=((60, "K/s"),))


# --- material tables (materials.py) --------------------------------------------------------------
class MaterialSintering(BaseModel):
    model_config = _STRICT
    mixing: Literal["arithmetic", "none"]
    neck_floor: _field(Num.pair_constant("sinterNeckFloor", "-", "smallest neck a/r_min (A1)"))


class MaterialContact(BaseModel):
    model_config = _STRICT
    restitution: num(0, 1, lo_open=True, meaning="coefficient of restitution (A4)")
    friction: num(0, 10, meaning="particle-particle friction coefficient (A5)")
    wall_friction: num(0, 10, meaning="particle-wall friction coefficient (A5)")


_E = num(1e8, 1e13, unit="Pa", meaning="Young's modulus", hints=((1e9, "GPa"), (1e6, "MPa"), (1e3, "kPa")))
_NU = num(0, 0.5, hi_open=True, meaning="Poisson's ratio")
_DENSITY = num(100, 1e5, unit="kg/m^3", meaning="theoretical density", hints=((1e3, "g/cm^3"),))


class WallType(BaseModel):
    model_config = _STRICT
    id: _field(TYPE_ID)
    kind: Literal["wall"]
    E: _E
    nu: _NU
    density: _DENSITY


_SINTER = {   # material key -> (LIGGGHTS property, unit, meaning, likely unit slips)
    "Omega": ("sinterAtomicVolume", "m^3", "mean atomic volume", ((1e-30, "A^3"), (1e-27, "nm^3"))),
    "D0": ("sinterDiffusionPrefactor", "m^2/s", "grain boundary diffusion prefactor D0gb", ((1e-4, "cm^2/s"),)),
    "dH": ("sinterActivationEnthalpy", "J/mol", "activation enthalpy of grain boundary diffusion", ((1e3, "kJ/mol"),)),
    "delta": ("sinterBoundaryWidth", "m", "grain boundary width", ((1e-9, "nm"),)),
    "gamma": ("sinterSurfaceEnergy", "J/m^2", "surface energy", ((1e-3, "mJ/m^2"),)),
    "psi": ("sinterDihedralAngle", "deg", "dihedral angle", ()),
    "Tact": ("sinterActivationTemperature", "K", "activation temperature", ()),
    "drive": ("sinterDrivingForce", "-", "Eq. (11) driving force on/off", ()),
}
SINTER_SPECS = {k: Num.pair_constant(p, u, m, h) for k, (p, u, m, h) in _SINTER.items()}
_S = {k: _field(s) for k, s in SINTER_SPECS.items()}


class ParticleType(BaseModel):
    model_config = _STRICT
    id: _field(TYPE_ID)
    kind: Literal["particle"] = "particle"
    E: _E
    nu: _NU
    density: _DENSITY
    expansion: num(0, 1e-3, unit="1/K", meaning="linear thermal expansion coefficient", hints=((1e-6, "1e-6/K"),))
    Omega: _S["Omega"]
    D0: _S["D0"]
    dH: _S["dH"]
    delta: _S["delta"]
    gamma: _S["gamma"]
    psi: _S["psi"]
    Tact: _S["Tact"]
    drive: _S["drive"]


class PairEntry(BaseModel):
    model_config = _STRICT
    Omega: _S["Omega"] | None = None
    D0: _S["D0"] | None = None
    dH: _S["dH"] | None = None
    delta: _S["delta"] | None = None
    gamma: _S["gamma"] | None = None
    psi: _S["psi"] | None = None
    Tact: _S["Tact"] | None = None
    drive: _S["drive"] | None = None
    restitution: MaterialContact.model_fields["restitution"].annotation | None = None
    friction: MaterialContact.model_fields["friction"].annotation | None = None


# --- dataset descriptions (loop/dataset.py) ------------------------------------------------------
def _list_of(spec: Num, what: str):
    def is_list(value):
        if not isinstance(value, list):
            raise ValueError(f"must be a list of {what}, got {show(value)}")
        return value
    return Annotated[list[_field(spec)], BeforeValidator(is_list)]


GREEN_DENSITY = Num(0.3, 0.95, hi_open=True, meaning="a relative density", hints=((1e-2, "percent"),))


class DatasetTable(BaseModel):
    model_config = _STRICT
    name: Text
    source: Text
    material: Text
    types: _list_of(TYPE_ID, f"integers {TYPE_ID.expected} (particle types)")
    diameters_um: _list_of(DIAMETER_UM, f"numbers {DIAMETER_UM.expected}")
    volume_fractions: _list_of(Num(0, 1, lo_open=True), "numbers in (0, 1]") | None = None
    green_density: _field(GREEN_DENSITY) | None = None
    noise: num(0, 0.1, lo_open=True, meaning="1-sigma of a point in relative density",
               hints=((1e-2, "percent"),)) | None = None
    kind: Literal["digitised", "dilatometer", "model"]
    data_dir: Text = "."
    uncertainty: dict[str, num(0, 1e30, lo_open=True, meaning="a declared 1-sigma")] = {}


class DilatometerTable(BaseModel):
    model_config = _STRICT
    L0_mm: num(0, 1e3, lo_open=True, unit="mm", meaning="initial specimen length", hints=((1e3, "m"),))
    alpha_per_K: num(-1e-3, 1e-3, unit="1/K", hints=((1e-6, "1e-6/K"),)) = 0.0
    baseline: Text | None = None


class Segment(BaseModel):
    model_config = _STRICT
    to_C: _field(TEMPERATURE_C) | None = None
    rate_K_per_min: _field(RATE_K_PER_MIN) | None = None
    hold_min: num(0, 1e6, lo_open=True, unit="min", hints=((1 / 60, "s"),)) | None = None
    pressure_MPa: _field(PRESSURE_MPA) | None = None


class ProgramTable(BaseModel):
    """The furnace program of one curve: a ramp, a hold, segments or a measured record."""
    model_config = _STRICT
    T_start_C: _field(TEMPERATURE_C) | None = None
    T_end_C: _field(TEMPERATURE_C) | None = None
    rate_K_per_min: _field(RATE_K_PER_MIN) | None = None
    hold_min: num(0, 1e6, unit="min", hints=((1 / 60, "s"),)) | None = None
    pressure_MPa: _field(PRESSURE_MPA) | None = None
    segments: list[Segment] | None = None
    program: Literal["measured"] | None = None
    program_tolerance_K: num(0, 100, lo_open=True, unit="K") | None = None


class ProgramFile(ProgramTable):
    """A program file (``liggghts-sinter predict --program``): a program, its record's CSV."""
    file: Text | None = None


class CurveTable(ProgramTable):
    file: Text
    label: Text | None = None
    green_density: _field(GREEN_DENSITY) | None = None
    dilatometer: DilatometerTable | None = None
    max_points: num(3, 1e7, integer=True) | None = None


# --- batch-queue clusters of the loop's DEM stage (loop/runner.py, docs/cluster.md) ---------------
def _pattern(regex: str, expected: str):
    import re

    def check(value):
        value = _text(value)
        if not re.fullmatch(regex, value.strip()):
            raise ValueError(f"must be {expected}")
        return value.strip()
    return Annotated[str, BeforeValidator(check)]


def _texts(value):
    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        raise ValueError("must be a list of texts in quotes")
    return value


Texts = Annotated[list[str], BeforeValidator(_texts)]


class ClusterTable(BaseModel):
    model_config = _STRICT
    kind: Literal["slurm", "pbs"]
    cores: num(1, 4096, integer=True, meaning="cores of one batch job")
    memory: _pattern(r"\d+(\.\d+)?\s*[kKMGT]i?B", 'a size such as "16GB" or "4 GiB"')
    walltime: _pattern(r"(\d+-)?\d+:\d\d:\d\d", 'a time limit "HH:MM:SS" (Slurm also "D-HH:MM:SS")')
    jobs: num(1, 10000, integer=True, meaning="batch jobs to scale to")
    processes: num(1, 4096, integer=True, meaning="Dask worker processes per job") = 1
    queue: Text | None = None
    account: Text | None = None
    job_extra_directives: Texts = []
    job_script_prologue: Texts = []
    interface: Text | None = None
    local_directory: Text | None = None
    log_directory: Text | None = None
    python: Text | None = None


# --- CSV columns ------------------------------------------------------------------------------
#: measured densification curves (readers/measured.py): column -> spec
MEASURED = {"temperature_C": TEMPERATURE_C, "relative_density": RELATIVE_DENSITY,
            "time_s": Num(unit="s"), "time_min": Num(unit="min"), "pressure_MPa": PRESSURE_MPA,
            "relative_density_err": Num(0, 1, hints=((1e-2, "percent"),))}
#: size files (readers/sizes.py, specimen --size-file)
SIZES = {"id": Num(1, 1e15, integer=True), "type": TYPE_ID, "diameter_um": DIAMETER_UM}


def column_values(path, column: str, texts, spec: Num) -> np.ndarray:
    """The values of one CSV column (a Series of texts indexed by line) as floats; ValueError
    (a :class:`~liggghts_sinter.readers.common.ReadError`) naming the file, the line, the column,
    the value and what was expected."""
    from .readers.common import ReadError
    out = np.empty(len(texts))
    for i, (line, text) in enumerate(texts.items()):
        t = str(text).strip()
        try:
            x = float(t)
        except ValueError:
            hint = " (a decimal comma? write a point)" if "," in t else ""
            raise ReadError(path, line, f"{column} is not a number: {t!r}{hint} (expected {spec.expected})") from None
        if not spec.ok(x):
            raise ReadError(path, line, f"{column} {t} {spec.problem(x)}")
        out[i] = x
    return out


# --- TOML files ---------------------------------------------------------------------------------
DATA_SUFFIXES = (".csv", ".tsv", ".txt", ".dat")     # data files, given where a description belongs


def read_toml(path, what: str, hint: str = "") -> dict:
    """A TOML file the user wrote (a UTF-8 byte-order mark dropped); ValueError naming the file for
    a folder, a missing, unreadable, binary or invalid file; ``hint``: how to write one, added when
    a data file (:data:`DATA_SUFFIXES`) is given instead."""
    import tomllib
    from pathlib import Path
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a folder; give the {what} (a .toml file)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (binary or not UTF-8): give the {what}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        if path.suffix.lower() in DATA_SUFFIXES:
            raise ValueError(f"{path}: a data file, not the {what} (a .toml file)" + (f": {hint}" if hint else "")) from None
        raise ValueError(f"{path}: not valid TOML: {exc}") from None


# --- messages ----------------------------------------------------------------------------------
def show(value) -> str:
    """A value as the user typed it (floats shortest, texts quoted)."""
    if isinstance(value, float):
        r, g = repr(value), f"{value:g}"
        return r if len(r) <= 8 or not math.isfinite(value) or float(g) != value else g
    return repr(value)


def _key_text(loc) -> str:
    return "".join(f" #{x + 1}" if isinstance(x, int) else (f".{x}" if i else str(x)) for i, x in enumerate(loc))


def validate(path, where: str, model: type[BaseModel], table, meanings: dict | None = None) -> dict:
    """``table`` (a TOML table) checked against ``model``: the given keys with their values
    converted, or ValueError ``PATH: WHERE KEY = VALUE PROBLEM`` of the first problem."""
    if not isinstance(table, dict):
        raise ValueError(f"{path}: {where} must be a table of keys, got {table!r}")
    try:
        obj = model.model_validate(table)
    except ValidationError as exc:
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")   # a misspelt key first:
        raise ValueError(f"{path}: {where} {_message(errors[0], model, meanings or {})}") from None  # it is the missing one
    return obj.model_dump(exclude_unset=True)


def _message(err: dict, model, meanings: dict) -> str:
    loc, kind = err["loc"], err["type"]
    key = _key_text(loc)
    if kind == "missing":
        meaning = meanings.get(loc[-1])
        return f"missing key {loc[-1]!r}" + (f" ({meaning})" if meaning else "")
    if kind == "extra_forbidden":
        fields = model.model_fields
        for part in loc[:-1]:       # a nested table: its own keys
            if isinstance(part, str) and part in fields:
                ann = fields[part].annotation
                sub = next((a for a in getattr(ann, "__args__", (ann,)) if isinstance(a, type) and issubclass(a, BaseModel)), None)
                if sub is None:
                    sub = next((b for a in getattr(ann, "__args__", ()) for b in getattr(a, "__args__", ())
                                if isinstance(b, type) and issubclass(b, BaseModel)), None)
                fields = sub.model_fields if sub else fields
        where = _key_text(loc[:-1])
        return (f"{where}: " if where else "") + f"unknown key {loc[-1]!r} (known: {', '.join(fields)})"
    value = err.get("input")
    if kind == "value_error":
        msg = str(err["msg"]).removeprefix("Value error, ")
        if msg.startswith("must be a list"):
            return f"{key} {msg} (e.g. {key} = [{show(value)}])"
        return f"{key} = {show(value)} {msg}"
    if kind == "literal_error":
        return f"{key} = {show(value)}: must be {err['ctx']['expected']}"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return f"{key} = {show(value)}: must be a table, e.g. {loc[-1]} = {{...}}"
    if kind == "list_type":
        return f"{key} must be a list of tables, got {show(value)}"
    return f"{key} = {show(value)}: {err['msg']}"
