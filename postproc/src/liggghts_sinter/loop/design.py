"""Design of a furnace schedule: the ramp (heating rate), hold temperature, hold time and, where the
press allows, the punch pressure that bring a powder to a target relative density under
constraints (highest temperature, largest grain size), best by one objective.

The model is a plain callable ``simulate(schedule) -> DataFrame`` with the columns of
:func:`.reduced.simulate_reduced` (``time_s``, ``temperature_C``, ``relative_density``,
``grain_size_um``). The search (:func:`design`): scipy's differential evolution over (rate, hold
temperature[, pressure]); the hold time is not searched but the least that reaches the target on
that ramp (a longer hold only costs time and grows grains), found on the simulated curve and, for the
chosen schedule, by a root search on the schedule's end. Variables, objectives, how failure is
reported: docs/design.md.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize

from .calibrate import BOUND_TOLERANCE
from .schedule import Schedule

__all__ = ["Constraints", "Design", "design", "write_design", "dem_check", "dem_check_line", "program_of", "program_toml", "OBJECTIVES",
           "MIN_RATE_K_PER_MIN", "MAX_RATE_K_PER_MIN", "MAX_HOLD_MIN", "ROOM_C", "MIN_SPAN_K", "CURVE_POINTS",
           "BAND_COLUMNS"]

#: objective -> what is minimised (the schedule ends when the target is reached)
OBJECTIVES = {"time": "total process time to the target density, ramp + hold [min]",
              "temperature": "highest furnace temperature of the schedule [degC]",
              "grain": "grain size when the target density is reached [um]"}
UNITS = {"time": "min", "temperature": "degC", "grain": "um"}
MIN_RATE_K_PER_MIN = 1.0       # the search's slowest ramp (slower: a day-long ramp, no furnace schedule)
MAX_RATE_K_PER_MIN = 20.0      # default fastest ramp (--max-rate): a common furnace limit
MAX_HOLD_MIN = 600.0           # default longest hold (--max-hold)
ROOM_C = 20.0                  # default start temperature of the schedule
CURVE_POINTS = 801             # times of a searched curve the model is asked for (the chosen end is then solved for)
MIN_SPAN_K = 10.0              # the hold temperature is at least this above the start
DE_MAXITER = 60                # generations of the differential evolution (bounded)
DE_POPSIZE = 10                # population per searched variable
DE_TOL = 1e-3
END_XTOL_S = 1.0               # the chosen schedule's end (the least hold) to this [s]
DENSITY_TOLERANCE = 1e-4       # the chosen schedule must reach target - this
#: the band's columns (a forecast of the chosen schedule over the calibration's parameter draws)
BAND_COLUMNS = ("relative_density_p05", "relative_density_median", "relative_density_p95",
                "grain_size_um_p05", "grain_size_um_median", "grain_size_um_p95")


@dataclass(frozen=True)
class Constraints:
    """What the schedule must meet and where the search looks. ``max_pressure_MPa`` 0: pressureless."""
    target_density: float
    max_temperature_C: float
    T_start_C: float = ROOM_C
    max_grain_um: float | None = None
    max_pressure_MPa: float = 0.0
    max_rate_K_per_min: float = MAX_RATE_K_PER_MIN
    max_hold_min: float = MAX_HOLD_MIN

    def __post_init__(self):
        for name in ("target_density", "max_temperature_C", "T_start_C", "max_pressure_MPa", "max_rate_K_per_min",
                     "max_hold_min"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        if not 0.0 < self.target_density < 1.0:
            raise ValueError(f"target density {self.target_density:g} must be in (0, 1)")
        if not self.max_temperature_C >= self.T_start_C + MIN_SPAN_K:
            raise ValueError(f"max temperature {self.max_temperature_C:g} degC must be at least {MIN_SPAN_K:g} K above "
                             f"the start temperature {self.T_start_C:g} degC")
        if self.max_grain_um is not None and not (math.isfinite(self.max_grain_um) and self.max_grain_um > 0):
            raise ValueError(f"max grain size must be > 0 um, got {self.max_grain_um!r}")
        if self.max_pressure_MPa < 0:
            raise ValueError(f"max pressure {self.max_pressure_MPa:g} MPa must be >= 0")
        if not self.max_rate_K_per_min >= MIN_RATE_K_PER_MIN:
            raise ValueError(f"max rate {self.max_rate_K_per_min:g} K/min must be >= {MIN_RATE_K_PER_MIN:g} K/min")
        if not self.max_hold_min > 0:
            raise ValueError(f"max hold {self.max_hold_min:g} min must be > 0")

    def bounds(self) -> dict:
        """Searched variable -> (lower, upper, what the upper bound is)."""
        out = {"rate_K_per_min": (MIN_RATE_K_PER_MIN, self.max_rate_K_per_min, "--max-rate"),
               "T_hold_C": (self.T_start_C + MIN_SPAN_K, self.max_temperature_C, "--max-temperature")}
        if self.max_pressure_MPa > 0:
            out["pressure_MPa"] = (0.0, self.max_pressure_MPa, "--pressure")
        return out


def program_of(T_start_C: float, rate: float, T_top_C: float, hold_min: float, pressure_MPa: float = 0.0) -> dict:
    """The dataset program (loop/dataset.py ``_program``): a ramp, then a hold when ``hold_min`` > 0."""
    segments = [{"to_C": float(T_top_C), "rate_K_per_min": float(rate)}]
    if hold_min > 0:
        segments.append({"hold_min": float(hold_min)})
    return {"T_start_C": float(T_start_C), "pressure_MPa": float(pressure_MPa), "segments": segments}


def _schedule(program: dict) -> Schedule:
    return Schedule.from_segments(program["T_start_C"], program["segments"], program["pressure_MPa"])


def program_toml(program: dict, comment: str = "") -> str:
    """The program as TOML (floats by repr: read back exactly)."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [f"T_start_C = {program['T_start_C']!r}", f"pressure_MPa = {program['pressure_MPa']!r}", "segments = ["]
    for seg in program["segments"]:
        lines.append("    {" + ", ".join(f"{k} = {float(v)!r}" for k, v in seg.items()) + "},")
    return "\n".join(lines + ["]"]) + "\n"


def _crossing(t, y, level) -> float | None:
    """First time y(t) reaches level (linear between samples), None when it does not."""
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - y[k - 1]) * (t[k] - t[k - 1]) / (y[k] - y[k - 1]))


