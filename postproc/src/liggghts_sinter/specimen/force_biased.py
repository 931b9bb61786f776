"""Dense random packing of polydisperse spheres in a periodic box by the force-biased algorithm
(Jodrey & Tory 1985; Moscinski & Bargiel 1989; Bezrukov, Bargiel & Stoyan 2002; as in Baranau &
Tallarek's PackingGeneration): the jammed specimen of A32 (A77) in seconds, not a long LIGGGHTS run.

The algorithm runs in the plugin's kernel library (``src_plugin/packing/force_biased_packing.h``,
:mod:`liggghts_sinter.kernel_library`): outer spheres s_out r_i, pushed apart by their overlaps and
relaxed by FIRE, shrink until they meet the inner ones s_in r_i, s_in the largest factor without
overlap. This module checks the input, makes the random start and measures the result afresh
(overlaps by a KD-tree search). :func:`write_packed_specimen` writes the generator's files from
it: a specimen without overlaps, so force-free as it is.
"""
from __future__ import annotations

import ctypes
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ..kernel_library import STAGE_CALLBACK, kernel_library
from .data_file import write_data, write_dump

__all__ = ["PHI_START", "CONTRACTION", "FORCE_TOLERANCE", "MEET_TOLERANCE", "MAX_ITERATIONS",
           "force_biased_packing", "largest_overlaps", "write_packed_specimen"]

PHI_START = 0.85        # outer packing fraction at the start: above the jam of sphere mixtures like Table 1's
CONTRACTION = 0.9       # s_out shrinks by this x the mean relative overlap per relaxed stage
FORCE_TOLERANCE = 0.02  # relaxed: r.m.s. net force on touching spheres / mean contact force
MEET_TOLERANCE = 1e-4   # jammed: (s_out - s_in) / s_in below this
MAX_ITERATIONS = 100_000
SIZE_CLASSES = 6        # radius classes (factor 2 apart) searched pairwise: a broad mixture in few trees


