"""The loop's DEM stage: the numbers the loop reports at the end, from DEM runs (A68-A72).

The reduced model drives the search; it does not densify exactly as the DEM specimen does, so the
calibrated values are carried over by an input space mapping (Bandler et al., IEEE Trans. MTT 42
(1994) 2536): *map* — DEM runs at the reduced model's values on the fitted curves give the shift of
log10 δD0 that makes the reduced model densify like the DEM specimen (``iterations`` repeat it;
``refits`` add defect-correction steps, :mod:`.refit`, A71); *run* — DEM at the mapped values on
every fitted and held-out curve, on ``seeds`` specimens (the report's DEM curves are the fresh
ones' mean, A72). Each run starts at room temperature (a heating or loading prelude), a
pressureless specimen's density is corrected for its thermal expansion, the runs are checked
quasi-static and, with ``halving``, converged in the time scale (A19, A70). The DEM specimen
(:func:`dem_powder`): Table 1's size distribution scaled to the dataset's mean diameter, with the
masses, time step and skin scaled so that the time step and quasi-static parameter stay the Table 1
specimen's (A68).
"""
from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize

from .. import materials
from .calibrate import SEP, effects_of, predict, start_values
from .dem import START_MAX_C as ROOM_MAX_C     # a schedule starting at or below it needs no preheating ramp
from .measurement import apply_measurement
from .schedule import Schedule

__all__ = ["dem_powder", "dem_schedule", "dem_confirm", "dem_verdict", "DemStage", "DemTask", "DemRunsFailed", "ROOM_C", "DEM_TIME_SCALE", "DEM_ADAPT_RATE",
           "DEM_ITERATIONS", "DEM_REFITS", "DEM_SEEDS"]

ROOM_C = 20.0              # the DEM specimen's radii are at room temperature
LOADING_S = 300.0          # pressed schedules: the load ramps up at room temperature in 5 min (in.cycle's loading)
DEM_TIME_SCALE = 1000.0    # the DEM runs' least hot time scale (cold: 10x; adapting up to 15x / 100x, A70)
DEM_ADAPT_RATE = 0.4       # [1/s of simulated time] the adaptive time scale's strain rate (0: fixed scales; in.cycle: 0.8)
REFERENCE_RATE = 5.0       # K/min: on fixed scales a pressureless curve heated faster runs at time_scale x REFERENCE_RATE / rate
SIZE_SHAPE_DEFAULT = "Al2O3"   # Table 1 phase whose size distribution shape a powder without one gets (A68)
TABLE1_MASS_SCALE = 1e10   # the cycle's scaling for Table 1 sizes (A30)
TABLE1_DT_REAL = 5e-11
TABLE1_SKIN_M = 5e-7
SHIFT_BOUND = 4.0          # |s| of the mapping in decades of delta D0gb
DEM_ITERATIONS = 1         # space-mapping extractions (A68): the first gives the refit its start
DEM_REFITS = 3             # defect-correction steps after the mapping (A71): they carry the DEM's curve shape over
                           # (the paper's case: dH_gb,12 84 -> 280 kJ/mol), converged on the adaptive time scale (A70)
DEM_SEEDS = 3              # specimens of the run step (A72): the verdict needs agreement beyond one packing's scatter
REPLICA_SEED_STEP = 10     # seed offset between replica specimens (_specimen tries the next seeds when one fails)
GREEN_SHIFT_BOUND = 0.05   # |shift| of the reduced model's green density in the mapping
OFFSET_TOLERANCE = 0.005   # a DEM curve starting farther from the fit's green density gets a specimen at phi - offset


def dem_powder(dataset) -> dict:
    """Phases for the generator and the run's scaling of the dataset's powder: ``phases`` (Table 1
    shapes scaled to the dataset's mean diameters), ``mass_scale``, ``dt_real``, ``skin``, the
    size factor ``f`` (the smallest over the types), ``expansion`` (volume-weighted α [1/K]) and
    ``T_on_K`` (the lowest sintering activation temperature of the type pairs)."""
    from ..specimen.sizes import TABLE1_SIZES
    table = materials.load(dataset.material)
    phases, factors = [], []
    for t, d, vf in zip(dataset.types, dataset.diameters_um, dataset.volume_fractions):
        name = table.type(t).name
        shape = TABLE1_SIZES.get(name, TABLE1_SIZES[SIZE_SHAPE_DEFAULT])
        f = float(d) / shape["mean"]
        factors.append(f)
        phases.append(dict(type=t, name=name, volume_fraction=float(vf), count=shape["count"],
                           **{k: shape[k] * f for k in ("mean", "std", "min", "max")}))
    f = min(factors)
    alpha = float(np.average([table.type(t).values.get("expansion", 0.0) for t in dataset.types],
                             weights=dataset.volume_fractions))
    T_on = min(float(table.pair("Tact", i, j)) for i in dataset.types for j in dataset.types)
    return dict(phases=phases, f=f, expansion=alpha, T_on_K=T_on, mass_scale=TABLE1_MASS_SCALE / f ** 2, dt_real=TABLE1_DT_REAL * f,
                skin=TABLE1_SKIN_M * f)