@dataclass
class _Point:
    """One searched (rate, T_hold, p) on the longest hold: what its curve reaches."""
    x: tuple
    best_density: float          # the highest density before the grain size passes its limit
    limit_s: float               # when the grain size passes its limit (the end of the longest hold when never)
    end_s: float | None          # when the target is reached within the limits (None: never)
    grain_um: float              # the grain size then (at the end of the longest hold when never)
    top_C: float                 # the highest temperature up to then


class _Evaluator:
    """The model along the searched schedules, cached by point (the objective and the constraint
    of the evolution ask for the same point)."""

    def __init__(self, simulate, c: Constraints, names):
        self.simulate, self.c, self.names, self.cache, self.calls = simulate, c, names, {}, 0

    def values(self, x) -> dict:
        v = dict(zip(self.names, map(float, x)))
        v.setdefault("pressure_MPa", 0.0)
        return v

    def longest(self, x) -> Schedule:
        v = self.values(x)
        return _schedule(program_of(self.c.T_start_C, v["rate_K_per_min"], v["T_hold_C"], self.c.max_hold_min,
                                    v["pressure_MPa"]))

    def __call__(self, x) -> _Point:
        key = tuple(float(a) for a in x)
        if key in self.cache:
            return self.cache[key]
        self.calls += 1
        df = self.simulate(self.longest(key))
        t, rho = df["time_s"].to_numpy(float), df["relative_density"].to_numpy(float)
        G, T = df["grain_size_um"].to_numpy(float), df["temperature_C"].to_numpy(float)
        if not (np.all(np.isfinite(rho)) and np.all(np.isfinite(G))):
            raise ValueError(f"the model gives a density or grain size that is not a number at {self.values(key)}")
        t_grain = _crossing(t, G, self.c.max_grain_um) if self.c.max_grain_um is not None else None
        t_limit = t[-1] if t_grain is None else t_grain
        best = float(np.interp(t_limit, t, np.maximum.accumulate(rho)))
        t_end = _crossing(t, rho, self.c.target_density)
        if t_end is not None and t_end > t_limit:
            t_end = None
        at = t[-1] if t_end is None else t_end
        p = _Point(key, best, float(t_limit), t_end, float(np.interp(at, t, G)), float(np.interp(at, t, T)))
        self.cache[key] = p
        return p

    def objective(self, objective: str, p: _Point) -> float:
        if objective == "time":
            return (p.end_s if p.end_s is not None else self.longest(p.x).end_s) / 60.0
        if objective == "temperature":
            return p.top_C
        return p.grain_um


