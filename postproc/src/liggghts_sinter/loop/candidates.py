"""The library of candidate effects for the loop: every entry of ``data/effects.toml`` (the one
source of each effect's physics, source, parameters and bounds, read by :mod:`.effects`) —
forward-model effects (``law``, ``temperature_fix``, ``press_fix``) and measurement effects
(``measurement``, :mod:`.measurement`) — and which of an effect's parameters the loop fits."""
from __future__ import annotations

from dataclasses import dataclass

from .effects import load_table

__all__ = ["Effect", "effect_table", "applicable_effects", "FIXED_IN_LOOP"]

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

    @property
    def is_measurement(self) -> bool:
        return self.where == "measurement"


def effect_table() -> dict:
    """name -> :class:`Effect`, in the table's order."""
    out = {}
    for name, e in load_table().items():
        pars = dict(e.get("parameters", {}))
        fixed = FIXED_IN_LOOP.get(name, {})
        out[name] = Effect(name, e["where"], e["physics"], e["source"], pars,
                           tuple(p for p in pars if p not in fixed))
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
