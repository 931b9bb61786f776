"""Synthetic "measured" datasets made with the project's own forward model: constant-rate
curves with effects switched on (that the loop is not told about) and Gaussian noise, written as
CSVs and a dataset description that the loop reads like real data."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .calibrate import start_values
from .measurement import apply_measurement

__all__ = ["write_synthetic_dataset", "rate_for_density"]


def rate_for_density(system, schedule, values: dict, key: str, target: float) -> float:
    """The value of ``values[key]`` (log10_dD0_ref) at which ``schedule`` ends at relative density
    ``target`` with no effect: a truth that densifies inside the data's temperature range."""
    from .reduced import simulate_reduced

    def end(x):
        return float(simulate_reduced(schedule, system, dict(values, **{key: x}),
                                      times_s=[schedule.end_s]).relative_density.iloc[-1]) - target
    x0 = values[key]
    grid, f = [], []
    for x in np.arange(x0 - 8.0, x0 + 8.01, 0.5):
        try:
            f.append(end(x))
            grid.append(x)
        except ValueError:         # parameters the kernel refuses (e.g. D0gb beyond its range)
            continue
    for k in range(len(f) - 1):
        if f[k] < 0 <= f[k + 1]:
            return brentq(end, grid[k], grid[k + 1], xtol=1e-4)
    raise ValueError(f"no {key} in {x0 - 8:.1f} .. {x0 + 8:.1f} ends the schedule at relative density {target}")


def write_synthetic_dataset(out_dir, material, *, rates=(5.0, 10.0, 20.0), T_start_C=1000.0, T_end_C=1525.0,
                            diameters_um=(0.3,), types=(1,), green_density=0.587, effects=None, noise=0.004,
                            n_points=30, end_density=0.90, dH_factor=1.0, seed=1) -> Path:
    """Write ``out_dir/dataset.toml``, one CSV per heating rate and ``truth.json`` (the values
    and effects the curves were made with). The truth: the material
    table's dH_gb (times ``dH_factor``) and the log10_dD0_ref at which the middle rate ends at
    ``end_density`` without effects (None: the table's value); then ``effects`` on (forward ones in the model, measurement
    ones after it) and noise N(0, ``noise``) per point (seeded). Returns the description's path."""
    from .dataset import Dataset
    from .reduced import ReducedSystem, simulate_reduced
    from .schedule import Schedule
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    material = Path(material).resolve()
    system = ReducedSystem.from_material_table(material, types=tuple(types), diameters_um=list(diameters_um),
                                               volume_fractions=[1.0 / len(types)] * len(types),
                                               green_density=green_density)
    pair = f"{types[0]}{types[0]}" if len(types) == 1 else f"{types[0]}{types[1]}"
    stub = Dataset(out, "", "", material, tuple(types), tuple(diameters_um), (1.0,), green_density, noise, "model")
    T_ref = round((0.5 * (T_start_C + T_end_C) + 273.15) / 10.0) * 10.0
    truth = start_values(stub, T_ref)
    truth[f"dH_gb_{pair}"] *= dH_factor
    mid = Schedule.constant_rate(T_start_C, T_end_C, sorted(rates)[len(rates) // 2])
    key = f"log10_dD0_ref_{pair}"
    if end_density is not None:          # None: the material table's diffusion of the pair
        truth[key] = rate_for_density(system, mid, truth, key, end_density)
    effects = effects or {}
    from .candidates import effect_table
    measurement = {k for k, e in effect_table().items() if e.is_measurement}
    forward = {k: v for k, v in effects.items() if k not in measurement} or None
    rng = np.random.default_rng(seed)
    lines = ["[dataset]", f'name = "synthetic: {", ".join(effects) or "no effect"}, noise {noise:g}"',
             f'source = "liggghts_sinter.loop.synthetic (reduced model; truth {truth}; effects {effects}; seed {seed})"',
             f'material = "{material.as_posix()}"', f"types = {list(types)}", f"diameters_um = {list(diameters_um)}",
             f"volume_fractions = {[1.0 / len(types)] * len(types)}",
             f"green_density = {green_density}", f"noise = {noise}", 'kind = "model"', ""]
    for rate in rates:
        sched = Schedule.constant_rate(T_start_C, T_end_C, rate)
        t = np.linspace(0.02, 1.0, n_points) * sched.end_s
        curve = apply_measurement(simulate_reduced(sched, system, truth, effects=forward, times_s=t), effects, T_start_C)
        rho = np.clip(curve.relative_density.to_numpy() + rng.normal(0.0, noise, len(t)), 1e-3, 1.0)
        name = f"synthetic_{rate:g}Kpm.csv"
        with open(out / name, "w") as f:
            f.write("time_s,temperature_C,relative_density\n")
            for ti, Ti, ri in zip(t, curve.temperature_C, rho):
                f.write(f"{ti:.3f},{Ti:.4f},{ri:.6f}\n")
        lines += ["[[curve]]", f'file = "{name}"', f'label = "{rate:g} K/min"', f"T_start_C = {T_start_C}",
                  f"T_end_C = {T_end_C}", f"rate_K_per_min = {rate}", ""]
    path = out / "dataset.toml"
    path.write_text("\n".join(lines))
    import json
    (out / "truth.json").write_text(json.dumps({"values": truth, "effects": effects}, indent=1) + "\n")
    return path
