"""Packing of the specimen (Nosewicz et al., Materials 2019, Sec. 3.1): the loose random packing,
and the measures of a dense one: contacts, fabric (isotropy), ceramic uniformity.

:func:`loose_packing` places the spheres without overlap in a periodic cube (random sequential
addition, largest first) at a low packing fraction; after the LIGGGHTS compaction
(:mod:`.generator`), :func:`analyse_specimen` checks the result for isotropy
(:func:`fabric_anisotropy`) and a uniform distribution of the ceramic phase
(:func:`ceramic_uniformity`), the two requirements named in Section 3.1.
Lengths in metres.
"""
from __future__ import annotations

import numpy as np

from ..readers import read_dump_last

__all__ = ["CONTACT_GAP", "FABRIC_MIN", "DISPERSION_MAX", "BAND_SIGMAS", "loose_packing", "contact_pairs",
           "fabric_anisotropy", "ceramic_uniformity", "random_mixture_spread", "analyse_specimen"]

CONTACT_GAP = 0.01      # contact: gap < CONTACT_GAP (r_i + r_j), see analyse_specimen
FABRIC_MIN = 0.8        # isotropy requirement of Sec. 3.1: fabric eigenvalue ratio
DISPERSION_MAX = 1.5    # uniformity: cell std <= this x the ideal random mixture's std
BAND_SIGMAS = 3.0       # uniformity: every cell within mean +- this x the random mixture's std


def loose_packing(diameters_m, phi: float = 0.3, rng: np.random.Generator | None = None,
                  max_attempts: int = 20000, aspect: float = 1.0) -> tuple[float, np.ndarray]:
    """Random sequential addition of non-overlapping spheres in a periodic cube (``aspect`` 1) or a
    box of lengths (L, L, aspect L) (box_safety.pressed_aspect: it ends cubic when pressed, A26).

    The cube's edge L gives packing fraction ``phi``: L^3 = sum(pi d^3 / 6) / phi. Spheres are
    placed largest first at uniform random positions, rejected if they overlap (minimum image)
    a placed sphere; a grid of cells (about the median diameter wide), in which every placed
    sphere is registered in all cells its bounding box touches, limits the overlap checks.
    Returns (L, positions in [0, L)^3 in the input order; with an aspect, L = the 3 lengths). The
    placement is blind to the phase, which gives a random mixture.
    """
    d = np.asarray(diameters_m, dtype=float)
    rng = rng if rng is not None else np.random.default_rng()
    L = (np.sum(np.pi * d ** 3 / 6) / (phi * aspect)) ** (1 / 3) * np.array([1.0, 1.0, aspect])
    if d.max() >= L.min() / 2:
        raise ValueError(f"largest diameter {d.max():.3g} m is not below half the box edge {L.min():.3g} m: "
                         "use more particles or a lower phi")
    nc = np.maximum(1, np.minimum((L / np.median(d)).astype(int), 64))
    cell = L / nc
    grid: dict[tuple, list] = {}
    pos = np.zeros((len(d), 3))
    r = d / 2

    def cells(x, rad):
        lo, hi = np.floor((x - rad) / cell).astype(int), np.floor((x + rad) / cell).astype(int)
        rx, ry, rz = (np.unique(np.arange(a, b + 1) % n) for a, b, n in zip(lo, hi, nc))
        return [(i, j, k) for i in rx for j in ry for k in rz]

    for i in np.argsort(-d, kind="stable"):
        for _ in range(max_attempts):
            x = rng.uniform(0, L)
            cs = cells(x, r[i])
            near = {j for c in cs for j in grid.get(c, ())}
            if near:
                idx = np.fromiter(near, dtype=int)
                dx = pos[idx] - x
                dx -= L * np.round(dx / L)
                if np.any(np.einsum("ij,ij->i", dx, dx) < (r[idx] + r[i]) ** 2):
                    continue
            pos[i] = x
            for c in cs:
                grid.setdefault(c, []).append(i)
            break
        else:
            raise RuntimeError(f"could not place sphere {i} (d = {d[i]:.3g} m) in {max_attempts} attempts "
                               f"at phi = {phi}: lower phi")
    return (float(L[0]) if aspect == 1.0 else L), pos


