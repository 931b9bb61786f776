"""What every reader shares: the error and warning types, the column check, SI units.

Malformed input raises :class:`ReadError`, whose message names the file and the 1-based line.
A file cut short (a crashed run) is read up to its last complete block or frame, and a
:class:`TruncatedWarning` says what was dropped. Units in ``df.attrs["units"]`` assume
LIGGGHTS ``units si``.
"""
from __future__ import annotations

import os
from collections.abc import Iterable

import pandas as pd

__all__ = ["UNITS", "ReadError", "TruncatedWarning", "require_columns", "steps_text"]

#: SI units of common column names (thermo keywords and dump attributes).
UNITS: dict[str, str] = {
    "Step": "1", "Atoms": "1", "Time": "s", "Dt": "s",
    "KinEng": "J", "Volume": "m^3",
    "x": "m", "y": "m", "z": "m", "xu": "m", "yu": "m", "zu": "m",
    "radius": "m", "diameter": "m",
    "vx": "m/s", "vy": "m/s", "vz": "m/s",
    "fx": "N", "fy": "N", "fz": "N",
    "omegax": "rad/s", "omegay": "rad/s", "omegaz": "rad/s",
    "tqx": "N m", "tqy": "N m", "tqz": "N m",
    "mass": "kg", "density": "kg/m^3",
}


class ReadError(ValueError):
    """Malformed or unusable input file; the message names file, line and problem."""

    def __init__(self, path, line: int | None, message: str):
        super().__init__(path, line, message)
        self.path, self.line, self.message = str(path), line, message

    def __str__(self) -> str:
        where = self.path if self.line is None else f"{self.path}, line {self.line}"
        return f"{where}: {self.message}"


class TruncatedWarning(UserWarning):
    """The file ends inside a thermo block or dump frame; the complete part was returned."""


def require_columns(df: pd.DataFrame, names: Iterable[str], source, line: int | None = None) -> None:
    """Raise :class:`ReadError` (naming ``source``) if any of ``names`` is not a column of ``df``."""
    missing = [n for n in names if n not in df.columns]
    if missing:
        raise ReadError(source, line, f"missing column(s) {', '.join(missing)}; "
                                      f"available: {', '.join(map(str, df.columns))}")


def with_units(df: pd.DataFrame) -> pd.DataFrame:
    df.attrs["units"] = {c: UNITS[c] for c in df.columns if c in UNITS}
    return df


def check_file(path) -> str:
    """Return ``path`` as str; raise FileNotFoundError / ReadError for a missing or empty file."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such file: {path}")
    if os.path.getsize(path) == 0:
        raise ReadError(path, 1, "file is empty")
    return path


def steps_text(steps) -> str:
    """Timesteps for a message: all of them, or the first four and the last three."""
    steps = list(steps)
    if len(steps) > 8:
        return ", ".join(map(str, steps[:4])) + ", ..., " + ", ".join(map(str, steps[-3:]))
    return ", ".join(map(str, steps)) or "none"
