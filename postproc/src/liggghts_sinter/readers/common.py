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

__all__ = ["UNITS", "ReadError", "TruncatedWarning", "require_columns", "steps_text", "read_csv_text"]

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


def read_csv_text(path, what: str, required) -> pd.DataFrame:
    """A CSV the user wrote, every cell as text (a UTF-8 byte-order mark dropped, cells stripped,
    blank lines skipped, the frame's index the 1-based line of each row); ReadError naming the
    file (and line) for a folder, an empty, binary or unreadable file, a delimiter other than the
    comma, a row with another number of fields than the header, and ``required`` columns missing."""
    import csv
    if os.path.isdir(path):
        raise ReadError(path, None, f"is a folder, not a {what}")
    try:
        with open(path, encoding="utf-8-sig", newline="") as f:
            text = f.read()
    except FileNotFoundError:
        raise ReadError(path, None, f"no such {what}") from None
    except UnicodeDecodeError:
        raise ReadError(path, None, f"not a text file (binary or not UTF-8): give a {what}") from None
    except OSError as exc:
        raise ReadError(path, None, f"cannot read {what}: {exc.strerror or exc}") from None
    if "\x00" in text:
        raise ReadError(path, None, f"not a text file (binary): give a {what}")
    rows = [(n, [c.strip() for c in r]) for n, r in enumerate(csv.reader(text.splitlines()), 1) if any(c.strip() for c in r)]
    if not rows:
        raise ReadError(path, 1, f"{what} is empty (no header)")
    (_, header), body = rows[0], rows[1:]
    missing = [c for c in required if c not in header]
    if missing and len(header) == 1:
        sep = next((s for s in (";", "\t", "|") if s in header[0]), None)
        if sep is not None:
            raise ReadError(path, 1, f"the header {header[0]!r} is split by {sep!r}: separate the columns "
                                     f"by commas (decimal points, not commas), e.g. {','.join(required)}")
    if missing:
        raise ReadError(path, 1, f"missing column(s) {', '.join(missing)}; available: {', '.join(header)}")
    for n, r in body:
        if len(r) != len(header):
            raise ReadError(path, n, f"{len(r)} fields, the header has {len(header)}"
                                     + (" (a decimal comma? write 0.6, not 0,6)" if len(r) > len(header) else ""))
    return pd.DataFrame([r for _, r in body], columns=header, index=[n for n, _ in body], dtype=str)