def _box(box) -> tuple[np.ndarray, np.ndarray]:
    """(lo, lengths) of a box given as edge L (cube from 0), 3 lengths (from 0) or 3 (lo, hi)."""
    b = np.asarray(box, dtype=float)
    if b.ndim == 0:
        return np.zeros(3), np.full(3, float(b))
    if b.shape == (3,):
        return np.zeros(3), b
    return b[:, 0], b[:, 1] - b[:, 0]


def contact_pairs(positions, radii, box, gap: float = 0.0):
    """Pairs (i, j) of spheres closer than r_i + r_j + gap * (r_i + r_j) with periodic minimum
    image in a periodic ``box`` (edge, 3 lengths or 3 (lo, hi)); returns (pairs, unit normals i->j)."""
    from scipy.spatial import cKDTree
    lo, L = _box(box)
    x = np.mod(np.asarray(positions, dtype=float) - lo, L)
    x[x >= L] = 0.0
    r = np.asarray(radii, dtype=float)
    pairs = cKDTree(x, boxsize=L).query_pairs(2 * r.max() * (1 + gap), output_type="ndarray")
    if len(pairs) == 0:
        return pairs.reshape(0, 2), np.zeros((0, 3))
    dx = x[pairs[:, 1]] - x[pairs[:, 0]]
    dx -= L * np.round(dx / L)
    dist = np.linalg.norm(dx, axis=1)
    keep = dist < (r[pairs[:, 0]] + r[pairs[:, 1]]) * (1 + gap)
    return pairs[keep], dx[keep] / dist[keep, None]


def fabric_anisotropy(contact_normals) -> float:
    """Smallest / largest eigenvalue of the fabric tensor F = 1/N sum n (x) n (1 = isotropic)."""
    n = np.asarray(contact_normals, dtype=float)
    if len(n) == 0:
        return float("nan")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    w = np.linalg.eigvalsh(n.T @ n / len(n))
    return float(w[0] / w[-1])


def ceramic_uniformity(positions, volumes, is_ceramic, box, ncell: int = 3) -> dict:
    """Ceramic volume fraction in each of ncell^3 equal sub-cells of the periodic box (a
    particle's volume goes to the cell of its centre): dict with ``fractions`` (ncell^3, NaN
    for an empty cell), ``min``, ``max``, ``std`` and the whole-specimen ``mean``.
    ``box``: edge L (cube from 0), 3 lengths, or ((xlo, xhi), (ylo, yhi), (zlo, zhi))."""
    x = np.asarray(positions, dtype=float)
    lo, L = _box(box)
    idx = np.floor(np.mod(x - lo, L) / L * ncell).astype(int) % ncell
    flat = np.ravel_multi_index(idx.T, (ncell,) * 3)
    v = np.asarray(volumes, dtype=float)
    cer = np.asarray(is_ceramic, dtype=bool)
    tot = np.bincount(flat, weights=v, minlength=ncell ** 3)
    c = np.bincount(flat, weights=v * cer, minlength=ncell ** 3)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(tot > 0, c / tot, np.nan)
    return dict(fractions=f, min=float(np.nanmin(f)), max=float(np.nanmax(f)), std=float(np.nanstd(f)),
                mean=float(v[cer].sum() / v.sum()))


