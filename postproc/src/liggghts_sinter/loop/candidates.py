"""The library of candidate effects for the loop: every entry of ``data/effects.toml`` (the one
source of each effect's physics, source, parameters and bounds, read by :mod:`.effects`) —
forward-model effects (``law``, ``temperature_fix``, ``press_fix``) and measurement effects
(``measurement``, :mod:`.measurement`) — and which of an effect's parameters the loop fits."""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .effects import load_table

__all__ = ["Effect", "effect_table", "applicable_effects", "identifiable", "FIXED_IN_LOOP"]

#: parameters the loop keeps at their table default rather than fit, and why (A62): curves of
#: density alone do not separate them from the fitted ones
FIXED_IN_LOOP = {
    "grain_growth": {"n": "growth exponent: 3 (boundary-controlled growth with pores, Brook 1976); "
                          "trades off against k0 on density-only data",
                     "Q": "activation energy: trades off against k0 and dH_gb on a few heating rates",
                     "G0_um": "initial grain size: the dataset's mean particle size (fine powders: one grain per particle)"},
}


@dataclass(frozen=True)
class Effect:
    name: str
    where: str
    physics: str
    source: str
    parameters: dict           # name -> dict(unit, default, lower, upper, meaning)
    fitted: tuple              # parameter names the loop fits
    needs: str = ""            # what a dataset needs to identify it: "", "rates", "time", "pressures"

    @property
    def is_measurement(self) -> bool:
        return self.where == "measurement"


@functools.lru_cache(maxsize=1)
def effect_table() -> dict:
    """name -> :class:`Effect`, in the table's order (built once)."""
    out = {}
    for name, e in load_table().items():
        pars = dict(e.get("parameters", {}))
        fixed = FIXED_IN_LOOP.get(name, {})
        out[name] = Effect(name, e["where"], e["physics"], e["source"], pars,
                           tuple(p for p in pars if p not in fixed), e.get("needs", ""))
    return out


def applicable_effects(requested, pressures_MPa) -> list:
    """The candidate effects to try: ``requested`` ("all" or a list of names, checked against the
    table); press-fix effects only where some curve is pressed (a pressureless curve has no die)."""
    table = effect_table()
    if requested in (None, "all", ["all"]):
        names = list(table)
    else:
        names = list(requested)
        unknown = [n for n in names if n not in table]
        if unknown:
            raise ValueError(f"unknown effect(s) {', '.join(unknown)}; the table has {', '.join(table)}")
    pressed = any(p > 0 for p in pressures_MPa)
    return [table[n] for n in names if table[n].where != "press_fix" or pressed]


def identifiable(effect: Effect, curves) -> str:
    """"" when these (fitted) curves can identify ``effect``, else why not (its ``needs``)."""
    rates = {round(c.rate_K_per_min, 9) for c in curves if c.rate_K_per_min}
    holds = any(np.any(np.diff(c.schedule.temperature_points[1]) == 0) for c in curves)
    pressures = {round(float(np.max(c.schedule.pressure_points[1])), 6) for c in curves} - {0.0}
    if effect.needs in ("rates", "time") and len(rates) < 2 and not holds:
        return (f"needs two heating rates or a hold (the fitted curves have {len(rates)} rate and no hold): "
                + ("a lag is then a shift of the activation" if effect.needs == "rates" else
                   "coarsening is then a slower mobility"))
    if effect.needs == "pressures" and len(pressures) < 2:
        return f"needs two applied pressures (the fitted curves have {len(pressures)}): a friction loss is then a lower mobility"
    return ""