@dataclass
class Design:
    """The chosen schedule and how the search went. ``feasible`` False: no schedule of the search
    space reaches the target under the constraints (``best_density``: the highest reached); the
    schedule fields are then the search's best attempt, not a result."""
    constraints: Constraints
    objective: str
    feasible: bool
    program: dict                      # the dataset program (PROGRAM.toml)
    rate_K_per_min: float
    top_C: float                       # the highest temperature: the hold's, or where a ramp alone reaches the target
    hold_min: float
    pressure_MPa: float
    objective_value: float
    density_end: float
    grain_end_um: float
    best_density: float                # the highest density the search reached within the constraints
    converged: bool
    message: str                       # the optimiser's status
    nit: int
    nfev: int                          # model runs
    active: dict = field(default_factory=dict)      # constraint / bound -> what it is
    problems: list = field(default_factory=list)    # why the numbers are not (quite) a result
    curve: pd.DataFrame | None = field(default=None, repr=False)

    @property
    def schedule(self) -> Schedule:
        return _schedule(self.program)

    @property
    def total_min(self) -> float:
        return self.schedule.end_s / 60.0

    def summary(self) -> dict:
        out = {k: v for k, v in asdict(self).items() if k not in ("curve", "constraints")}
        out["constraints"] = asdict(self.constraints)
        out["objective_meaning"] = OBJECTIVES[self.objective]
        out["objective_unit"] = UNITS[self.objective]
        out["total_min"] = self.total_min
        return out


def design(simulate, constraints: Constraints, objective: str = "time", seed: int = 1,
           maxiter: int = DE_MAXITER, popsize: int = DE_POPSIZE) -> Design:
    """The best schedule by ``objective`` (:data:`OBJECTIVES`) that reaches
    ``constraints.target_density``; see :class:`Design` for what is reported."""
    if objective not in OBJECTIVES:
        raise ValueError(f"unknown objective {objective!r} (one of {', '.join(OBJECTIVES)})")
    c = constraints
    bounds = c.bounds()
    names = list(bounds)
    ev = _Evaluator(simulate, c, names)
    lo = np.array([b[0] for b in bounds.values()])
    hi = np.array([b[1] for b in bounds.values()])
    # the evolution searches the unit cube: the variables' scales differ by three decades
    real = lambda u: lo + np.clip(u, 0.0, 1.0) * (hi - lo)   # noqa: E731
    gap = optimize.NonlinearConstraint(lambda u: ev(real(u)).best_density - c.target_density, 0.0, np.inf)
    res = optimize.differential_evolution(lambda u: ev.objective(objective, ev(real(u))), [(0.0, 1.0)] * len(names),
                                          constraints=(gap,), maxiter=maxiter, popsize=popsize, tol=DE_TOL,
                                          rng=seed, polish=False, init="sobol")
    # a variable within BOUND_TOLERANCE of a bound is the bound (the evolution only comes near it)
    u = np.where(res.x < BOUND_TOLERANCE, 0.0, np.where(res.x > 1.0 - BOUND_TOLERANCE, 1.0, res.x))
    x = real(u) if ev(real(u)).best_density >= c.target_density or ev(real(res.x)).best_density < c.target_density \
        else real(res.x)
    p = ev(x)
    v = ev.values(x)
    problems = []
    converged = bool(res.success)
    if not converged:
        problems.append(f"the optimiser did not converge: {res.message}")
    best = max(ev.cache.values(), key=lambda q: q.best_density)
    if p.end_s is None:          # the best attempt: the densest schedule, ended where the grains reach their limit
        limit = f" and grains <= {c.max_grain_um:g} um" if c.max_grain_um is not None else ""
        problems.insert(0, f"no schedule of the search space reaches density {c.target_density:g}: the best reached is "
                           f"{best.best_density:.4f} (T <= {c.max_temperature_C:g} degC, rate {MIN_RATE_K_PER_MIN:g}.."
                           f"{c.max_rate_K_per_min:g} K/min, hold <= {c.max_hold_min:g} min{limit})")
        v = ev.values(best.x)
        program = _ending(c, v, best.limit_s)
    else:
        program = _least_end(simulate, c, v, p.end_s)
    curve = simulate(_schedule(program))
    rho_end, G_end = float(curve["relative_density"].iloc[-1]), float(curve["grain_size_um"].iloc[-1])
    top = program["segments"][0]["to_C"]
    hold = program["segments"][1]["hold_min"] if len(program["segments"]) > 1 else 0.0
    if p.end_s is None:
        return Design(c, objective, False, program, v["rate_K_per_min"], top, hold, v["pressure_MPa"], float("nan"),
                      rho_end, G_end, best.best_density, converged, str(res.message), int(res.nit), ev.calls + 1, {},
                      problems, curve)
    value = {"time": _schedule(program).end_s / 60.0, "temperature": top, "grain": G_end}[objective]
    if rho_end < c.target_density - DENSITY_TOLERANCE:
        problems.append(f"the chosen schedule reaches {rho_end:.4f}, below the target {c.target_density:g}")
    active = _active(c, bounds, v, top, hold, G_end)
    for name, what in active.items():
        if "search bound" in what:
            problems.append(f"the optimum sits at a search bound: {name} {what}")
    return Design(c, objective, True, program, v["rate_K_per_min"], top, hold, v["pressure_MPa"], value, rho_end,
                  G_end, best.best_density, converged, str(res.message), int(res.nit),
                  ev.calls + 1, active, problems, curve)


