"""Particle sizes: measured diameters (one per line) and the generator's ``sizes.csv``."""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from .common import ReadError, read_csv_text

__all__ = ["read_diameters", "read_sizes_csv", "SIZES_COLUMNS"]

#: columns of sizes.csv (written by the specimen generator)
SIZES_COLUMNS = ["id", "type", "diameter_um"]


def read_diameters(path) -> np.ndarray:
    """Measured diameters [um] from a text file, one per line ('#' comments allowed); ReadError
    naming the file and line of a value that is not a diameter (schema.DIAMETER_UM)."""
    from .. import schema
    if os.path.isdir(path):
        raise ReadError(path, None, "is a folder, not a file of diameters [um] (one per line)")
    try:
        with open(path, encoding="utf-8-sig") as f:
            lines = f.read().splitlines()
    except FileNotFoundError:
        raise ReadError(path, None, "no such file of diameters [um]") from None
    except (UnicodeDecodeError, OSError):
        raise ReadError(path, None, "not a text file: expected one diameter [um] per line") from None
    texts = pd.Series({n: line.split("#", 1)[0].strip() for n, line in enumerate(lines, 1)
                       if line.split("#", 1)[0].strip()}, dtype=str)
    if texts.empty:
        raise ReadError(path, None, "no diameters: expected one diameter [um] per line")
    return schema.column_values(path, "diameter_um", texts, schema.DIAMETER_UM)


def read_sizes_csv(path) -> pd.DataFrame:
    """A sizes table (at least the columns ``type`` and ``diameter_um``, e.g. sizes.csv), each row
    checked by the schema (schema.SIZES); ReadError naming the file and the line."""
    from .. import schema
    raw = read_csv_text(path, "sizes CSV", SIZES_COLUMNS[1:])
    if raw.empty:
        raise ReadError(path, 2, "sizes CSV has a header but no rows")
    sizes = pd.DataFrame({c: schema.column_values(path, c, raw[c], schema.SIZES[c]) if c in schema.SIZES
                          else pd.to_numeric(raw[c], errors="coerce").to_numpy() for c in raw.columns})
    for c in sizes.columns.drop("diameter_um"):    # whole numbers (type, id) as integers, as pandas reads them
        if np.isfinite(sizes[c]).all() and (sizes[c] == sizes[c].round()).all():
            sizes[c] = sizes[c].astype(np.int64)
    with open(path, "rb") as f:     # written whole, the file ends with a newline
        f.seek(-1, 2)
        if f.read(1) not in (b"\n", b"\r"):
            raise ReadError(path, int(raw.index[-1]), "the last row has no end of line: the file is cut off")
    return sizes