def dem_schedule(curve) -> tuple[Schedule, float]:
    """(the DEM run's schedule, the process time its prelude adds): the curve's schedule after a
    loading ramp at room temperature (pressed) and a heating ramp from room temperature at the
    curve's first heating rate (a curve starting above ROOM_MAX_C)."""
    s = curve.schedule
    tT, T = s.temperature_points
    tp, p = s.pressure_points
    T0, p0 = float(T[0]), float(p[0])
    room = T0 if T0 <= ROOM_MAX_C else ROOM_C
    pre = [(0.0, room, 0.0)]                                # (t_s, T_C, p_MPa)
    if p0 > 0:
        pre.append((LOADING_S, room, p0))
    if T0 > ROOM_MAX_C:
        rate = float(curve.rate_K_per_min or 0.0)
        if not rate > 0:
            raise ValueError(f"curve {curve.label!r} starts at {T0:g} degC without a heating rate for the DEM "
                             f"run's preheating from {ROOM_C:g} degC")
        pre.append((pre[-1][0] + (T0 - ROOM_C) / rate * 60.0, T0, p0))
    if len(pre) == 1:
        return s, 0.0
    t0 = pre[-1][0]                                         # the prelude ends at the curve's first breakpoint
    temps = [(a, b) for a, b, _ in pre] + [(t0 + a, b) for a, b in zip(tT[1:], T[1:])]
    press = [(a, c) for a, _, c in pre] + [(t0 + a, b) for a, b in zip(tp[1:], p[1:])]
    return Schedule([a for a, _ in temps], [b for _, b in temps], pressure_points=press), t0


@dataclass
class DemRun:
    model: str                 # "before" / "after"
    step: str                  # "map" / "iterationK" / "refitK" / "run" / "halving" / "quarter"
    curve: str
    role: str
    curve_df: pd.DataFrame     # the DEM curve at the data's times: time_s, relative_density
    max_ke_el: float
    wall_s: float
    phi: float
    steps: int = 0
    replica: int = 0           # the run step's specimen: 0 the refit's, k > 0 seed + REPLICA_SEED_STEP k (A72)


@dataclass
class DemStage:
    points: pd.DataFrame                    # curve, role, measured, before_dem, after_dem (+ reduced before/after)
    mapping: dict                           # model -> dict(shift, offset, rmse_unmapped, rmse_mapped)
    runs: list = field(default_factory=list)
    halving: dict | None = None
    wall_s: float = 0.0
    settings: dict = field(default_factory=dict)


def _pair_key(dataset) -> str:
    return f"log10_dD0_ref_{dataset.pair}"


def curve_time_scale(curve, time_scale: float, adapt_rate: float = 0.0) -> float:
    """The hot time scale of a curve's DEM run: ``time_scale``; on fixed scales (``adapt_rate`` 0)
    divided by rate / REFERENCE_RATE for a pressureless curve heated faster, so every curve shrinks
    at the same simulated strain rate and the punch servo lags each by the same stress (A68; the
    adaptive scale does that by itself, A70)."""
    rate = float(curve.rate_K_per_min or 0.0)
    if not adapt_rate > 0 and curve.schedule.pressureless and rate > REFERENCE_RATE:
        return time_scale * REFERENCE_RATE / rate
    return time_scale


@dataclass(frozen=True, eq=False)     # eq=False: hashed by identity (its dicts do not hash)
class DemTask:
    """One DEM run of the stage, everything it needs in one picklable object (the local pool and
    Dask workers run it alike, :mod:`.runner`): ``curve`` (its schedule, data times and label),
    the loaded ``material`` table, the fit's ``values`` and ``effects``, the ``specimen`` folder,
    its own folder ``out``, the least hot ``time_scale`` (before :func:`curve_time_scale`) and
    ``adapt_rate``, the ``powder`` scaling (:func:`dem_powder`), the binary, ranks and an optional
    ``timeout`` [s]; ``model``, ``step``, ``role``, ``phi``, ``replica`` label the run."""
    model: str
    step: str
    curve: object
    role: str
    values: dict
    effects: dict
    specimen: Path
    out: Path
    time_scale: float
    adapt_rate: float
    phi: float
    material: materials.MaterialTable
    powder: dict
    liggghts: str
    ranks: int = 1
    replica: int = 0
    timeout: float | None = None

    @property
    def name(self) -> str:
        return f"{self.model}/{self.out.name}"

    def run(self) -> tuple:
        return _run_dem(self)

    def dem_run(self, value: tuple) -> DemRun:
        df, ke, wall, steps = value
        return DemRun(self.model, self.step, self.curve.label, self.role, df, ke, wall, self.phi, steps, self.replica)


class DemRunsFailed(RuntimeError):
    """DEM runs of a batch failed (after every run of it finished): ``failed`` the outcomes."""

    def __init__(self, failed: list, total: int):
        self.failed = failed
        super().__init__(f"{len(failed)} of {total} DEM runs failed (the others finished; each run's folder kept): "
                         + "; ".join(f"{o.task.model} {o.task.step} {o.task.curve.label!r} in {o.task.out}: {o.error}"
                                     for o in failed))