def _ending(c: Constraints, v: dict, end_s: float) -> dict:
    """The searched program (ramp at the rate to the hold temperature, hold) ended at ``end_s``:
    within the ramp, a ramp to the temperature reached then, no hold."""
    T0, rate, T_hold, p = c.T_start_C, v["rate_K_per_min"], v["T_hold_C"], v["pressure_MPa"]
    ramp_s = (T_hold - T0) / rate * 60.0
    end_s = max(end_s, 60.0 / rate)          # at least a 1 K ramp (a limit reached at the start)
    if end_s <= ramp_s:
        return program_of(T0, rate, T0 + rate * end_s / 60.0, 0.0, p)
    return program_of(T0, rate, T_hold, (end_s - ramp_s) / 60.0, p)


def _least_end(simulate, c: Constraints, v: dict, end_guess_s: float) -> dict:
    """The program that ends when the target is reached: the root of (density at the end -
    target) in the end time, near the curve's estimate. Ending within the ramp: a ramp to where
    the target is reached, no hold."""
    rate = v["rate_K_per_min"]
    program = lambda s: _ending(c, v, s)   # noqa: E731
    gap = lambda s: float(simulate(_schedule(program(s)))["relative_density"].iloc[-1]) - c.target_density  # noqa: E731
    first = 60.0 * MIN_SPAN_K / rate / 10.0     # a tenth of the shortest ramp: the earliest end
    last = (v["T_hold_C"] - c.T_start_C) / rate * 60.0 + c.max_hold_min * 60.0
    lo, hi = max(first, 0.97 * end_guess_s), min(last, 1.03 * end_guess_s + 60.0)
    if gap(lo) > 0:
        lo = first
    if gap(hi) < 0:
        hi = last
    if gap(lo) >= 0:
        return program(lo)
    if gap(hi) < 0:          # the curve's estimate said reached; the end itself is then the answer
        return program(hi)
    end = optimize.brentq(gap, lo, hi, xtol=END_XTOL_S, maxiter=100)
    # brentq's root is within END_XTOL_S: take its upper side so that the target is met
    return program(min(end + END_XTOL_S, last))


def _active(c: Constraints, bounds: dict, v: dict, top: float, hold: float, grain: float) -> dict:
    """Constraints and bounds the chosen schedule sits on (within BOUND_TOLERANCE of the range)."""
    out = {"target density": f"{c.target_density:g} reached at the schedule's end (by construction)"}
    for name, (lo, hi, option) in bounds.items():
        value = top if name == "T_hold_C" else v[name]
        tol = BOUND_TOLERANCE * (hi - lo)
        if value >= hi - tol:
            out[name] = f"at its upper bound {hi:g} (the constraint {option})"
        elif value <= lo + tol:
            what = "pressureless" if name == "pressure_MPa" else "the search bound"
            out[name] = f"at its lower bound {lo:g} ({what})"
    if hold >= c.max_hold_min * (1.0 - BOUND_TOLERANCE):
        out["hold_min"] = f"at its upper bound {c.max_hold_min:g} (--max-hold, a search bound)"
    if c.max_grain_um is not None and grain >= c.max_grain_um * (1.0 - 10 * BOUND_TOLERANCE):
        out["grain size"] = f"{grain:.4g} um at its limit {c.max_grain_um:g} um (the constraint --max-grain-size)"
    return out


