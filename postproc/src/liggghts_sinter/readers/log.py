"""Thermo output of a LIGGGHTS/LAMMPS log file (``log.lammps``, ``log.liggghts``)."""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from .common import ReadError, TruncatedWarning, check_file, with_units

__all__ = ["read_log", "read_thermo", "THERMO_INT_COLUMNS"]

#: thermo keywords that LAMMPS prints as integers
THERMO_INT_COLUMNS = ("Step", "Atoms", "Elapsed", "Elaplong", "Nbuild", "Ndanger")



def read_log(path) -> list[pd.DataFrame]:
    """Read the thermo blocks of a LIGGGHTS/LAMMPS log file, one DataFrame per ``run``.

    A block starts at a line whose first word is ``Step`` (the column names) and ends at
    ``Loop time of ...``. Lines inside a block that are not numeric rows of the header's
    width (WARNING, INFO, ...) are skipped. If the file ends inside a block, that block is
    returned with its complete rows and a :class:`TruncatedWarning` is emitted.
    """
    path = check_file(path)
    blocks: list[tuple[list[str], list[list[float]]]] = []
    cur = None  # (columns, rows) of the open block
    cur_start = 0
    lineno, line, last_row_line = 0, "", 0
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            tokens = line.split()
            if not tokens:
                continue
            if tokens[0] == "Step":
                if cur is not None:
                    warnings.warn(f"{path}: thermo block starting at line {cur_start} has no "
                                  f"'Loop time' line before the next header at line {lineno}",
                                  TruncatedWarning, stacklevel=2)
                    blocks.append(cur)
                cur, cur_start = (tokens, []), lineno
            elif cur is not None and line.startswith("Loop time of"):
                blocks.append(cur)
                cur = None
            elif cur is not None and len(tokens) == len(cur[0]):
                try:
                    cur[1].append([float(t) for t in tokens])
                    last_row_line = lineno
                except ValueError:
                    pass
    if cur is not None:
        if last_row_line == lineno and not line.endswith("\n"):
            cur[1].pop()  # the final line was cut: its last number may be partial
        blocks.append(cur)
        warnings.warn(f"{path}: last thermo block (run {len(blocks) - 1}, header at line "
                      f"{cur_start}) is incomplete: no 'Loop time' line; returning its "
                      f"{len(cur[1])} complete row(s)", TruncatedWarning, stacklevel=2)
    if not blocks:
        raise ReadError(path, None, f"no thermo block (no line starting with 'Step') "
                                    f"in {lineno} line(s)")
    return [_thermo_frame(cols, rows) for cols, rows in blocks]


def _thermo_frame(columns: list[str], rows: list[list[float]]) -> pd.DataFrame:
    data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    df = pd.DataFrame(data, columns=columns)
    for c in THERMO_INT_COLUMNS:
        if c in df.columns and np.all(np.mod(df[c].to_numpy(), 1) == 0):
            df[c] = df[c].astype(np.int64)
    return with_units(df)


def read_thermo(path) -> pd.DataFrame:
    """All thermo blocks of a log file in one DataFrame, with an int column ``run`` (0-based).

    Rows are all kept (LAMMPS repeats the boundary step as last row of run k and first row
    of run k+1; ``run`` tells them apart). Columns missing in a block are NaN.
    """
    blocks = read_log(path)
    parts = [b.assign(run=i) for i, b in enumerate(blocks)]
    parts = [p for p in parts if len(p)] or parts
    df = pd.concat(parts, ignore_index=True)
    df.insert(0, "run", df.pop("run").astype(np.int64))
    return with_units(df)


