"""The forward models' parameters (dict ``params``, SI; missing = the material table's value or
the model's default). Per pair of particle types IJ (I <= J, e.g. "11", "12"): ``dH_gb_IJ``
[J/mol]; ``log10_dD0_ref_IJ`` = log10 of delta D0gb exp(-dH_gb/(R T_ref)) [m^3/s] at ``T_ref_K``
(only the product delta D0gb is identifiable: delta stays the table's, D0gb follows); ``T_act_IJ``
[K] (activation temperature); ``psi_IJ`` [deg] (dihedral angle: the neck at which sintering
ends, Eq. 14). Per type I: ``diameter_um_I`` [um]. Of the powder: ``green_density`` and
``closure_density`` (the reduced model's final stage, A73). :func:`pair_diffusion` and
:func:`pair_constant` turn them into the table's values; ``ValueError`` names an unknown or bad key."""
from __future__ import annotations

import math
import re

__all__ = ["GAS_CONSTANT", "check_params", "pair_diffusion", "pair_constant", "pair_keys", "PAIR_PARAMS",
           "TABLE_KEY"]

GAS_CONSTANT = 8.314462618     # R [J/(mol K)], as sinter_law.h
#: per-pair parameter -> the material table's key it replaces
TABLE_KEY = {"dH_gb": "dH", "T_act": "Tact", "psi": "psi"}
PAIR_PARAMS = ("dH_gb", "log10_dD0_ref", "T_act", "psi")
_PAIR = re.compile(r"(dH_gb|log10_dD0_ref|T_act|psi)_(\d)(\d)$")
_TYPE = re.compile(r"diameter_um_(\d)$")
#: parameter -> (test, allowed): the physical range of a value
_RANGE = {"dH_gb": (lambda v: 0 <= v <= 1e7, "in [0, 1e7] J/mol"),
          "T_act": (lambda v: 0 < v <= 5000, "in (0, 5000] K"),
          "psi": (lambda v: 0 < v <= 180, "in (0, 180] deg"),
          "diameter_um": (lambda v: 1e-3 <= v <= 1e4, "in [0.001, 1e4] um"),
          "green_density": (lambda v: 0.3 <= v < 0.95, "in [0.3, 0.95)"),
          "closure_density": (lambda v: 0.5 <= v < 1.0, "in [0.5, 1)"),
          "T_ref_K": (lambda v: v > 0, "> 0 K")}


def pair_keys(types) -> list[str]:
    """"IJ" for every pair I <= J of the particle types."""
    t = sorted(types)
    return [f"{a}{b}" for k, a in enumerate(t) for b in t[k:]]


def check_params(params: dict | None, types) -> dict:
    """``params`` checked: known names for these particle types, finite numbers in range."""
    params = dict(params or {})
    pairs = pair_keys(types)
    for key, v in params.items():
        m, mt = _PAIR.match(key), _TYPE.match(key)
        ok_name = key in ("T_ref_K", "green_density", "closure_density") or (m and f"{m[2]}{m[3]}" in pairs) \
            or (mt and int(mt[1]) in set(types))
        if not ok_name:
            raise ValueError(f"unknown parameter {key!r} (known: {', '.join(p + '_IJ' for p in PAIR_PARAMS)} for IJ in "
                             f"{', '.join(pairs)}; diameter_um_I for I in {', '.join(map(str, sorted(types)))}; "
                             "T_ref_K; green_density; closure_density)")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"parameter {key} must be a finite number, got {v!r}")
        kind = m[1] if m else "diameter_um" if mt else key
        if kind in _RANGE and not _RANGE[kind][0](v):
            raise ValueError(f"parameter {key} must be {_RANGE[kind][1]}, got {v!r}")
    if any(k.startswith("log10_dD0_ref_") for k in params) and "T_ref_K" not in params:
        raise ValueError("parameter log10_dD0_ref_IJ needs T_ref_K (its reference temperature [K])")
    return params


def pair_constant(table, params: dict, key: str, i: int, j: int) -> float:
    """The material table's constant ``key`` (Tact, psi, ...) of the pair i-j, with params applied."""
    pair = f"{min(i, j)}{max(i, j)}"
    for name, table_key in TABLE_KEY.items():
        if table_key == key and f"{name}_{pair}" in params:
            return float(params[f"{name}_{pair}"])
    return float(table.pair(key, i, j))


def pair_diffusion(table, params: dict, i: int, j: int) -> tuple[float, float]:
    """(D0gb [m^2/s], dH_gb [J/mol]) of the pair i-j: the table's, with params applied."""
    key = f"{min(i, j)}{max(i, j)}"
    dH = pair_constant(table, params, "dH", i, j)
    D0 = float(table.pair("D0", i, j))
    if f"log10_dD0_ref_{key}" in params:
        delta = float(table.pair("delta", i, j))
        D0 = 10.0 ** params[f"log10_dD0_ref_{key}"] * math.exp(dH / (GAS_CONSTANT * params["T_ref_K"])) / delta
        if not (math.isfinite(D0) and D0 > 0):
            raise ValueError(f"parameters log10_dD0_ref_{key}, dH_gb_{key}, T_ref_K give D0gb = {D0!r}: not a positive number")
    return D0, dH
