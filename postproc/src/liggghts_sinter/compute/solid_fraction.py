"""The solid fraction: the volume fraction of the union of (overlapping) spheres in a periodic
orthogonal box, by a Monte-Carlo estimate with its standard error.

Eq. (15)'s relative density sums the spheres' volumes, so the volume of every overlap is counted
twice and it can pass 1; the union's volume fraction cannot. For a fully solid union it is the
relative density of the specimen.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["SolidFraction", "DEFAULT_POINTS", "box_lengths", "union_volume_fraction"]

#: sample points: the binomial standard error sqrt(f(1-f)/n) is <= 1e-3 for any f (worst f = 1/2)
DEFAULT_POINTS = 1 << 18


class SolidFraction(NamedTuple):
    fraction: float     #: estimated union volume / box volume
    stderr: float       #: binomial standard error of the estimate, sqrt(f (1 - f) / n)
    n_points: int       #: number of independent uniform sample points


def box_lengths(box) -> tuple[np.ndarray, np.ndarray]:
    """(lo, lengths) of an orthogonal box: a reader's box dict (xlo, xhi, ...; not triclinic),
    a (3, 2) array of (lo, hi), or 3 edge lengths (lo = 0)."""
    if isinstance(box, dict):
        if box.get("triclinic") or any(box.get(t, 0.0) for t in ("xy", "xz", "yz")):
            raise ValueError("solid fraction: the box must be orthogonal (got a triclinic box)")
        b = np.array([[box[a + "lo"], box[a + "hi"]] for a in "xyz"], dtype=float)
    else:
        b = np.asarray(box, dtype=float)
        if b.shape == (3,):
            b = np.column_stack([np.zeros(3), b])
        elif b.shape != (3, 2):
            raise ValueError(f"solid fraction: box must be 3 lengths or (3, 2) bounds, got shape {b.shape}")
    if not np.all(np.isfinite(b)):
        raise ValueError("solid fraction: the box bounds must be finite")
    lengths = b[:, 1] - b[:, 0]
    if not np.all(lengths > 0):
        raise ValueError(f"solid fraction: the box edge lengths must be positive, got {lengths.tolist()}")
    return b[:, 0], lengths


def union_volume_fraction(positions, radii, box, n_points: int = DEFAULT_POINTS, seed: int = 0) -> SolidFraction:
    """Volume fraction of the union of the spheres (``positions`` (N, 3), ``radii`` (N,)) in the
    periodic orthogonal ``box`` (see :func:`box_lengths`): the share of ``n_points`` uniform
    random points (deterministic for ``seed``) that lie inside any sphere, with its binomial
    standard error. ValueError on non-finite input, negative radii, a non-positive box or a sphere
    wider than half the box (its periodic images would overlap itself)."""
    pos = np.asarray(positions, dtype=float)
    r = np.asarray(radii, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"solid fraction: positions must have shape (N, 3), got {pos.shape}")
    if r.shape != (len(pos),):
        raise ValueError(f"solid fraction: radii must have shape ({len(pos)},), got {r.shape}")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(r))):
        raise ValueError("solid fraction: positions and radii must be finite")
    if np.any(r < 0):
        raise ValueError("solid fraction: radii must not be negative")
    n = int(n_points)
    if n < 1:
        raise ValueError(f"solid fraction: n_points must be >= 1, got {n_points}")
    lo, L = box_lengths(box)
    if len(r) and r.max() > 0.5 * L.min():
        # the periodic tree finds only the nearest image of a centre; a larger sphere would miss points
        raise ValueError(f"solid fraction: a radius {r.max():g} exceeds half the shortest box edge {L.min():g}")
    rng = np.random.default_rng(seed)
    # independent uniform points, so the count of hits is binomial and its error bar is exact
    pts = rng.random((n, 3)) * L
    pts[pts >= L] = 0.0               # the product can round up to L, outside the periodic tree
    inside = np.zeros(n, dtype=bool)
    if len(r):
        # the tree over the points (not the centres): each sphere asks once for the points within
        # its own radius, so polydisperse radii need no search up to the largest one
        tree = cKDTree(pts, boxsize=L)
        c = np.mod(pos - lo, L)
        c[c >= L] = 0.0                 # mod of a tiny negative value can round up to L
        for hits in tree.query_ball_point(c, r, return_sorted=False):
            inside[hits] = True
    f = float(inside.mean())
    return SolidFraction(f, math.sqrt(f * (1.0 - f) / n), n)