def dem_check(d: Design, runs, band: pd.DataFrame | None = None) -> dict:
    """The DEM check of the chosen schedule (``runs``: a :class:`.dem_check.ProgramDem` of one
    run at the fit's values, at the curve's times): the raw DEM density at the end against the
    reduced model's, its band (``band``: :data:`BAND_COLUMNS`) and the target."""
    from .dem import QUASI_STATIC_KE_EL
    (run,) = runs.runs
    c = dict(runs.summary(), ok=run.ok, error=run.error, folder=str(run.out), target_density=d.constraints.target_density,
             density_end_reduced=float(d.density_end))
    if band is not None:
        c.update(density_end_p05=float(band["relative_density_p05"].iloc[-1]),
                 density_end_p95=float(band["relative_density_p95"].iloc[-1]))
    if run.ok:
        end = float(run.dem[-1])
        c.update(density_end_dem=end, dem_minus_reduced=end - float(d.density_end),
                 reaches_target=bool(end >= d.constraints.target_density), max_ke_el=float(run.max_ke_el),
                 quasi_static=bool(run.max_ke_el < QUASI_STATIC_KE_EL), run_wall_s=float(run.wall_s))
        if band is not None:
            c["inside_band"] = bool(c["density_end_p05"] <= end <= c["density_end_p95"])
    return c


def dem_check_line(c: dict) -> str:
    """The DEM check in one sentence: the numbers and whether the DEM run reaches the target."""
    if not c["ok"]:
        return f"the DEM check failed ({c['folder']}): {c['error']}"
    band = (f", 5-95 % band {c['density_end_p05']:.4f} .. {c['density_end_p95']:.4f}: the DEM "
            f"{'inside' if c['inside_band'] else 'OUTSIDE'} it" if "inside_band" in c else "")
    line = (f"DEM check (scale {c['scale']:g}, raw DEM, no space mapping): density at the end {c['density_end_dem']:.4f}, "
            f"the reduced model's {c['density_end_reduced']:.4f} (DEM - reduced {c['dem_minus_reduced']:+.4f}{band}); "
            f"the DEM run {'reaches' if c['reaches_target'] else 'does NOT reach'} the target {c['target_density']:g}")
    if not c["quasi_static"]:
        line += f"; NOT quasi-static (max kinetic / elastic energy {c['max_ke_el']:.3g})"
    return line


