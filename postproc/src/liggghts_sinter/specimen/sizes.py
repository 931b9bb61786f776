"""Particle sizes of the specimen (Nosewicz et al., Materials 2019, Table 1).

:func:`generate_sizes` draws the diameters of each phase from a lognormal distribution
truncated to the phase's [min, max], whose parameters are solved so that the *truncated*
distribution has the Table 1 mean and standard deviation (:func:`fit_truncated_lognormal`),
or takes measured diameters from a file; the whole draw is repeated until the volume split of
the phases (sum of d^3) matches the target (80/20) within a tolerance. (Table 1's statistics
themselves imply ~80.8/19.2 for truncated lognormals, and their mixture column, mean 3.01 /
std 1.80, is reproduced without being imposed.) :func:`size_statistics` compares a sample with
Table 1.

Declared assumption (A17): the sizes of Table 1 are particle *diameters* in micrometres.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import optimize
from scipy.special import ndtr, ndtri

from ..readers import read_diameters

__all__ = ["TABLE1_SIZES", "TABLE1_PHASES", "TABLE1_MIXTURE", "MATERIAL_CONSTANTS", "with_material_constants",
           "table1_phases", "STATS_TOL", "VOLUME_TOL", "fit_truncated_lognormal", "sample_sizes", "scaled_count",
           "generate_sizes", "size_statistics", "format_statistics", "select_phases"]

# Table 1: the powders of the paper's specimen, by phase name (sizes: diameters in um; volume
# fractions of the composite). Specimen data, not material constants: those (density, E, nu) come
# from the material table (examples/materials/*.toml) of the type with the same name.
TABLE1_SIZES = {
    "NiAl": dict(volume_fraction=0.80, mean=3.97, std=2.50, min=1.50, max=18.61, count=1751),
    "Al2O3": dict(volume_fraction=0.20, mean=2.48, std=0.89, min=1.25, max=5.88, count=3201),
}
#: the Table 1 phases with the composite's type numbers (examples/materials/nial_al2o3.toml)
TABLE1_PHASES = tuple(dict(type=k + 1, name=name, **sizes) for k, (name, sizes) in enumerate(TABLE1_SIZES.items()))
MATERIAL_CONSTANTS = ("density", "E", "nu", "expansion")   # what the generator needs (masses, time step, A25)


def with_material_constants(phases, table) -> list[dict]:
    """``phases`` with the type number and the constants (:data:`MATERIAL_CONSTANTS`) of the
    particle type of the same name in the material table ``table``
    (:class:`liggghts_sinter.materials.MaterialTable`). ValueError for a phase the table lacks."""
    by_name = {t.name: t for t in table.particle_types}
    out = []
    for p in phases:
        t = by_name.get(p["name"])
        if t is None:
            raise ValueError(f"phase {p['name']} is not a particle type of the material table {table.path} "
                             f"(types: {', '.join(by_name)})")
        out.append(dict(p, type=t.id, **{k: t.values[k] for k in MATERIAL_CONSTANTS}))
    return out


def table1_phases(table) -> list[dict]:
    """The Table 1 phases among the particle types of a material table, numbered as in the table
    and with its constants (a table of Al2O3 alone gives the pure Al2O3 powder, volume fraction 1)."""
    names = {t.name for t in table.particle_types}
    phases = [dict(type=0, name=n, **s) for n, s in TABLE1_SIZES.items() if n in names]
    if not phases:
        raise ValueError(f"material table {table.path} has no particle type named like a Table 1 phase "
                         f"({', '.join(TABLE1_SIZES)})")
    if len(phases) == 1:
        phases[0]["volume_fraction"] = 1.0
    return with_material_constants(phases, table)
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


def scaled_count(count: int, scale: float) -> int:
    """round(scale * count), at least 1 (reduced specimens for fast runs)."""
    return max(1, int(math.floor(scale * count + 0.5)))


def generate_sizes(phases=TABLE1_PHASES, scale: float = 1.0, seed: int = 1,
                   stats_tol: float = STATS_TOL, volume_tol: float = VOLUME_TOL,
                   max_tries: int = 2000) -> pd.DataFrame:
    """Particle diameters of all phases: DataFrame (id, type, phase, diameter_um).

    ``phases``: dicts with ``type``, ``name`` and either ``mean, std, min, max,
    count`` (Table 1 statistics, diameters in um) or ``file`` (measured diameters, one per
    line; with ``scale`` < 1 a random subset is used). ``count`` is multiplied by ``scale``
    (rounded, >= 1). If every phase has a ``volume_fraction`` target, the draw is repeated
    (same generator, so the result depends on ``seed`` only) until each phase's share of
    sum(d^3) is within ``volume_tol`` (absolute) of it and the realised mean/std of the
    statistical phases are within ``stats_tol`` (relative); RuntimeError after ``max_tries``.
    """
    rng = np.random.default_rng(seed)
    measured = {i: read_diameters(p["file"]) for i, p in enumerate(phases) if "file" in p}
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


def _is_table1(phases) -> bool:
    """The phases are Table 1's composite (both powders with their Table 1 statistics)."""
    return (sorted(p["name"] for p in phases) == sorted(TABLE1_SIZES) and
            all(p.get(k) == v for p in phases for k, v in TABLE1_SIZES[p["name"]].items()))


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
    if _is_table1(phases):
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


def select_phases(types, size_files: dict | None = None, phases=TABLE1_PHASES) -> list[dict]:
    """The phases of ``types`` (1 NiAl, 2 Al2O3; distinct) as dicts for :func:`generate_sizes`:
    one type alone is a pure powder (volume fraction 1); ``size_files`` {type: path} replaces a
    phase's Table 1 statistics by measured diameters. ValueError for unknown or repeated types."""
    types = list(types)
    known = [p["type"] for p in phases]
    if not types or any(t not in known for t in types) or len(set(types)) != len(types):
        raise ValueError(f"phases {types}: give distinct types from {known}")
    chosen = [dict(p) for p in phases if p["type"] in types]
    if len(chosen) == 1:
        chosen[0]["volume_fraction"] = 1.0     # a pure powder
    for t, path in (size_files or {}).items():
        phase = next((p for p in chosen if p["type"] == t), None)
        if phase is None:
            raise ValueError(f"size file for type {t}, which is not among the phases {types}")
        for k in ("mean", "std", "min", "max", "count"):
            phase.pop(k)
        phase["file"] = str(path)
    return chosen
