"""DEM specimen of NiAl - 20 vol% Al2O3 powder (Nosewicz et al., Materials 2019, Section 3.1).

The paper builds its specimen in two stages: loose particles, randomly distributed in space
with the real powder's size distributions (Table 1), are compacted dynamically by a prescribed
contraction of the boundaries. Here:

1. :func:`generate_sizes` draws the diameters of each phase from a lognormal distribution
   truncated to the phase's [min, max], whose parameters are solved so that the *truncated*
   distribution has the Table 1 mean and standard deviation (:func:`fit_truncated_lognormal`),
   or takes measured diameters from a file; the whole draw is repeated until the volume split
   of the phases (sum of d^3) matches the target (80/20) within a tolerance. (Table 1's
   statistics themselves imply ~80.8/19.2 for truncated lognormals, and their mixture column,
   mean 3.01 / std 1.80, is reproduced without being imposed.)
2. :func:`loose_packing` places the spheres without overlap in a periodic cube (random
   sequential addition, largest first) at a low packing fraction.
3. ``examples/specimen/in.generate`` (LIGGGHTS) contracts the periodic box isotropically to the
   target packing fraction and relaxes it; :func:`analyse_specimen` checks the result for
   isotropy (:func:`fabric_anisotropy`) and a uniform distribution of the ceramic phase
   (:func:`ceramic_uniformity`), the two requirements named in Section 3.1.
   :func:`generate` runs the whole procedure (CLI: ``liggghts-sinter generate``).

Declared assumption: the sizes of Table 1 are particle *diameters* in micrometres.
All functions take lengths in metres unless the name says ``_um``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize
from scipy.special import ndtr, ndtri

from . import box_safety

# Table 1 (sizes: diameters in um), densities of Table 2 [kg/m^3], E and nu as in
# examples/materials/nial_al2o3.in (only used for the time step).
TABLE1_PHASES = (
    dict(type=1, name="NiAl", density=5910.0, E=183e9, nu=0.34, volume_fraction=0.80,
         mean=3.97, std=2.50, min=1.50, max=18.61, count=1751),
    dict(type=2, name="Al2O3", density=3970.0, E=404e9, nu=0.232, volume_fraction=0.20,
         mean=2.48, std=0.89, min=1.25, max=5.88, count=3201),
)
TABLE1_MIXTURE = dict(mean=3.01, std=1.80, min=1.25, max=18.61, count=4952)
STATS_TOL = 0.03        # realised mean/std vs target, relative
VOLUME_TOL = 0.01       # realised volume fraction vs target, absolute (0.80 +- 0.01)


# --- sizes -----------------------------------------------------------------------------------

def _lognormal_moments(mu: float, sigma: float, lo: float, hi: float) -> tuple[float, float]:
    """Mean and std of exp(N(mu, sigma^2)) truncated to [lo, hi]."""
    a, b = (math.log(lo) - mu) / sigma, (math.log(hi) - mu) / sigma
    z = ndtr(b) - ndtr(a)
    m1 = math.exp(mu + sigma ** 2 / 2) * (ndtr(b - sigma) - ndtr(a - sigma)) / z
    m2 = math.exp(2 * mu + 2 * sigma ** 2) * (ndtr(b - 2 * sigma) - ndtr(a - 2 * sigma)) / z
    return m1, math.sqrt(max(m2 - m1 * m1, 0.0))


def fit_truncated_lognormal(mean: float, std: float, lo: float, hi: float) -> tuple[float, float]:
    """(mu, sigma) of the lognormal whose truncation to [lo, hi] has the given mean and std."""
    if not 0 < lo < mean < hi or std <= 0:
        raise ValueError(f"need 0 < min < mean < max and std > 0 (got {lo}, {mean}, {hi}, {std})")
    s0 = math.sqrt(math.log1p((std / mean) ** 2))

    def residual(p):
        m, s = _lognormal_moments(p[0], math.exp(p[1]), lo, hi)
        return [m / mean - 1, s / std - 1]

    sol = optimize.least_squares(residual, [math.log(mean) - s0 ** 2 / 2, math.log(s0)],
                                 xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if max(abs(r) for r in sol.fun) > 1e-8:
        raise ValueError(f"no truncated lognormal on [{lo}, {hi}] has mean {mean} and std {std} "
                         f"(best: mean/std off by {sol.fun[0]:+.2%}, {sol.fun[1]:+.2%})")
    return float(sol.x[0]), float(math.exp(sol.x[1]))


def sample_sizes(mean: float, std: float, dmin: float, dmax: float, n: int,
                 rng: np.random.Generator, correct: bool = True) -> np.ndarray:
    """n diameters from the truncated lognormal with (realised, after truncation) mean and std.

    Table 1 sizes are taken to be particle diameters (declared assumption). With ``correct``
    the sample is finally mapped by ln d -> c + k ln d (clipped to [dmin, dmax]), with c, k
    solved so the sample mean and std equal the targets: a small correction (k ~ 1 +- 1/sqrt(n))
    that removes the sampling error of the two statistics Table 1 reports.
    """
    mu, sigma = fit_truncated_lognormal(mean, std, dmin, dmax)
    a, b = (math.log(dmin) - mu) / sigma, (math.log(dmax) - mu) / sigma
    d = np.clip(np.exp(mu + sigma * ndtri(rng.uniform(ndtr(a), ndtr(b), n))), dmin, dmax)
    if not correct or n < 3:
        return d
    x = np.log(d)
    xm = x.mean()

    def mapped(p):
        return np.clip(np.exp(xm + p[0] + p[1] * (x - xm)), dmin, dmax)

    def residual(p):
        y = mapped(p)
        return [y.mean() / mean - 1, y.std(ddof=1) / std - 1]

    sol = optimize.least_squares(residual, [0.0, 1.0], bounds=([-1, 0.2], [1, 5]), xtol=1e-12)
    return mapped(sol.x) if max(map(abs, sol.fun)) < max(map(abs, residual([0.0, 1.0]))) else d


def read_sizes(path) -> np.ndarray:
    """Measured diameters [um] from a text file, one per line ('#' comments allowed)."""
    d = np.atleast_1d(np.loadtxt(path, comments="#", dtype=float))
    if d.ndim != 1 or len(d) == 0 or not np.all(d > 0):
        raise ValueError(f"{path}: expected one positive diameter [um] per line")
    return d


def scaled_count(count: int, scale: float) -> int:
    """round(scale * count), at least 1 (reduced specimens for fast runs)."""
    return max(1, int(math.floor(scale * count + 0.5)))


def generate_sizes(phases=TABLE1_PHASES, scale: float = 1.0, seed: int = 1,
                   stats_tol: float = STATS_TOL, volume_tol: float = VOLUME_TOL,
                   max_tries: int = 2000) -> pd.DataFrame:
    """Particle diameters of all phases: DataFrame (id, type, phase, diameter_um).

    ``phases``: dicts with ``type``, ``name``, ``density`` and either ``mean, std, min, max,
    count`` (Table 1 statistics, diameters in um) or ``file`` (measured diameters, one per
    line; with ``scale`` < 1 a random subset is used). ``count`` is multiplied by ``scale``
    (rounded, >= 1). If every phase has a ``volume_fraction`` target, the draw is repeated
    (same generator, so the result depends on ``seed`` only) until each phase's share of
    sum(d^3) is within ``volume_tol`` (absolute) of it and the realised mean/std of the
    statistical phases are within ``stats_tol`` (relative); RuntimeError after ``max_tries``.
    """
    rng = np.random.default_rng(seed)
    measured = {i: read_sizes(p["file"]) for i, p in enumerate(phases) if "file" in p}
    random = scale < 1 or len(measured) < len(phases)
    check_vf = all("volume_fraction" in p for p in phases)
    last = None
    for _ in range(max_tries if random else 1):
        parts = []
        for i, p in enumerate(phases):
            if i in measured:
                d = measured[i]
                if scale < 1:
                    d = np.sort(rng.choice(d, scaled_count(len(d), scale), replace=False))
            else:
                d = sample_sizes(p["mean"], p["std"], p["min"], p["max"], scaled_count(p["count"], scale), rng)
            parts.append(d)
        errors = [max(abs(d.mean() / p["mean"] - 1), abs(d.std(ddof=1) / p["std"] - 1) if len(d) > 1 else 0)
                  for d, p in zip(parts, phases) if "mean" in p and "file" not in p]
        v = np.array([np.sum(d ** 3) for d in parts])
        vf_err = max(abs(v / v.sum() - [p["volume_fraction"] for p in phases])) if check_vf else 0.0
        if max(errors, default=0.0) <= stats_tol and vf_err <= volume_tol:
            break
        last = (max(errors, default=0.0), vf_err)
    else:
        raise RuntimeError(f"no size sample within tolerance after {max_tries if random else 1} tries "
                           f"(last: stats off by {last[0]:.2%}, volume fraction off by {last[1]:.3f}); "
                           "check the phase targets or relax stats_tol / volume_tol")
    types = np.concatenate([np.full(len(d), p["type"]) for d, p in zip(parts, phases)])
    names = np.concatenate([np.full(len(d), p["name"], dtype=object) for d, p in zip(parts, phases)])
    d = np.concatenate(parts)
    return pd.DataFrame({"id": np.arange(1, len(d) + 1), "type": types, "phase": names, "diameter_um": d})


def size_statistics(df: pd.DataFrame, phases=TABLE1_PHASES, scale: float = 1.0) -> pd.DataFrame:
    """Table 1 style statistics per phase and for the mixture [um] with volume fractions.

    ``df`` has columns ``type`` and ``diameter_um``. Rows: phase names and ``mixture``;
    columns mean, std (ddof=1), min, max, count, volume_fraction (share of sum d^3), and the
    targets (``*_target``: the phase's statistics, count times ``scale``; the Table 1 mixture
    row when ``phases`` are Table 1's; NaN where none)."""
    names = {p["type"]: p["name"] for p in phases}
    total = np.sum(df.diameter_um.to_numpy() ** 3)
    rows, targets = {}, {}
    for name, g in [(names.get(t, f"type {t}"), g) for t, g in df.groupby("type")] + [("mixture", df)]:
        d = g.diameter_um.to_numpy()
        rows[name] = dict(mean=d.mean(), std=d.std(ddof=1) if len(d) > 1 else 0.0, min=d.min(),
                          max=d.max(), count=len(d), volume_fraction=np.sum(d ** 3) / total)
    for p in phases:
        targets[p["name"]] = {k: p[k] for k in ("mean", "std", "min", "max", "volume_fraction") if k in p}
        if "count" in p:
            targets[p["name"]]["count"] = scaled_count(p["count"], scale)
    if [dict(p) for p in phases] == [dict(p) for p in TABLE1_PHASES]:
        targets["mixture"] = dict(TABLE1_MIXTURE, volume_fraction=1.0,
                                  count=sum(scaled_count(p["count"], scale) for p in phases))
    out = pd.DataFrame(rows).T
    for col in ("mean", "std", "min", "max", "count", "volume_fraction"):
        out[col + "_target"] = [targets.get(n, {}).get(col, np.nan) for n in out.index]
    out["count"] = out["count"].astype(int)
    return out


def format_statistics(stats: pd.DataFrame) -> str:
    """The size_statistics table as text: realised value (target) per phase and quantity."""
    cols = ("mean", "std", "min", "max", "count", "volume_fraction")
    lines = [f"{'[um]':<9}" + "".join(f"{c:>20}" for c in cols)]
    for name, row in stats.iterrows():
        cells = []
        for c in cols:
            t = row[c + "_target"]
            v = f"{row[c]:.0f}" if c == "count" else f"{row[c]:.4f}"
            cells.append(v + ("" if pd.isna(t) else f" ({t:.4g})"))
        lines.append(f"{name:<9}" + "".join(f"{x:>20}" for x in cells))
    return "\n".join(lines)


# --- loose packing -----------------------------------------------------------------------------

def loose_packing(diameters_m, types=None, phi: float = 0.3, rng: np.random.Generator | None = None,
                  max_attempts: int = 20000, aspect: float = 1.0) -> tuple[float, np.ndarray]:
    """Random sequential addition of non-overlapping spheres in a periodic cube (``aspect`` 1) or a
    box of lengths (L, L, aspect L) (box_safety.pressed_aspect: ends cubic when pressed, A28).

    The cube's edge L gives packing fraction ``phi``: L^3 = sum(pi d^3 / 6) / phi. Spheres are
    placed largest first at uniform random positions, rejected if they overlap (minimum image)
    a placed sphere; a grid of cells (about the median diameter wide), in which every placed
    sphere is registered in all cells its bounding box touches, limits the overlap checks.
    Returns (L, positions in [0, L)^3 in the input order; with an aspect, L = the 3 lengths).
    ``types`` is unused (the placement is blind to the phase, giving a random mixture) and
    accepted for symmetry with write_data.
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


# --- LIGGGHTS data file ------------------------------------------------------------------------

def write_data(path, box, positions, diameters, types, densities, ntypes: int = 3,
               mass_scale: float = 1.0, title: str = "liggghts-sinter specimen") -> None:
    """Write a data file for ``atom_style granular`` (``read_data``).

    Atoms lines: ``atom-ID atom-type diameter density x y z`` (SI). ``box``: edge L of the
    cube [0, L]^3 or ((xlo, xhi), (ylo, yhi), (zlo, zhi)). ``densities``: per atom, or a
    {type: density} mapping [kg/m^3]. ``mass_scale`` multiplies every density (time/mass
    scaling: the time step may grow by sqrt(mass_scale); quasi-static results keep their
    meaning while inertia stays small). ``ntypes`` = 3: 1 NiAl, 2 Al2O3, 3 walls (none here).
    """
    pos = np.asarray(positions, dtype=float)
    diameters, types = np.asarray(diameters, dtype=float), np.asarray(types, dtype=int)
    if isinstance(densities, dict):
        rho = np.array([densities[t] for t in types], dtype=float)
    else:
        rho = np.broadcast_to(np.asarray(densities, dtype=float), types.shape)
    bounds = [(0.0, float(box))] * 3 if np.ndim(box) == 0 else [tuple(map(float, b)) for b in box]
    if types.min() < 1 or types.max() > ntypes:
        raise ValueError(f"atom types must be in 1..{ntypes}")
    lines = [f"{title}", "", f"{len(pos)} atoms", f"{ntypes} atom types", ""]
    lines += [f"{lo:.17g} {hi:.17g} {a}lo {a}hi" for (lo, hi), a in zip(bounds, "xyz")]
    lines += ["", "Atoms", ""]
    lines += [f"{i + 1} {t} {dd:.17g} {rr * mass_scale:.17g} {x:.17g} {y:.17g} {z:.17g}"
              for i, (t, dd, rr, (x, y, z)) in enumerate(zip(types, diameters, rho, pos))]
    Path(path).write_text("\n".join(lines) + "\n")


def rayleigh_time(diameter: float, density: float, E: float, nu: float) -> float:
    """Rayleigh wave time pi r sqrt(rho/G) / (0.1631 nu + 0.8766) of a sphere [s]."""
    G = E / (2 * (1 + nu))
    return math.pi * diameter / 2 * math.sqrt(density / G) / (0.1631 * nu + 0.8766)


def time_step(df: pd.DataFrame, phases=TABLE1_PHASES, mass_scale: float = 1.0, fraction: float = 0.15) -> float:
    """``fraction`` of the smallest Rayleigh time over the particles of df (per phase's smallest)."""
    by_type = {p["type"]: p for p in phases}
    return fraction * min(rayleigh_time(g.diameter_um.min() * 1e-6, by_type[t]["density"] * mass_scale,
                                        by_type[t]["E"], by_type[t]["nu"]) for t, g in df.groupby("type"))


# --- checks of the dense specimen --------------------------------------------------------------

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


# --- the whole procedure -----------------------------------------------------------------------

REPO = Path(__file__).resolve().parents[3]     # postproc/src/postproc/ -> repository (editable install)
GENERATE_SCRIPT = REPO / "examples" / "specimen" / "in.generate"
MATERIAL_FILE = REPO / "examples" / "materials" / "nial_al2o3.in"
DAMPING_STEPS = 200     # m(mean diameter) / gamma in time steps (fix viscous), see in.generate
VTOL = 1e-4             # relaxation: r.m.s. velocity [m/s] at mass_scale 1 (/ sqrt(mass_scale))
CONTACT_GAP = 0.01      # contact: gap < CONTACT_GAP (r_i + r_j), see analyse_specimen
FABRIC_MIN = 0.8        # isotropy requirement of Sec. 3.1: fabric eigenvalue ratio
DISPERSION_MAX = 1.5    # uniformity: cell std <= this x the ideal random mixture's std
BAND_SIGMAS = 3.0       # uniformity: every cell within mean +- this x the random mixture's std


def make_loose(out_dir, phases=TABLE1_PHASES, scale: float = 1.0, seed: int = 1, phi_loose: float = 0.3,
               mass_scale: float = 1.0, phi: float = 0.60, rho_max: float = box_safety.RHO_MAX) -> dict:
    """Sizes + loose packing: writes out_dir/loose.data and out_dir/sizes.csv (id, type,
    diameter_um). Returns dict(sizes, box, positions, dt, gamma, vtol, safety): the time step (0.15 x
    the smallest Rayleigh time), fix viscous coefficient (DAMPING_STEPS rule), relaxation
    tolerance for in.generate, and box_safety.report (box shape, caps). The specimen cannot outgrow
    its box pressed to ``rho_max`` (box_safety.safe_specimen; ValueError naming the smallest safe scale)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    safe = box_safety.safe_specimen(lambda ph, s: generate_sizes(ph, scale=s, seed=seed), phases, scale, phi,
                                    rho_max, seed)
    sizes = safe["sizes"]
    d = sizes.diameter_um.to_numpy() * 1e-6
    rng = np.random.default_rng([seed, 1])          # placement: own stream, still seed-determined
    L, pos = loose_packing(d, sizes.type.to_numpy(), phi_loose, rng, aspect=safe["check"]["aspect"])
    rho = {p["type"]: p["density"] for p in phases}
    write_data(out / "loose.data", [(0.0, float(v)) for v in np.broadcast_to(L, 3)], pos, d, sizes.type.to_numpy(),
               rho, mass_scale=mass_scale)
    sizes[["id", "type", "diameter_um"]].to_csv(out / "sizes.csv", index=False)
    dt = time_step(sizes, phases, mass_scale)
    rho_mean = np.average([rho[t] for t in sizes.type], weights=d ** 3) * mass_scale
    gamma = rho_mean * np.pi / 6 * d.mean() ** 3 / (DAMPING_STEPS * dt)
    return dict(sizes=sizes, box=L, positions=pos, dt=dt, gamma=gamma, vtol=VTOL / math.sqrt(mass_scale),
                safety=box_safety.report(safe))


def run_generate(out_dir, phi: float = 0.60, nprocs: int = 1, variables: dict | None = None,
                 timeout: float | None = None):
    """Run examples/specimen/in.generate on out_dir/loose.data (LIGGGHTS binary from env
    LIGGGHTS_BIN, default build/bin/liggghts; mpirun if nprocs > 1); writes
    out_dir/dense.{restart,data,dump} and out_dir/log.liggghts. ``variables``: further -var
    values (dt, gamma, vtol, ncompact, ...). Returns the subprocess result; RuntimeError if
    the run fails."""
    import os
    import shutil
    import subprocess
    out = Path(out_dir).resolve()
    binary = os.environ.get("LIGGGHTS_BIN", str(REPO / "build" / "bin" / "liggghts"))
    v = {"data": out / "loose.data", "out": out / "dense", "phi": phi, "matfile": MATERIAL_FILE}
    v.update(variables or {})
    cmd = [binary, "-in", str(GENERATE_SCRIPT), "-log", str(out / "log.liggghts"), "-echo", "none"]
    for k, x in v.items():
        cmd += ["-var", k, str(x)]
    if nprocs > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "-np", str(nprocs)] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    proc = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True, errors="replace",
                          timeout=timeout)
    text = proc.stdout + proc.stderr
    if proc.returncode != 0 or any(line.startswith("ERROR") for line in text.splitlines()):
        raise RuntimeError(f"LIGGGHTS failed (exit {proc.returncode}) in {out}:\n" + "\n".join(text.splitlines()[-20:]))
    return proc


def read_data_box(path) -> np.ndarray:
    """((xlo, xhi), (ylo, yhi), (zlo, zhi)) from the header of a LAMMPS data file."""
    box = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if len(w) >= 4 and w[2] in ("xlo", "ylo", "zlo"):
                box[w[2][0]] = (float(w[0]), float(w[1]))
            if w[:1] in (["Atoms"], ["Masses"]):
                break
    return np.array([box[a] for a in "xyz"])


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
    from .readers import read_dump_last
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


def generate(out_dir, phases=TABLE1_PHASES, scale: float = 1.0, seed: int = 1, phi_loose: float = 0.3,
             phi: float = 0.60, mass_scale: float = 1.0, compact: bool = True, nprocs: int = 1,
             ncell: int = 3, gap: float = CONTACT_GAP, variables: dict | None = None, log=print,
             rho_max: float = box_safety.RHO_MAX) -> dict:
    """The procedure of Sec. 3.1: sizes and loose packing (:func:`make_loose`), then with
    ``compact`` the LIGGGHTS compaction (:func:`run_generate`) and :func:`analyse_specimen`.
    Writes out_dir/checks.json and returns its content (statistics, timings, checks, ``ok``, and
    ``periodic_images``: box shape and caps that keep it larger than its largest particles when
    pressed to ``rho_max``, A27-A29)."""
    import json
    import time
    out = Path(out_dir)
    t0 = time.perf_counter()
    loose = make_loose(out, phases, scale, seed, phi_loose, mass_scale, phi, rho_max)
    stats = size_statistics(loose["sizes"], phases, scale)
    res = dict(scale=scale, seed=seed, phi_loose=phi_loose, phi=phi, mass_scale=mass_scale,
               particles=len(loose["sizes"]), dt=loose["dt"], gamma=loose["gamma"], vtol=loose["vtol"],
               statistics=json.loads(stats.to_json(orient="index")), time_loose_s=time.perf_counter() - t0,
               periodic_images=loose["safety"])
    log(f"{out / 'loose.data'}: {len(loose['sizes'])} particles, box "
        f"{' x '.join(f'{v * 1e6:.2f}' for v in np.broadcast_to(loose['box'], 3))} um, phi {phi_loose}")
    log(format_statistics(stats))
    log(box_safety.format_report(loose["safety"]))
    ok = True
    if compact:
        t1 = time.perf_counter()
        rho = {p["type"]: p["density"] for p in TABLE1_PHASES}    # a pure powder has one of them
        rho.update({p["type"]: p["density"] for p in phases})
        v = dict(dt=loose["dt"], gamma=loose["gamma"], vtol=loose["vtol"], rho1=rho[1], rho2=rho[2],
                 **(variables or {}))
        proc = run_generate(out, phi, nprocs, v)
        res["time_compact_s"] = time.perf_counter() - t1
        res["relaxed"] = "WARNING: not relaxed" not in proc.stdout
        checks = analyse_specimen(out / "dense.dump", read_data_box(out / "dense.data"), ncell=ncell, gap=gap)
        res.update(checks)
        res["atoms_lost"] = len(loose["sizes"]) - checks["atoms"]
        ok = (res["relaxed"] and res["isotropic"] and res["uniform"] and res["atoms_lost"] == 0
              and abs(checks["packing_fraction"] - phi) <= 0.02)
        log(f"compaction ({nprocs} rank(s)): {res['time_compact_s']:.1f} s, relaxed: {res['relaxed']}, "
            f"packing fraction {checks['packing_fraction']:.4f} (target {phi}), atoms lost {res['atoms_lost']}")
        log(f"isotropy: fabric ratio {checks['fabric_ratio']:.3f} over {checks['contacts']} contacts "
            f"(gap < {gap:g} (ri+rj); coordination {checks['coordination']:.2f}; {checks['overlaps']} overlaps, "
            f"ratio {checks['fabric_ratio_overlaps']:.3f}), required >= {FABRIC_MIN}: {checks['isotropic']}")
        log(f"uniformity ({ncell}^3 cells): Al2O3 fraction {checks['ceramic_fraction']:.4f}, cells "
            f"{checks['cell_fraction_min']:.3f} .. {checks['cell_fraction_max']:.3f}, std {checks['cell_fraction_std']:.4f} "
            f"(random mixture {checks['random_mixture_std']:.4f}; band +-{checks['band']:.3f}): {checks['uniform']}")
    res["ok"] = bool(ok)
    res["time_total_s"] = time.perf_counter() - t0
    (out / "checks.json").write_text(json.dumps(res, indent=1))
    return res