def _run_dem(task: DemTask) -> tuple:
    """The DEM run of a :class:`DemTask` with the fit's values and effects (least hot time scale
    :func:`curve_time_scale` of its time scale, adapting at its rate, A70): (curve at the data's
    times, max ke_el over the data window, wall s, steps)."""
    from .candidates import effect_table
    from .dem import simulate_dem
    table = effect_table()
    curve, powder, effects = task.curve, task.powder, task.effects
    forward = {k: v for k, v in effects.items() if not table[k].is_measurement}
    params = {k: v for k, v in task.values.items() if SEP not in k and k != "green_density"}
    schedule, t_pre = dem_schedule(curve)
    dem = simulate_dem(schedule, task.material, task.specimen, params, forward or None, task.out, ranks=task.ranks,
                       liggghts=task.liggghts, time_scale=curve_time_scale(curve, task.time_scale, task.adapt_rate),
                       mass_scale=powder["mass_scale"], dt_real=powder["dt_real"], skin=powder["skin"],
                       adapt={"rate": task.adapt_rate} if task.adapt_rate > 0 else None, timeout=task.timeout)
    if schedule.pressureless:            # the compact expands as a whole (module docstring, A68)
        dem = dem.assign(relative_density=dem.relative_density / (1.0 + powder["expansion"] * (dem.specimen_C - ROOM_C)) ** 3)
    window = dem[dem.time_s >= t_pre]
    if schedule.pressureless:            # from the row after the contacts start to sinter (module docstring)
        window = window[window.specimen_C + 273.15 >= powder["T_on_K"]].iloc[1:]
    ke = float(window.ke_el.max()) if len(window) else float("nan")
    dem = dem.assign(time_s=dem.time_s - t_pre)
    dem = apply_measurement(dem, effects, float(curve.schedule.temperature_C(0.0)))
    t = curve.data.time_s.to_numpy()
    rho = np.interp(t, dem.time_s.to_numpy(), dem.relative_density.to_numpy())
    return (pd.DataFrame({"time_s": t, "relative_density": rho}), ke, float(dem.attrs.get("wall_s", float("nan"))),
            int(dem.attrs.get("steps", 0)))


SPECIMEN_TRIES = 3         # seeds tried for a specimen that passes its checks (small ones fail uniformity by chance)


def _specimen(folder, dataset, powder, phi, scale, seed, liggghts) -> Path:
    """A generated specimen at ``phi`` that passes its checks: ``seed``, else the next seeds; below
    DILUTE_BELOW_PHI a diluted jammed one (A69)."""
    from ..specimen.dilution import DILUTE_BELOW_PHI
    from ..specimen.generator import generate
    failed = []
    for k in range(SPECIMEN_TRIES):
        where = Path(folder) if k == 0 else Path(f"{folder}_seed{seed + k}")
        res = generate(where, dataset.material, powder["phases"], scale=scale, seed=seed + k, phi=phi,
                       mass_scale=powder["mass_scale"], variables={"skin": powder["skin"]}, log=lambda *a: None,
                       liggghts=liggghts, dilute=phi < DILUTE_BELOW_PHI)
        if res["ok"]:
            return where
        failed.append(f"seed {seed + k}: " + ", ".join(c for c in ("relaxed", "isotropic", "uniform") if not res.get(c, True)))
    raise RuntimeError(f"no DEM specimen at phi {phi:.4f} passed its checks ({'; '.join(failed)}; {folder}/checks.json)")


def _seed_of(folder, seed: int) -> int:
    """The seed of a specimen :func:`_specimen` made asking for ``seed``: a later one when that
    failed its checks (the folder's ``_seedN`` suffix)."""
    found = re.search(r"_seed(\d+)$", Path(folder).name)
    return int(found.group(1)) if found else seed


def _map_shift(dataset, curves, dem_curves, values, effects, key) -> dict:
    """The shift s of ``key`` (and, beside it, of the green density) that makes the reduced model
    reproduce the DEM curves: bounded least squares; the RMSE before and after it."""
    system = dataset.system()
    g = float(values.get("green_density", dataset.green_density))

    def resid(x):
        s, dg = x
        out = []
        for c, d in zip(curves, dem_curves):
            v = dict(values, green_density=float(np.clip(g + dg, 0.3, 0.949)))
            v[key] = values[key] + s
            try:
                model = predict(c, system, v, effects).relative_density.to_numpy()
            except ValueError:            # a shift the kernel refuses (a constant beyond its bound): no match
                model = 1.0 + d.relative_density.to_numpy()
            out.append(model - d.relative_density.to_numpy())
        return np.concatenate(out)

    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))   # noqa: E731
    dg0 = float(np.mean([d.relative_density.iloc[0] for d in dem_curves])) - float(
        np.mean([predict(c, system, values, effects).relative_density.iloc[0] for c in curves]))
    start = min((np.array([s0, np.clip(dg0, -GREEN_SHIFT_BOUND, GREEN_SHIFT_BOUND)]) for s0 in np.arange(-3.0, 3.01, 1.0)),
                key=lambda x: rms(resid(x)))              # coarse start: the fit is not convex far out
    best = optimize.least_squares(resid, start, bounds=([-SHIFT_BOUND, -GREEN_SHIFT_BOUND], [SHIFT_BOUND, GREEN_SHIFT_BOUND]),
                                  x_scale=[0.1, 0.005], xtol=1e-6)
    return dict(shift=float(best.x[0]), green_shift=float(best.x[1]), rmse_unmapped=rms(resid([0.0, 0.0])),
                rmse_mapped=rms(resid(best.x)), at_bound=bool(abs(best.x[0]) > SHIFT_BOUND - 0.01))