def random_mixture_spread(volumes, is_ceramic, ncell: int = 3, repeats: int = 200, seed: int = 0) -> float:
    """Std of the per-cell ceramic fraction expected for an ideal random mixture of these
    particles (centres independently uniform over the ncell^3 cells; Monte Carlo)."""
    rng = np.random.default_rng(seed)
    v, cer = np.asarray(volumes, float), np.asarray(is_ceramic, bool)
    s = []
    for _ in range(repeats):
        flat = rng.integers(0, ncell ** 3, len(v))
        tot = np.bincount(flat, weights=v, minlength=ncell ** 3)
        f = np.bincount(flat, weights=v * cer, minlength=ncell ** 3)[tot > 0] / tot[tot > 0]
        s.append(f.std())
    return float(np.mean(s))


def analyse_specimen(dump_path, box=None, ncell: int = 3, ceramic_type: int = 2, gap: float = CONTACT_GAP) -> dict:
    """Checks of Sec. 3.1 on the final dump (id type x y z radius) of in.generate.

    ``box``: ((xlo, xhi), ...) of the periodic box, e.g. :func:`read_data_box` of dense.data;
    the dump's BOX BOUNDS (LIGGGHTS writes them with "%g", 6 digits) are only the fallback:
    their rounding (~1e-6 L) shifts every pair across the boundary by ~1e-10 m.

    Contacts: pairs closer than (r_i + r_j)(1 + gap), periodic minimum image. Frictionless
    compaction of this broad mixture jams only near phi ~ 0.72, so a relaxed specimen at
    phi = 0.6 has almost no overlapping pairs left (``overlaps``); its contact network is
    taken as the near-contacts within ``gap`` (default 1 % of r_i + r_j).
    ``isotropic``: fabric ratio (:func:`fabric_anisotropy`) >= FABRIC_MIN.
    ``uniform``: the ceramic volume fraction per sub-cell (ncell^3, volume by centre) is no
    more dispersed than an ideal random mixture of the same particles allows: cell std <=
    DISPERSION_MAX x the random-mixture std, and every cell within the specimen's ceramic
    fraction +- BAND_SIGMAS x that std (the band). For the full Table 1 specimen at ncell = 3
    the random-mixture std is ~0.065: one 18 um NiAl particle holds ~45 % of a sub-cell's
    solid volume, so a band like +-0.05 around 0.20 is not attainable by any random mixture.
    """
    step, dbox, atoms = read_dump_last(dump_path)
    lo, L = _box(box if box is not None else [(dbox[a + "lo"], dbox[a + "hi"]) for a in "xyz"])
    x = atoms[["x", "y", "z"]].to_numpy() - lo
    r = atoms.radius.to_numpy()
    vol = 4 / 3 * np.pi * r ** 3
    pairs, normals = contact_pairs(x, r, L, gap=gap)
    overlaps, overlap_normals = contact_pairs(x, r, L)
    cer = atoms.type.to_numpy() == ceramic_type
    uni = ceramic_uniformity(x, vol, cer, L, ncell)
    spread = random_mixture_spread(vol, cer, ncell)
    fabric = fabric_anisotropy(normals)
    dev = float(np.nanmax(np.abs(uni["fractions"] - uni["mean"])))
    return dict(step=int(step), atoms=len(atoms), box=L.tolist(), packing_fraction=float(vol.sum() / np.prod(L)),
                contact_gap=gap, contacts=len(pairs), coordination=2 * len(pairs) / len(atoms),
                overlaps=len(overlaps), fabric_ratio=fabric, fabric_ratio_overlaps=fabric_anisotropy(overlap_normals),
                fabric_min=FABRIC_MIN, isotropic=bool(fabric >= FABRIC_MIN),
                ncell=ncell, ceramic_fraction=uni["mean"], cell_fraction_min=uni["min"],
                cell_fraction_max=uni["max"], cell_fraction_std=uni["std"], cell_max_deviation=dev,
                random_mixture_std=spread, band=BAND_SIGMAS * spread,
                uniform=bool(uni["std"] <= DISPERSION_MAX * spread and dev <= BAND_SIGMAS * spread),
                cell_fractions=[float(f) for f in uni["fractions"]])
