"""The candidate-effect table ``data/effects.toml``: one entry per effect (where it lives, physics,
source, parameters with unit, default and bounds). :func:`resolve` checks an ``effects`` dict
(name -> {parameter: value}) against it and fills defaults; ``ValueError`` names an unknown
effect, an unknown parameter or a value outside its bounds."""
from __future__ import annotations

import functools
import math
import tomllib
from importlib import resources

__all__ = ["load_table", "resolve", "WHERE"]

WHERE = ("law", "temperature_fix", "press_fix", "measurement")


@functools.lru_cache(maxsize=1)
def load_table() -> dict:
    """The parsed effects table (name -> entry; read once, not to be changed by the caller)."""
    text = resources.files("liggghts_sinter").joinpath("data/effects.toml").read_text()
    table = tomllib.loads(text)
    for name, entry in table.items():
        if entry.get("where") not in WHERE:
            raise ValueError(f"effects.toml [{name}]: where must be one of {', '.join(WHERE)}, got {entry.get('where')!r}")
    return table


def resolve(effects: dict | None, accept=("law", "temperature_fix", "press_fix")) -> dict:
    """``effects`` with every parameter filled from its default, checked against the table.
    ``accept``: the places an effect may live for the caller (the forward models take every
    effect that is not a measurement effect)."""
    table = load_table()
    out = {}
    for name, given in (effects or {}).items():
        if name not in table:
            raise ValueError(f"unknown effect {name!r} (effects.toml has: {', '.join(sorted(table))})")
        entry = table[name]
        if entry["where"] not in accept:
            raise ValueError(f"effect {name!r} lives in the {entry['where']} model, not in this forward model")
        given = dict(given or {})
        spec = entry.get("parameters", {})
        unknown = sorted(set(given) - set(spec))
        if unknown:
            raise ValueError(f"effect {name!r}: unknown parameter(s) {', '.join(unknown)} (known: {', '.join(spec)})")
        values = {}
        for key, s in spec.items():
            v = float(given.get(key, s["default"]))
            if not (math.isfinite(v) and s["lower"] <= v <= s["upper"]):
                raise ValueError(f"effect {name!r}: {key} = {v!r} [{s['unit']}] outside [{s['lower']}, {s['upper']}]")
            values[key] = v
        out[name] = values
    return out
