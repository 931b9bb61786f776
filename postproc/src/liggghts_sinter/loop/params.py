"""The forward models' parameters (dict ``params``, SI; missing = the material table's value):
per pair of particle types IJ (I <= J, e.g. "11", "12") ``dH_gb_IJ`` [J/mol] and
``log10_dD0_ref_IJ`` = log10 of delta D0gb exp(-dH_gb/(R T_ref)) [m^3/s] at ``T_ref_K`` (only the
product delta D0gb is identifiable: delta stays the table's, D0gb follows); ``green_density``.
:func:`pair_diffusion` turns them into the table's D0 and dH per pair; ``ValueError`` names an
unknown or bad key."""
from __future__ import annotations

import math
import re

__all__ = ["GAS_CONSTANT", "check_params", "pair_diffusion", "pair_keys"]

GAS_CONSTANT = 8.314462618     # R [J/(mol K)], as sinter_law.h
_PAIR = re.compile(r"(dH_gb|log10_dD0_ref)_(\d)(\d)$")


def pair_keys(types) -> list[str]:
    """"IJ" for every pair I <= J of the particle types."""
    t = sorted(types)
    return [f"{a}{b}" for k, a in enumerate(t) for b in t[k:]]


def check_params(params: dict | None, types) -> dict:
    """``params`` checked: known names for these particle types, finite numbers."""
    params = dict(params or {})
    pairs = pair_keys(types)
    for key, v in params.items():
        m = _PAIR.match(key)
        ok_name = key in ("T_ref_K", "green_density") or (m and f"{m[2]}{m[3]}" in pairs)
        if not ok_name:
            raise ValueError(f"unknown parameter {key!r} (known: dH_gb_IJ, log10_dD0_ref_IJ for IJ in "
                             f"{', '.join(pairs)}; T_ref_K; green_density)")
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"parameter {key} must be a finite number, got {v!r}")
    if any(k.startswith("log10_dD0_ref_") for k in params) and "T_ref_K" not in params:
        raise ValueError("parameter log10_dD0_ref_IJ needs T_ref_K (its reference temperature [K])")
    if "T_ref_K" in params and not params["T_ref_K"] > 0:
        raise ValueError(f"parameter T_ref_K must be > 0 K, got {params['T_ref_K']!r}")
    if "green_density" in params and not 0.3 <= params["green_density"] < 0.95:
        raise ValueError(f"parameter green_density must be in [0.3, 0.95), got {params['green_density']!r}")
    for key, v in params.items():
        if key.startswith("dH_gb_") and not 0 <= v <= 1e7:
            raise ValueError(f"parameter {key} must be in [0, 1e7] J/mol, got {v!r}")
    return params


def pair_diffusion(table, params: dict, i: int, j: int) -> tuple[float, float]:
    """(D0gb [m^2/s], dH_gb [J/mol]) of the pair i-j: the table's, with params applied."""
    key = f"{min(i, j)}{max(i, j)}"
    dH = float(params.get(f"dH_gb_{key}", table.pair("dH", i, j)))
    D0 = float(table.pair("D0", i, j))
    if f"log10_dD0_ref_{key}" in params:
        delta = float(table.pair("delta", i, j))
        D0 = 10.0 ** params[f"log10_dD0_ref_{key}"] * math.exp(dH / (GAS_CONSTANT * params["T_ref_K"])) / delta
        if not (math.isfinite(D0) and D0 > 0):
            raise ValueError(f"parameters log10_dD0_ref_{key}, dH_gb_{key}, T_ref_K give D0gb = {D0!r}: not a positive number")
    return D0, dH
