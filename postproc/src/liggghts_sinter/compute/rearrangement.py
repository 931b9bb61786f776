"""Rearrangement between two snapshots of a periodic orthogonal box: the particles' displacement
beyond the box's affine deformation, and the contacts kept, made and lost.

A specimen that densifies only by the necks' approach deforms affinely with its box; what moves
beyond that (sliding, rolling, particles pushed into pores) densifies without neck growth.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .solid_fraction import box_lengths

__all__ = ["non_affine_displacement", "ContactTurnover", "contact_turnover"]


def non_affine_displacement(x0, x1, box0, box1) -> np.ndarray:
    """Per particle, x1 minus the affine image of x0 (its fractional coordinates in box1), the
    common drift removed, by the minimum image (displacements below half a box edge)."""
    lo0, L0 = box_lengths(box0)
    lo1, L1 = box_lengths(box1)
    x0, x1 = np.asarray(x0, dtype=float), np.asarray(x1, dtype=float)
    if x0.shape != x1.shape or x0.ndim != 2 or x0.shape[1] != 3:
        raise ValueError(f"non-affine displacement: positions must be two (n, 3) arrays, got {x0.shape} and {x1.shape}")
    d = x1 - (lo1 + (x0 - lo0) * (L1 / L0))
    d -= L1 * np.round(d / L1)
    return d - d.mean(axis=0)


class ContactTurnover(NamedTuple):
    kept: int       #: pairs in contact in both snapshots
    made: int       #: pairs in contact only in the second
    lost: int       #: pairs in contact only in the first


def contact_turnover(pairs0, pairs1) -> ContactTurnover:
    """Contacts kept, made and lost between two snapshots, from (id1, id2) pairs in any order."""
    def norm(pairs):
        a = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        return set(map(tuple, np.sort(a, axis=1).tolist()))
    s0, s1 = norm(pairs0), norm(pairs1)
    return ContactTurnover(len(s0 & s1), len(s1 - s0), len(s0 - s1))