def dem_confirm(result, scale: float, out_dir, seed: int = 4, ranks: int = 1, jobs: int = 2,
                time_scale: float = DEM_TIME_SCALE, adapt_rate: float = DEM_ADAPT_RATE, liggghts=None, halving: bool = True,
                iterations: int = DEM_ITERATIONS, refits: int = DEM_REFITS, seeds: int = DEM_SEEDS,
                dask=None, timeout: float | None = None, log=print) -> DemStage:
    """The DEM stage of a loop result (see the module): map, then run every curve, for the
    baseline and (when an effect was found) the final fit. ``jobs`` DEM runs at a time, on the
    local pool or, with ``dask`` (a :func:`.runner.parse_target`), on Dask (:mod:`.runner`);
    ``timeout`` [s] bounds each run. ``refits``: defect-correction steps after the mapping
    (:mod:`.refit`, A71), each one DEM run per fitted curve and model. ``seeds``: specimens of the
    run step (A72), the first the refit's. A batch with failed runs raises
    :class:`DemRunsFailed` once all its runs finished (no average leaves a run out)."""
    from .runner import open_engine
    with open_engine(dask, jobs) as engine:
        return _dem_stage(result, scale, out_dir, seed, ranks, jobs, time_scale, adapt_rate, liggghts, halving,
                          iterations, refits, seeds, engine, timeout, log)


