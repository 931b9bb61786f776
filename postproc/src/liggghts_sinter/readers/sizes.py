"""Particle sizes: measured diameters (one per line) and the generator's ``sizes.csv``."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .common import ReadError, require_columns

__all__ = ["read_diameters", "read_sizes_csv", "SIZES_COLUMNS"]

#: columns of sizes.csv (written by the specimen generator)
SIZES_COLUMNS = ["id", "type", "diameter_um"]


def read_diameters(path) -> np.ndarray:
    """Measured diameters [um] from a text file, one per line ('#' comments allowed)."""
    d = np.atleast_1d(np.loadtxt(path, comments="#", dtype=float))
    if d.ndim != 1 or len(d) == 0 or not np.all(d > 0):
        raise ValueError(f"{path}: expected one positive diameter [um] per line")
    return d


def read_sizes_csv(path) -> pd.DataFrame:
    """A sizes table (at least the columns ``type`` and ``diameter_um``, e.g. sizes.csv)."""
    try:
        sizes = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ReadError(path, None, f"cannot read sizes CSV: {exc}") from None
    require_columns(sizes, SIZES_COLUMNS[1:], path)
    values = sizes[SIZES_COLUMNS[1:]].apply(pd.to_numeric, errors="coerce")
    bad = ~(np.isfinite(values).all(axis=1) & (values["diameter_um"] > 0))
    if bad.any():                   # a short or non-numeric row (a cut-off or mixed-up file)
        raise ReadError(path, int(np.flatnonzero(bad.to_numpy())[0]) + 2,
                        "expected a type and a diameter_um > 0 in every row")
    with open(path, "rb") as f:     # written whole, the file ends with a newline
        f.seek(-1, 2)
        if f.read(1) != b"\n":
            raise ReadError(path, len(sizes) + 1, "the last row has no end of line: the file is cut off")
    return sizes
