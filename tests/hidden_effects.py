"""Measured-like curves with hidden effects, made the way an outsider would: the reduced model
without any effect (the project's kernel) as the true powder, and every effect written here,
independently of liggghts_sinter.loop.effects / .measurement and of the plugin's effect headers:

* thermal lag: the specimen temperature of dT/dt = (T_furnace - T)/tau by scipy's solve_ivp, run
  as the program; the record keeps the furnace temperature;
* grain growth: G^n = G0^n + k0 int exp(-Q/RT) dt by the trapezoidal rule, the mobility slowed by
  (G0/G)^m; on a ramp through the temperature whose Arrhenius mobility equals it, in a hold by the
  time warp t -> int (G0/G)^m dt (the unit cell's flow depends on mobility x time only);
* a pressure deficit: the punch pressure times a factor; a thermocouple offset: the specimen
  hotter than the record by a constant (an effect no library has);
* a density factor (true / assumed theoretical density) and an expansion left in a length record:
  rho / (1 + alpha (T - T0))^3, applied to the model's density.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from liggghts_sinter.loop.reduced import ReducedSystem, simulate_reduced
from liggghts_sinter.loop.schedule import Schedule

from harness import REPO

ALUMINA = REPO / "examples" / "materials" / "alumina.toml"
RGAS = 8.314462618
T_REF = 1630.0                     # K, inside the curves


def truth_values(system, schedule, end_density=0.9) -> dict:
    """The table's dH and the delta D0 (at T_REF) at which ``schedule`` ends at ``end_density``
    without any effect: a powder that densifies inside the curves."""
    tab = system.table
    dH = tab.pair("dH", 1, 1)
    base = math.log10(tab.pair("delta", 1, 1) * tab.pair("D0", 1, 1) * math.exp(-dH / (RGAS * T_REF)))

    def end(x):
        p = {"dH_gb_11": dH, "log10_dD0_ref_11": x, "T_ref_K": T_REF}
        return float(simulate_reduced(schedule, system, p, times_s=[schedule.end_s]).relative_density.iloc[-1]) - end_density
    return {"dH_gb_11": dH, "log10_dD0_ref_11": brentq(end, base - 6, base + 6, xtol=1e-5), "T_ref_K": T_REF}


def lagged_program(schedule, tau_s: float, n: int = 600) -> Schedule:
    """The specimen's temperature under a first-order lag, solved here, as a program."""
    t = np.linspace(0.0, schedule.end_s, n)
    sol = solve_ivp(lambda s, y: [(schedule.temperature_C(s) - y[0]) / tau_s], (0.0, schedule.end_s),
                    [float(schedule.temperature_C(0.0))], t_eval=t, rtol=1e-9, atol=1e-9, max_step=schedule.end_s / n)
    tp, pp = schedule.pressure_points
    return Schedule(t, sol.y[0], pressure_points=list(zip(tp, pp)))


def grain_factor(schedule, n=3.0, log10_k0=13.0, Q=500e3, G0_um=0.3, m=1.0, points=800):
    """(t, (G0/G)^m) of grain growth G^n - G0^n = k0 int exp(-Q/RT) dt (trapezoid), k0 in um^n/s."""
    t = np.linspace(0.0, schedule.end_s, points)
    T = schedule.temperature_C(t) + 273.15
    rate = 10.0 ** log10_k0 * np.exp(-Q / (RGAS * T))
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    G = (G0_um ** n + integral) ** (1.0 / n)
    return t, (G0_um / G) ** m


def grain_program(schedule, dH: float, **grain) -> Schedule:
    """A rising program whose Arrhenius neck mobility (exp(-dH/RT)/T, Eq. 8-10) is the furnace's
    times the grain factor: the temperature the slowed powder sinters at."""
    t, f = grain_factor(schedule, **grain)
    T = schedule.temperature_C(t) + 273.15
    T_eff = np.empty_like(T)
    for k, (Tk, fk) in enumerate(zip(T, f)):
        target = math.log(fk) - dH / (RGAS * Tk) - math.log(Tk)
        T_eff[k] = brentq(lambda x: -dH / (RGAS * x) - math.log(x) - target, 0.5 * Tk, Tk + 1e-9)
    tp, pp = schedule.pressure_points
    return Schedule(t, T_eff - 273.15, pressure_points=list(zip(tp, pp)))