def _dem_stage(result, scale, out_dir, seed, ranks, jobs, time_scale, adapt_rate, liggghts, halving, iterations,
               refits, seeds, engine, timeout, log) -> DemStage:
    from .refit import refit_step
    from ..specimen.generator import liggghts_binary
    from .dem import HALVING_TOLERANCE
    t_start = time.time()
    ds = result.dataset
    liggghts = str(liggghts_binary(liggghts).resolve())
    powder = dem_powder(ds)
    material = materials.load(ds.material)          # once: every task carries the loaded table
    out = Path(out_dir).resolve() / "dem"
    fit_curves = [ds.curve(k) for k in result.fit_labels]
    val_curves = [ds.curve(k) for k in result.validate_labels]
    key = _pair_key(ds)
    fits = {"before": result.baseline} if not result.chosen else {"before": result.baseline, "after": result.final}
    if not time_scale > 0:
        raise ValueError(f"the DEM stage's time_scale must be > 0, got {time_scale!r}")
    if not adapt_rate >= 0:
        raise ValueError(f"the DEM stage's adapt_rate must be >= 0 [1/s] (0: fixed time scales), got {adapt_rate!r}")
    if int(seeds) != seeds or seeds < 1:
        raise ValueError(f"the DEM stage's seeds (specimens of the run step) must be an integer >= 1, got {seeds!r}")
    stage = DemStage(points=pd.DataFrame(), mapping={}, settings=dict(scale=scale, seed=seed, ranks=ranks, jobs=jobs,
                                                                        time_scale=time_scale, adapt_rate=adapt_rate,
                                                                        f=powder["f"], seeds=int(seeds),
                                                                        engine=engine.description))

    def batch(tasks: list[DemTask]) -> None:
        """Run the tasks (the longest first) and append their DemRuns; failed runs: DemRunsFailed
        after the batch."""
        order = sorted(tasks, key=lambda t: (t.time_scale, t.adapt_rate))      # the longest first
        outcomes = engine.run(order, log=log)
        stage.runs.extend(o.task.dem_run(o.value) for o in outcomes if o.ok)
        failed = [o for o in outcomes if not o.ok]
        if failed:
            raise DemRunsFailed(failed, len(outcomes))

    def task(model, step, curve, role, fit_values, fit, specimen, refine=1, phi=None, replica=0) -> DemTask:
        """One DEM run; ``refine`` k: every time scale bound and the adaptive rate / k (A19, A70);
        ``replica`` k > 0: on the k-th further specimen (A72)."""
        return DemTask(model=model, step=step, curve=curve, role=role, values=dict(fit_values), replica=replica,
                       effects=effects_of(fit_values, fit.effects()),   # the effect parameters of these values
                       specimen=Path(specimen),
                       out=out / model / (f"{step}_{_slug(curve.label)}" + (f"_replica{replica}" if replica else "")),
                       time_scale=time_scale / refine, adapt_rate=adapt_rate / refine,
                       phi=float(fit.values.get("green_density", ds.green_density)) if phi is None else phi,
                       material=material, powder=powder, liggghts=liggghts, ranks=ranks, timeout=timeout)

    # 1. map: DEM at the reduced model's values on the fitted curves, one specimen per model (its green density)
    specimens = {name: _specimen(out / name / "specimen", ds, powder, float(fit.values.get("green_density", ds.green_density)),
                                 scale, seed, liggghts) for name, fit in fits.items()}
    tasks = [task(name, "map", c, "fitted", fit.values, fit, specimens[name]) for name, fit in fits.items() for c in fit_curves]
    log(f"dem: mapping, {len(tasks)} DEM runs ({engine.description})")
    batch(tasks)
    # 2. run: the mapped values on every curve (+ the final model's first fitted curve at half the
    # time scale). With iterations > 1 the aggressive space-mapping step comes first, on the fitted
    # curves only: the shift s_k re-extracted from the DEM runs at p_k gives p_{k+1} = p* - s_k (A68)
    specs, mapped = {}, {}
    for name, fit in fits.items():
        dems = [r.curve_df for c in fit_curves for r in stage.runs if r.model == name and r.step == "map" and r.curve == c.label]
        mp = _map_shift(ds, fit_curves, dems, fit.values, fit.effects(), key)
        mp["phi"] = float(fit.values.get("green_density", ds.green_density))
        mp["offset"] = float(np.mean([d.relative_density.iloc[0] for d in dems]) - mp["phi"])
        mp["iterations"] = [dict(shift=mp["shift"], rmse_mapped=mp["rmse_mapped"])]
        stage.mapping[name] = mp
        log(f"dem: {name}: shift {mp['shift']:+.3f} decades, first point - phi {mp['offset']:+.4f}; reduced vs DEM "
            f"RMSE {mp['rmse_unmapped']:.4f} -> {mp['rmse_mapped']:.4f}")
        specs[name] = specimens[name]
        if abs(mp["offset"]) > OFFSET_TOLERANCE:     # e.g. a pressed curve: the loading ramp compacts the specimen
            mp["phi"] -= mp["offset"]
            specs[name] = _specimen(out / name / "specimen_run", ds, powder, mp["phi"], scale, seed, liggghts)
        mapped[name] = dict(fit.values, **{key: fit.values[key] - mp["shift"]})
    for k in range(1, max(1, iterations)):
        step = f"iteration{k}"
        batch([task(name, step, c, "fitted", mapped[name], fit, specs[name], phi=stage.mapping[name]["phi"])
               for name, fit in fits.items() for c in fit_curves])
        for name, fit in fits.items():
            dems = [r.curve_df for c in fit_curves for r in stage.runs if r.model == name and r.step == step and r.curve == c.label]
            again = _map_shift(ds, fit_curves, dems, mapped[name], fit.effects(), key)
            mp = stage.mapping[name]
            mp["iterations"].append(dict(shift=again["shift"], rmse_mapped=again["rmse_mapped"]))
            # P(D(p_k)) = p_k + s_k, so p_k - (P(D(p_k)) - p*) = p* - s_k: a fixed point of p = p* - s(p)
            mp["shift"], mp["at_bound"] = float(again["shift"]), mp["at_bound"] or again["at_bound"]
            mapped[name] = dict(fit.values, **{key: fit.values[key] - mp["shift"]})
            log(f"dem: {name}: iteration {k}: shift at the mapped values {again['shift']:+.3f} decades -> "
                f"log10 dD0 = p* {-mp['shift']:+.3f}")
    # 3. refit (output space mapping, A71): the DEM curves at p_k correct the reduced model, which
    # is calibrated again on the data: p_k+1
    for k in range(1, max(0, refits) + 1):
        step = f"refit{k}"
        batch([task(name, step, c, "fitted", mapped[name], fit, specs[name], phi=stage.mapping[name]["phi"])
               for name, fit in fits.items() for c in fit_curves])
        for name, fit in fits.items():
            dems = [r.curve_df for c in fit_curves for r in stage.runs if r.model == name and r.step == step and r.curve == c.label]
            new, rmse = refit_step(ds, fit_curves, fit, dems, mapped[name], start_values(ds, fit.values["T_ref_K"]),
                                   noise=ds.sigma)
            varied = {v: float(new.values[v]) for v in new.result.var_names}
            stage.mapping[name].setdefault("refits", []).append(dict(values={v: float(mapped[name][v]) for v in varied},
                                                                    dem_rmse=rmse))
            mapped[name] = dict(mapped[name], **varied)
            log(f"dem: {name}: refit {k}: DEM RMSE on the fitted curves {rmse:.4f} -> "
                + ", ".join(f"{v} {x:.6g}" for v, x in varied.items()))
    tasks = []
    for name, fit in fits.items():
        shown = stage.mapping[name]["refits"][-1]["values"] if stage.mapping[name].get("refits") else (f"dH_gb_{ds.pair}", key)
        stage.mapping[name]["run_values"] = {k: float(mapped[name][k]) for k in shown if k in mapped[name]}
        replicas = [specs[name]] + [_specimen(out / name / f"specimen_replica{k}", ds, powder, stage.mapping[name]["phi"],
                                              scale, seed + REPLICA_SEED_STEP * k, liggghts) for k in range(1, int(seeds))]
        stage.settings.setdefault("replica_seeds", {})[name] = [_seed_of(p, seed + REPLICA_SEED_STEP * k)
                                                               for k, p in enumerate(replicas)]
        tasks += [task(name, "run", c, role, mapped[name], fit, spec, phi=stage.mapping[name]["phi"], replica=k)
                  for k, spec in enumerate(replicas)
                  for c, role in [(c, "fitted") for c in fit_curves] + [(c, "held-out") for c in val_curves]]
        if halving and name == list(fits)[-1]:
            tasks.append(task(name, "halving", fit_curves[0], "fitted", mapped[name], fit, specs[name], refine=2,
                              phi=stage.mapping[name]["phi"]))
    log(f"dem: {len(tasks)} DEM runs with the mapped values ({engine.description})")
    batch(tasks)
    half = [r for r in stage.runs if r.step == "halving"]
    if half:
        # a halved run that fails the check is followed by one at a quarter: a small specimen's final
        # rho_rel scatters by up to ~0.01 between runs (a late pore closing or not, A68), so the run is
        # converged when either refinement agrees with it, not converged when neither does
        h = half[0]
        full = next(r for r in stage.runs if r.model == h.model and r.step == "run" and r.curve == h.curve and r.replica == 0)
        final = lambda r: float(r.curve_df.relative_density.iloc[-1])   # noqa: E731
        change = abs(final(h) - final(full))
        stage.halving = dict(model=h.model, curve=h.curve, change=change, quarter_change=None, ok=change < HALVING_TOLERANCE)
        if not stage.halving["ok"]:
            fit = fits[h.model]
            log(f"dem: halving moved the final rho_rel by {change:.4f}: once more at a quarter of the time scale")
            batch([task(h.model, "quarter", fit_curves[0], "fitted", mapped[h.model], fit, specs[h.model], refine=4,
                        phi=stage.mapping[h.model]["phi"])])
            quarter = abs(final(stage.runs[-1]) - final(full))
            stage.halving.update(quarter_change=quarter, ok=quarter < HALVING_TOLERANCE)
    stage.runs.sort(key=lambda r: (0 if r.step == "map" else 1 if r.step.startswith("iteration") else
                                   2 if r.step.startswith("refit") else 3 if r.step == "run" else 4, r.step, r.replica, r.model))
    stage.points = _points(result, stage)
    _check_refits_settled(result, stage)
    stage.wall_s = time.time() - t_start
    return stage