def write_design(d: Design, out, band: pd.DataFrame | None = None, check: dict | None = None, runs=None) -> dict:
    """PROGRAM.toml, curve.csv (+ the band's columns), curve.png, design.json and design.md in
    ``out``; returns their paths. ``band``: :data:`BAND_COLUMNS` at the curve's times; ``check``
    (:func:`dem_check`) and ``runs`` (its :class:`.dem_check.ProgramDem`): the DEM check, its
    curve the column ``relative_density_dem``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {k: out / n for k, n in (("program", "PROGRAM.toml"), ("curve", "curve.csv"), ("figure", "curve.png"),
                                     ("summary", "design.json"), ("report", "design.md"))}
    head = ("liggghts-sinter design: " + ("the chosen schedule" if d.feasible else
            "NOT a result: no schedule reaches the target (the search's best attempt)") +
            f"\nobjective {d.objective}: {OBJECTIVES[d.objective]}")
    paths["program"].write_text(program_toml(d.program, head))
    curve = d.curve[["time_s", "temperature_C", "relative_density", "grain_size_um"]].copy()
    if band is not None:
        missing = [k for k in BAND_COLUMNS if k not in band]
        if missing:
            raise ValueError(f"the band lacks the columns {', '.join(missing)}")
        for k in BAND_COLUMNS:
            curve[k] = np.interp(curve["time_s"], band["time_s"], band[k])
    if check is not None and check["ok"]:
        (run,) = runs.runs
        curve["relative_density_dem"] = np.interp(curve["time_s"], runs.times_s, run.dem)
    curve.to_csv(paths["curve"], index=False)
    summary = d.summary()
    if band is not None:
        summary["density_end_p05"] = float(curve["relative_density_p05"].iloc[-1])
        summary["density_end_p95"] = float(curve["relative_density_p95"].iloc[-1])
    summary["dem_check"] = check
    paths["summary"].write_text(json.dumps(summary, indent=2, default=float) + "\n")
    _figure(d, curve, paths["figure"], check)
    paths["report"].write_text(_markdown(d, summary))
    return paths


def _figure(d: Design, curve: pd.DataFrame, path: Path, check: dict | None = None) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = curve["time_s"] / 60.0
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
    if "relative_density_p05" in curve:
        a.fill_between(t, curve["relative_density_p05"], curve["relative_density_p95"], alpha=0.3, label="5-95 %")
        b.fill_between(t, curve["grain_size_um_p05"], curve["grain_size_um_p95"], alpha=0.3, label="5-95 %")
    a.plot(t, curve["relative_density"], label="predicted")
    if "relative_density_dem" in curve:
        a.plot(t, curve["relative_density_dem"], c="tab:green", label=f"DEM (scale {check['scale']:g}, raw)")
    a.axhline(d.constraints.target_density, ls="--", c="k", lw=0.8, label="target")
    a.set_ylabel("relative density")
    a.legend(loc="lower right")
    a2 = a.twinx()
    a2.plot(t, curve["temperature_C"], c="tab:red", lw=0.8)
    a2.set_ylabel("furnace [°C]", color="tab:red")
    b.plot(t, curve["grain_size_um"], label="predicted")
    if d.constraints.max_grain_um is not None:
        b.axhline(d.constraints.max_grain_um, ls="--", c="k", lw=0.8, label="limit")
    b.set_ylabel("grain size [µm]")
    b.set_xlabel("time [min]")
    b.legend(loc="upper left")
    a.set_title(("designed schedule" if d.feasible else "NO schedule reaches the target (best attempt)")
                + (" - DEM check FAILED" if check is not None and not check["ok"] else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _markdown(d: Design, s: dict) -> str:
    c = d.constraints
    L = [f"# Designed schedule: density {c.target_density:g}, objective {d.objective}", ""]
    if not d.feasible:
        L += ["**No schedule of the search space meets the target under the constraints.** The program written is the "
              "search's best attempt, not a result.", ""]
    L += [f"- {p}" for p in d.problems] + ([""] if d.problems else [])
    L += ["| quantity | value |", "|---|---|",
          f"| objective ({OBJECTIVES[d.objective]}) | {d.objective_value:.4g} {UNITS[d.objective]} |",
          f"| ramp | {c.T_start_C:g} -> {d.top_C:.1f} °C at {d.rate_K_per_min:.3g} K/min |",
          f"| hold | {d.hold_min:.1f} min |", f"| pressure | {d.pressure_MPa:.3g} MPa |",
          f"| total time | {d.total_min:.1f} min |", f"| density at the end | {d.density_end:.4f} |",
          f"| grain size at the end | {d.grain_end_um:.3g} µm |"]
    if "density_end_p05" in s:
        L.append(f"| density at the end, 5-95 % | {s['density_end_p05']:.4f} .. {s['density_end_p95']:.4f} |")
    L += ["", "Constraints and bounds met with equality (active):", ""] + [f"- {k}: {v}" for k, v in d.active.items()]
    L += ["", f"Optimiser: differential evolution (scipy), {'converged' if d.converged else 'NOT converged'}: "
              f"{d.message} ({d.nit} generations, {d.nfev} model runs).", ""]
    c = s.get("dem_check")
    if c is not None:
        L += ["## DEM check", ""]
        if not c["ok"]:
            L += [f"**The DEM check FAILED**: `{c['error']}` (run folder `{c['folder']}`). The numbers above are the "
                  "reduced model's only.", ""]
        else:
            L += [f"The chosen schedule run once by DEM on a reduced specimen of the calibration's powder (scale "
                  f"{c['scale']:g} of Table 1's counts, seed {c['seed']}, green density {c['phi']:.4f}, {c['engine']}; "
                  f"`{c['folder']}`), at the fit's values. The DEM's density is compared raw with the reduced model's "
                  "(no space mapping).", "",
                  "| quantity | value |", "|---|---|",
                  f"| density at the end, DEM | {c['density_end_dem']:.4f} |",
                  f"| density at the end, reduced model | {c['density_end_reduced']:.4f} |",
                  f"| DEM - reduced | {c['dem_minus_reduced']:+.4f} |"]
            if "inside_band" in c:
                L.append(f"| DEM inside the 5-95 % band | {'yes' if c['inside_band'] else 'no'} |")
            L += [f"| DEM reaches the target {c['target_density']:g} | {'yes' if c['reaches_target'] else '**no**'} |",
                  f"| max kinetic / elastic energy | {c['max_ke_el']:.3g} ({'quasi-static' if c['quasi_static'] else 'NOT quasi-static'}) |",
                  f"| wall time of the run | {c['run_wall_s'] / 60:.1f} min |", ""]
    return "\n".join(L)