def write_dataset(folder, curves: list, *, noise: float, seed: int, green=0.587, diameter_um=0.3, extra="") -> Path:
    """dataset.toml and one CSV per curve: ``curves`` = dicts of label, schedule (the record's
    program), times, rho (the true curve) and the program's keys for the description."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    lines = ["[dataset]", 'name = "hidden-effect test"', 'source = "tests/hidden_effects.py"',
             f'material = "{ALUMINA.as_posix()}"', "types = [1]", f"diameters_um = [{diameter_um}]",
             f"green_density = {green}", f"noise = {noise}", 'kind = "model"', extra, ""]
    for c in curves:
        rho = np.clip(c["rho"] + rng.normal(0.0, noise, len(c["times"])), 0.01, 1.0)
        T = c["schedule"].temperature_C(c["times"])
        name = f"{c['label'].replace(' ', '_').replace('/', '')}.csv"
        with open(folder / name, "w") as f:
            f.write("time_s,temperature_C,relative_density\n")
            for ti, Ti, ri in zip(c["times"], T, rho):
                f.write(f"{ti:.4f},{Ti:.4f},{ri:.6f}\n")
        lines += ["[[curve]]", f'file = "{name}"', f'label = "{c["label"]}"'] + c["keys"] + [""]
    (folder / "dataset.toml").write_text("\n".join(lines))
    return folder / "dataset.toml"


def ramp(rate, p=0.0, T0=1000.0, T1=1525.0):
    s = Schedule.constant_rate(T0, T1, rate, pressure_MPa=p)
    keys = [f"T_start_C = {T0}", f"T_end_C = {T1}", f"rate_K_per_min = {rate}"] + ([f"pressure_MPa = {p}"] if p else [])
    return s, keys


def hidden_effect_dataset(folder, effect: dict, rates=(5.0, 10.0, 20.0), pressures=None, noise=0.004, seed=1,
                          n_points=30) -> tuple[Path, dict]:
    """A dataset of ramps at ``rates`` (pressures per curve, default pressureless) with the hidden
    ``effect`` = {"lag": tau} | {"grain": {...}} | {"pressure_factor": f} | {"offset_K": dT} |
    {"density_factor": f} | {"expansion": alpha}, several keys for several effects. Returns the
    description and the truth (values, and the effect)."""
    system = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[0.3], green_density=0.587)
    pressures = list(pressures or [0.0] * len(rates))
    mid, _ = ramp(sorted(rates)[len(rates) // 2], pressures[len(rates) // 2])
    values = truth_values(system, mid)
    curves = []
    for rate, p in zip(rates, pressures):
        record, keys = ramp(rate, p)
        run = record
        if "pressure_factor" in effect:
            run = Schedule(*record.temperature_points, pressure_points=list(zip(record.pressure_points[0],
                                                                               record.pressure_points[1] * effect["pressure_factor"])))
        if "offset_K" in effect:
            tT, TT = run.temperature_points
            run = Schedule(tT, TT + effect["offset_K"], pressure_points=list(zip(*run.pressure_points)))
        if "lag" in effect:
            run = lagged_program(run, effect["lag"])
        if "grain" in effect:
            run = grain_program(run, values["dH_gb_11"], **effect["grain"])
        t = np.linspace(0.02, 1.0, n_points) * record.end_s
        rho = simulate_reduced(run, system, values, times_s=t).relative_density.to_numpy()
        if "expansion" in effect:
            rho = rho / (1.0 + effect["expansion"] * (record.temperature_C(t) - record.temperature_C(0.0))) ** 3
        if "density_factor" in effect:
            rho = rho * effect["density_factor"]
        curves.append({"label": f"{rate:g} K/min" + (f" {p:g} MPa" if p else ""), "schedule": record, "times": t,
                       "rho": rho, "keys": keys})
    return write_dataset(folder, curves, noise=noise, seed=seed), {"values": values, "effect": effect}


def isothermal_grain_dataset(folder, T_C=1350.0, hold_min=240.0, noise=0.003, seed=2, grain=None) -> tuple[Path, dict]:
    """One isothermal curve (a hold at T_C from the green state) with grain growth by the time warp."""
    system = ReducedSystem.from_material_table(ALUMINA, types=(1,), diameters_um=[0.3], green_density=0.587)
    record = Schedule([0.0, hold_min * 60.0], [T_C, T_C])
    values = truth_values(system, record, end_density=0.93)
    grain = dict(grain or {"log10_k0": 14.0, "m": 1.0})
    tg, f = grain_factor(record, **grain)
    warp = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(tg))])
    t = np.linspace(0.02, 1.0, 40) * record.end_s
    rho = simulate_reduced(record, system, values, times_s=np.interp(t, tg, warp)).relative_density.to_numpy()
    c = {"label": f"{T_C:g} C hold", "schedule": record, "times": t, "rho": rho,
         "keys": [f"T_start_C = {T_C}", f"hold_min = {hold_min}"]}
    return write_dataset(folder, [c], noise=noise, seed=seed), {"values": values, "effect": {"grain": grain}}
