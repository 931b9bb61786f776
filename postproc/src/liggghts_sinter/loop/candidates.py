"""The library of candidate effects, read from the one table ``data/effects.toml``: forward-model
effects (``law``, ``temperature_fix``, ``press_fix``; loop-kernel's) and measurement effects
(``measurement``; :mod:`.measurement`). Each has its physics, source and bounded parameters."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources

__all__ = ["Effect", "effect_table", "applicable_effects", "LIVES"]

LIVES = ("law", "temperature_fix", "press_fix", "measurement")


@dataclass(frozen=True)
class Effect:
    name: str
    lives: str
    physics: str
    source: str
    parameters: dict           # name -> dict(unit, default, lower, upper)

    @property
    def is_measurement(self) -> bool:
        return self.lives == "measurement"


def effect_table() -> dict:
    """name -> :class:`Effect`, in the table's order."""
    text = resources.files("liggghts_sinter").joinpath("data/effects.toml").read_text()
    table = {}
    for name, e in tomllib.loads(text).items():
        if not isinstance(e, dict):
            continue
        pars = {p: {k: v[k] for k in ("unit", "default", "lower", "upper")} for p, v in e["parameters"].items()}
        table[name] = Effect(name, e["lives"], e["physics"], e["source"], pars)
    return table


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
    return [table[n] for n in names if table[n].lives != "press_fix" or pressed]