def _check_refits_settled(result, stage) -> None:
    """The refit's last step settled when the run's fitted DEM RMSE on the refit's specimen
    (replica 0) is not above the best step's (each step's is that of the DEM at its starting
    values, A71): mapping[model]["run_rmse"], ["refit_settled"]."""
    if not any(m.get("refits") for m in stage.mapping.values()):
        return
    table = replica_table(result, stage)
    first = table[table.replica == 0].iloc[0]
    for name, m in stage.mapping.items():
        if m.get("refits"):
            m["run_rmse"] = float(first.fitted_before if name == "before" else first.fitted_after)
            m["refit_settled"] = bool(m["run_rmse"] <= min(r["dem_rmse"] for r in m["refits"]))


def _slug(label: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in label)


def judged_replicas(stage) -> list[int]:
    """The replica specimens the report's DEM numbers come from (A72): the fresh ones (k > 0),
    which the refit did not see; the refit's (0) only when there is no other."""
    reps = sorted({r.replica for r in stage.runs if r.step == "run"})
    return [k for k in reps if k > 0] or reps[:1]


def _dem_column(result, stage, name, replicas=None) -> np.ndarray:
    """The model's run-step DEM curves at every point of ``result.points``: the mean over
    ``replicas`` (default :func:`judged_replicas`, A72); NaN where a curve has no run."""
    pts = result.points
    model = name if name in stage.mapping else "before"
    replicas = judged_replicas(stage) if replicas is None else list(replicas)
    col = np.full(len(pts), np.nan)
    for label in pts.curve.unique():
        runs = [r for r in stage.runs if r.step == "run" and r.model == model and r.curve == label and r.replica in replicas]
        if runs:
            sel = (pts.curve == label).to_numpy()
            col[sel] = np.mean([np.interp(pts.time_s[sel], r.curve_df.time_s, r.curve_df.relative_density)
                                for r in runs], axis=0)
    return col


def _points(result, stage) -> pd.DataFrame:
    """Every point of the fitted and held-out curves: measured, reduced before/after, DEM
    before/after (the mean over the judged replica specimens, A72)."""
    return result.points.assign(before_dem=_dem_column(result, stage, "before"),
                                after_dem=_dem_column(result, stage, "after"))


