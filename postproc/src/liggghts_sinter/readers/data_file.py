"""LAMMPS data files (``read_data`` format), as written by the specimen generator."""
from __future__ import annotations

import numpy as np

from .common import ReadError, check_file

__all__ = ["read_data_box"]


def read_data_box(path) -> np.ndarray:
    """((xlo, xhi), (ylo, yhi), (zlo, zhi)) from the header of a LAMMPS data file."""
    path = check_file(path)
    box = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if len(w) >= 4 and w[2] in ("xlo", "ylo", "zlo"):
                box[w[2][0]] = (float(w[0]), float(w[1]))
            if w[:1] in (["Atoms"], ["Masses"]):
                break
    missing = [a for a in "xyz" if a not in box]
    if missing:
        raise ReadError(path, None, f"no '{missing[0]}lo {missing[0]}hi' line in the header")
    return np.array([box[a] for a in "xyz"])