def _box(box_lengths) -> np.ndarray:
    L = np.broadcast_to(np.asarray(box_lengths, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(L)) or np.any(L <= 0):
        raise ValueError(f"box lengths must be positive and finite, got {L.tolist()}")
    return L


def _wrap(x, L):
    x = np.mod(x, L)
    x[x >= L] = 0.0             # mod of a tiny negative can round to L
    return x


def _pairs_within(x, r, L, scale: float, skin: float):
    """Pairs (i, j, shift) with |x_j - x_i + shift| < scale (r_i + r_j) + skin, the shift the periodic
    image (of the unwrapped x) at the search. One cKDTree per radius class, searched class by class,
    so that small spheres are not searched at the largest pair's distance."""
    xw = _wrap(x, L)
    cls = np.minimum(np.floor(np.log2(r / r.min())).astype(int), SIZE_CLASSES - 1)
    groups = [g for g in (np.flatnonzero(cls == c) for c in range(cls.max() + 1)) if len(g)]
    trees = [cKDTree(xw[g], boxsize=L) for g in groups]
    rmax = [r[g].max() for g in groups]
    found_i, found_j = [], []
    for a, ga in enumerate(groups):
        for b in range(a, len(groups)):
            cut = scale * (rmax[a] + rmax[b]) + skin
            if a == b:
                p = trees[a].query_pairs(cut, output_type="ndarray")
                found_i.append(ga[p[:, 0]]), found_j.append(ga[p[:, 1]])
            else:
                m = trees[a].sparse_distance_matrix(trees[b], cut, output_type="ndarray")
                found_i.append(ga[m["i"]]), found_j.append(groups[b][m["j"]])
    i, j = np.concatenate(found_i), np.concatenate(found_j)
    dx = xw[j] - xw[i]
    image = -L * np.rint(dx / L)
    keep = np.linalg.norm(dx + image, axis=1) < scale * (r[i] + r[j]) + skin
    i, j, image = i[keep], j[keep], image[keep]
    return i, j, image + (xw[j] - x[j]) - (xw[i] - x[i])


def largest_overlaps(positions, radii, box_lengths) -> np.ndarray:
    """Per pair that overlaps (periodic minimum image), its overlap / the smaller radius; empty if none."""
    x, r = np.asarray(positions, dtype=float), np.asarray(radii, dtype=float)
    i, j, shift = _pairs_within(x, r, _box(box_lengths), 1.0, 0.0)
    d = np.linalg.norm(x[j] - x[i] + shift, axis=1)
    return (r[i] + r[j] - d) / np.minimum(r[i], r[j])


def _check_input(radii, L, positions, phi_start):
    r = np.asarray(radii, dtype=float)
    if r.ndim != 1 or len(r) < 2:
        raise ValueError(f"radii: need a 1-d array of at least 2 radii, got shape {r.shape}")
    if not np.all(np.isfinite(r)) or np.any(r <= 0):
        bad = np.flatnonzero(~(np.isfinite(r) & (r > 0)))
        raise ValueError(f"radii must be positive and finite: radius {r[bad[0]]!r} at index {bad[0]}")
    if positions is not None:
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (len(r), 3) or not np.all(np.isfinite(positions)):
            raise ValueError(f"positions: need finite ({len(r)}, 3), got shape {positions.shape}")
    if not 0 < phi_start < 1:
        raise ValueError(f"phi_start {phi_start} must be in (0, 1)")
    s = (phi_start * np.prod(L) / np.sum(4 / 3 * np.pi * r ** 3)) ** (1 / 3)
    top = np.sort(r)[-2:].sum()
    if s * top >= L.min() / 2:
        raise ValueError(f"the two largest radii ({top:.4g} together) at the starting packing fraction {phi_start} "
                         f"reach half the shortest box length {L.min():.4g}: more spheres or a lower phi_start")
    return r, positions, s


def force_biased_packing(radii, box_lengths, seed: int = 1, max_iterations: int = MAX_ITERATIONS,
                         tolerance: float = MEET_TOLERANCE, positions=None, phi_start: float = PHI_START,
                         contraction: float = CONTRACTION, force_tolerance: float = FORCE_TOLERANCE, progress=None):
    """Jam spheres of ``radii`` (their proportions kept) in the periodic box ``box_lengths`` (edge or 3).

    Start: ``positions`` or uniform random ones (``seed``), outer packing fraction ``phi_start``
    (raised by 2 % while the outer spheres relax apart before the first contraction: the start
    was below the jam). Jammed: (s_out - s_in) / s_in < ``tolerance``. Returns (positions in
    [0, L), scale, info): the spheres of radius scale * radii do not overlap (scale = s_in). info:
    packing_fraction (at scale), packing_fraction_outer, jammed, stopped ("jammed" or
    "max_iterations"), iterations, stages, neighbour_builds, max_overlap (largest overlap / smaller
    radius by a fresh search at scale, 0 if none), time_s. Deterministic for a seed. ``progress``:
    called after each stage with dict(stage, iterations, phi_outer, phi_inner, residual).
    """
    t0 = time.perf_counter()
    L = _box(box_lengths)
    r, positions, s_out = _check_input(radii, L, positions, phi_start)
    if max_iterations < 1 or tolerance <= 0 or not 0 < contraction < 2 or force_tolerance <= 0:
        raise ValueError(f"max_iterations {max_iterations} >= 1, tolerance {tolerance} > 0, contraction "
                         f"{contraction} in (0, 2) and force_tolerance {force_tolerance} > 0 required")
    n, unit = len(r), float(np.median(r))
    r, L = r / unit, L / unit             # median radius 1: the FIRE and list constants are in it
    rng = np.random.default_rng(seed)
    x = positions / unit if positions is not None else rng.uniform(0.0, 1.0, (n, 3)) * L
    x = np.ascontiguousarray(_wrap(x, L))
    phi_nominal = np.sum(4 / 3 * np.pi * r ** 3) / np.prod(L)

    def report(stage, iterations, s_o, s_i, residual):
        progress(dict(stage=stage, iterations=iterations, phi_outer=phi_nominal * s_o ** 3,
                      phi_inner=phi_nominal * s_i ** 3, residual=residual))

    callback = STAGE_CALLBACK(report) if progress is not None else STAGE_CALLBACK()
    state = np.zeros(6)
    msg = ctypes.create_string_buffer(512)
    pd_ = ctypes.POINTER(ctypes.c_double)
    r = np.ascontiguousarray(r)
    rc = kernel_library().sinter_packing_force_biased(
        n, x.ctypes.data_as(pd_), r.ctypes.data_as(pd_), np.ascontiguousarray(L).ctypes.data_as(pd_), s_out,
        int(max_iterations), tolerance, contraction, force_tolerance, callback, state.ctypes.data_as(pd_), msg,
        len(msg))
    if rc != 0:
        raise ValueError(f"force-biased packing: {msg.value.decode()}")
    s_out, s_in, jammed, it, stages, builds = state
    x = _wrap(x, L)
    over = largest_overlaps(x, r * s_in, L)
    info = dict(packing_fraction=float(phi_nominal * s_in ** 3), packing_fraction_outer=float(phi_nominal * s_out ** 3),
                jammed=bool(jammed), stopped="jammed" if jammed else "max_iterations", iterations=int(it),
                stages=int(stages), neighbour_builds=int(builds),
                max_overlap=float(max(over.max(), 0.0)) if len(over) else 0.0,
                tolerance=tolerance, time_s=time.perf_counter() - t0)
    return x * unit, float(s_in), info


def write_packed_specimen(out_dir, sizes, box, positions, densities, ntypes: int = 3, mass_scale: float = 1.0,
                          seed: int = 1, gap: float = 0.01, **packing) -> dict:
    """The jammed specimen of ``sizes`` (id, type, diameter_um) by :func:`force_biased_packing`
    from ``positions`` in ``box`` (edge or 3 lengths, e.g. make_loose's): the box is scaled by
    1 / scale, so the particles keep their sizes. Writes out_dir/packed.{data,dump} and the same as
    dense.{data,dump}, the specimen the cycle reads (a dense.restart of an earlier run is removed:
    it is another specimen). ``densities``: {type: density} [kg/m^3]; ``packing``: further
    arguments of force_biased_packing. Returns its info with box (lengths [m]), scale and
    coordination_by_type (contacts within ``gap`` (r_i + r_j) per particle of each type)."""
    out = Path(out_dir)
    d = sizes.diameter_um.to_numpy() * 1e-6
    types = sizes.type.to_numpy()
    x, scale, info = force_biased_packing(d / 2, box, seed=seed, positions=positions, **packing)
    L = np.broadcast_to(np.asarray(box, dtype=float), (3,)) / scale
    x = _wrap(x / scale, L)
    bounds = [(0.0, float(v)) for v in L]
    rho = np.array([densities[t] for t in types], dtype=float)
    mass = np.pi / 6 * d ** 3 * rho * mass_scale
    title = (f"liggghts-sinter specimen: force-biased packing, jammed at {info['packing_fraction']:.4f}" if info["jammed"]
             else f"liggghts-sinter specimen: force-biased packing NOT jammed ({info['stopped']})")
    for stem in ("packed", "dense"):
        write_data(out / f"{stem}.data", bounds, x, d, types, rho, ntypes=ntypes, mass_scale=mass_scale, title=title)
    atoms = pd.DataFrame({"type": types, "x": x[:, 0], "y": x[:, 1], "z": x[:, 2], "radius": d / 2, "mass": mass})
    write_dump(out / "packed.dump", 0, bounds, atoms)
    shutil.copyfile(out / "packed.dump", out / "dense.dump")
    (out / "dense.restart").unlink(missing_ok=True)
    i, j, _ = _pairs_within(x, d / 2, L, 1.0 + gap, 0.0)
    z = np.bincount(np.concatenate([i, j]), minlength=len(d))
    info.update(box=L.tolist(), scale=float(scale), contact_gap=gap,
                coordination_by_type={int(t): float(z[types == t].mean()) for t in np.unique(types)})
    return info