def replica_table(result, stage) -> pd.DataFrame:
    """Per replica specimen of the run step (A72): its seed, whether the refit ran on it, the DEM
    RMSE against the data before / after on the fitted and the held-out points, and the held-out
    ratio after / before."""
    pts = result.points
    rms = lambda x: float(np.sqrt(np.nanmean(x ** 2))) if np.isfinite(x).any() else float("nan")   # noqa: E731
    made = stage.settings.get("replica_seeds", {})          # model -> the seed of each replica's specimen
    rows = []
    for k in sorted({r.replica for r in stage.runs if r.step == "run"}):
        seeds = sorted({m[k] for m in made.values() if k < len(m)}) or [stage.settings.get("seed", 0) + REPLICA_SEED_STEP * k]
        row = {"replica": k, "seed": " / ".join(str(x) for x in seeds),
               "specimen": "the refit's" if k == 0 else "fresh"}
        for name in ("before", "after"):
            res = _dem_column(result, stage, name, [k]) - pts.measured.to_numpy()
            for role, key in (("fitted", "fitted"), ("held-out", "held_out")):
                row[f"{key}_{name}"] = rms(res[(pts.role == role).to_numpy()])
        row["held_out_ratio"] = row["held_out_after"] / row["held_out_before"]
        rows.append(row)
    return pd.DataFrame(rows)


def dem_tables(result, stage) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(before/after table of the DEM runs per curve and pooled by role, the table of the runs)."""
    from .report import before_after_table
    p = stage.points
    table = before_after_table(p.assign(residual_before=p.before_dem - p.measured,
                                        residual_after=p.after_dem - p.measured))
    runs = pd.DataFrame([{"model": r.model, "step": r.step, "replica": r.replica, "curve": r.curve, "role": r.role, "phi": r.phi,
                          "final_rho": float(r.curve_df.relative_density.iloc[-1]), "max_ke_el": r.max_ke_el,
                          "steps": r.steps, "wall_s": r.wall_s} for r in stage.runs])
    return table, runs


def _unsettled_refits(stage) -> list[str]:
    """A sentence per model whose refit did not settle (:func:`_check_refits_settled`)."""
    return [f"The refit of '{name}' did not settle (its last step raised the fitted DEM RMSE from "
            f"{min(r['dem_rmse'] for r in m['refits']):.4f} to {m['run_rmse']:.4f})"
            for name, m in stage.mapping.items() if m.get("refit_settled") is False]


def dem_verdict(result, stage) -> str | None:
    """One line: does the DEM confirm the chosen effect on the held-out curves (its RMSE falls to
    <= H_GAIN of the baseline's, the search's acceptance, A62), and is it converged in the time
    scale? With replica specimens (A72) the ratio is that of the mean curves of the fresh ones (the
    refit calibrated on the first, so its held-out error is biased), and confirmed / not confirmed
    needs every fresh specimen's own ratio on the same side of H_GAIN: otherwise undecided. None
    without an effect or held-out curves."""
    from .select import H_GAIN
    if not result.chosen or not result.validate_labels:
        return None
    table, _ = dem_tables(result, stage)
    row = table[table.curve == "all held-out"].iloc[0]
    ratio = float(row.rmse_after / row.rmse_before)
    judged = judged_replicas(stage)
    each = []
    if any(k > 0 for k in judged):
        reps = replica_table(result, stage)
        each = reps[reps.replica.isin(judged)].held_out_ratio.tolist()
    line = (f"From DEM runs, {' + '.join(result.chosen)} changes the held-out RMSE by x{ratio:.2f} "
            f"({row.rmse_before:.4f} -> {row.rmse_after:.4f}"
            + (f", the mean curves of {len(each)} specimen(s) the refit did not see; each alone x"
               + " / x".join(f"{r:.2f}" for r in each) if each else "") + "): ")
    if not all((r <= H_GAIN) == (ratio <= H_GAIN) for r in each):
        line += f"undecided (the specimens disagree about the search's acceptance, <= x{H_GAIN:g})"
    else:
        line += "confirmed" if ratio <= H_GAIN else f"NOT confirmed by the DEM (the search's acceptance: <= x{H_GAIN:g})"
    for message in _unsettled_refits(stage):
        line += f"; {message[0].lower()}{message[1:]} (A71)"
    if stage.halving and not stage.halving["ok"]:
        h = stage.halving
        line += (f"; the DEM runs are not converged in the time scale (halving moves a final rho_rel by {h['change']:.4f}"
                 + (f", a quarter by {h['quarter_change']:.4f})" if h.get("quarter_change") is not None else ")"))
    return line + "."


def dem_section(result, stage) -> list[str]:
    """The report's markdown of the DEM stage (its numbers lead the report, A68)."""
    from .dem import QUASI_STATIC_KE_EL
    from .report import md_table
    table, runs = dem_tables(result, stage)
    st = stage.settings
    maps = pd.DataFrame([{"model": k, "shift Δlog10 δD0": m["shift"],
                          "shift by iteration": ", ".join(f"{it['shift']:+.3f}" for it in m.get("iterations", [])),
                          "reduced green shift": m["green_shift"],
                          "DEM first point − φ": m["offset"],
                          "specimen φ": m["phi"], "reduced vs DEM RMSE, unmapped": m["rmse_unmapped"],
                          "mapped": m["rmse_mapped"], "at bound": "yes" if m["at_bound"] else "-"}
                         for k, m in stage.mapping.items()])
    worst = float(runs[~runs.step.isin(["halving", "quarter"])].max_ke_el.max())
    from .dem import ADAPT_MAX_COLD_FACTOR, ADAPT_MAX_FACTOR, COLD_FACTOR
    rate, ts = float(st.get("adapt_rate", 0.0)), st["time_scale"]
    scales = (f"time scale adapting to a strain rate of {rate:g} 1/s of simulated time (A70), at least "
              f"{ts:g} hot / {COLD_FACTOR * ts:g} cold, at most {ADAPT_MAX_FACTOR * ts:g} / "
              f"{ADAPT_MAX_COLD_FACTOR * ts:g}" if rate > 0 else
              f"time scale {ts:g} hot / {COLD_FACTOR * ts:g} cold (pressureless curves heated "
              f"faster than {REFERENCE_RATE:g} K/min: × {REFERENCE_RATE:g}/rate)")
    reps = replica_table(result, stage)
    engine = st.get("engine") or f"{st['jobs']} at a time"
    which = (f"reduced specimens (scale {st['scale']}, the seeds of the replica table below" if len(reps) > 1 else
             f"a reduced specimen (scale {st['scale']}, seed {reps.seed.iloc[0] if len(reps) else st['seed']}")
    L = ["## Before / after from DEM runs", "",
         f"Every number of this table comes from DEM runs (A68): {which}, "
         f"sizes × {st['f']:.3g} of Table 1's shape), {scales}, {st['ranks']} rank(s) a run, {engine}; "
         f"{len(runs)} runs in {stage.wall_s / 60:.1f} min. The reduced model's values carried over by the "
         "space mapping below.", "",
         md_table(table), ""]
    if len(reps) > 1:
        finals = runs[runs.step == "run"].groupby(["model", "curve"]).final_rho.agg(lambda x: x.max() - x.min())
        L += [f"Replica specimens (A72): the run step on {len(reps)} specimens of the same packing fraction (seeds "
              f"{', '.join(reps.seed)}); the refit calibrated on the first, so the table above is "
              f"the mean curve of the {len(judged_replicas(stage))} fresh one(s). The final ρ_rel differs between the "
              f"specimens by {finals.min():.4f}–{finals.max():.4f} (by curve and model):", "", md_table(reps), ""]
    L += [f"Quasi-static: max kinetic / elastic energy over the data windows {worst:.2e} "
         f"({'quasi-static' if worst < QUASI_STATIC_KE_EL else 'NOT quasi-static'}, limit {QUASI_STATIC_KE_EL:g})."]
    if stage.halving:
        h = stage.halving
        what = "its bounds and the adaptive rate" if rate > 0 else "hot and cold"
        line = f"Halving the time scale ({what}; {h['model']}, {h['curve']}) moves the final ρ_rel by {h['change']:.4f}"
        if h.get("quarter_change") is None:
            line += " (< 0.005: converged)."
        elif h["ok"]:
            line += (f"; a quarter of it by {h['quarter_change']:.4f} (< 0.005): converged — the halved run's change "
                     "is the small specimen's scatter between runs, not a time-scale error.")
        else:
            line += f", a quarter of it by {h['quarter_change']:.4f} (>= 0.005): NOT converged in the time scale."
        L += [line]
    L += ["", "Space mapping, reduced model → DEM (DEM at the reduced model's values on the fitted curves; the "
          "reduced model refitted to them in log10 δD0 and its green density; a further iteration re-extracts the "
          "shift from DEM runs at the mapped values, p_k+1 = p* − s_k; the RMSE columns are the first "
          "extraction's):", "", md_table(maps), "",
          "DEM runs (`dem/`, curves in `dem_points.csv`):", "", md_table(runs), ""]
    refits = [dict(model=k, step=f"refit {n}", **r["values"], **{"DEM RMSE, fitted": r["dem_rmse"]})
              for k, m in stage.mapping.items() for n, r in enumerate(m.get("refits", []), 1)]
    if refits:
        refits += [dict(model=k, step="run", **m["run_values"],
                        **{"DEM RMSE, fitted": m.get("run_rmse", float("nan"))})
                   for k, m in stage.mapping.items()]
        L[-1:-1] = ["", "Refit (output space mapping, A71): at each step's values the DEM curves of the fitted curves "
                    "(their RMSE against the data in the last column) correct the reduced model, which is calibrated "
                    "again on the data; the last row's values are those of the table above (settled when its RMSE "
                    "is not above the best step's):", "",
                    md_table(pd.DataFrame(refits))]
        L[-1:-1] = [f"{message}." for message in _unsettled_refits(stage)]
    return L
