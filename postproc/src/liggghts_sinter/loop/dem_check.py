"""DEM runs of one furnace program on a calibration's powder: the DEM check of a designed schedule
(``liggghts-sinter design --dem-check``) and the DEM runs of a forecast (``predict --dem``).

The runs are the loop's DEM stage's own: a :class:`.confirm.DemTask` each, on a specimen of
:func:`.confirm.dem_powder` made by :func:`.confirm._specimen` at the run's green density, with the
stage's time scales and prelude (:func:`.confirm.dem_schedule`), on :mod:`.runner`'s local pool or
Dask. Their curves are the raw DEM's: compared with the reduced model at the same values, without
the stage's space mapping (which needs measured curves to map on). Use: docs/design.md,
docs/predict.md.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .confirm import DEM_ADAPT_RATE, DEM_TIME_SCALE, OFFSET_TOLERANCE, DemTask, _specimen, dem_powder
from .dataset import Curve

__all__ = ["ProgramRun", "ProgramDem", "program_curve", "first_rate", "run_program", "DEM_SEED", "DEM_DRAWS", "DEM_PREFIX", "REDUCED_PREFIX", "RUNS_FILE"]

DEM_SEED = 4               # the specimen's seed (the loop's DEM stage's default)
DEM_DRAWS = 2              # predict --dem: DEM runs at this many parameter draws besides the fit's values
DEM_PREFIX = "relative_density_dem_"          # predict_dem.csv: the DEM curve of each run that finished
REDUCED_PREFIX = "relative_density_reduced_"  # and the reduced model's at the same values
RUNS_FILE = "runs.csv"     # per run of OUT/dem/: its values, folder, outcome


def first_rate(schedule) -> float | None:
    """The program's first heating rate [K/min] (the DEM prelude heats from room temperature at it),
    None when it never heats."""
    t, T = schedule.temperature_points
    for k in range(len(t) - 1):
        if T[k + 1] > T[k] and t[k + 1] > t[k]:
            return float((T[k + 1] - T[k]) / (t[k + 1] - t[k]) * 60.0)
    return None


def program_curve(schedule, times_s, label: str = "program") -> Curve:
    """A dataset curve of a program without data: the times the DEM curve is wanted at."""
    t = np.asarray(times_s, float)
    data = pd.DataFrame({"time_s": t, "temperature_C": np.asarray(schedule.temperature_C(t), float),
                         "relative_density": np.nan, "pressure_MPa": np.asarray(schedule.pressure_MPa(t), float)})
    return Curve(label=label, path=Path(label), schedule=schedule, rate_K_per_min=first_rate(schedule), data=data,
                 program="segments")


@dataclass
class ProgramRun:
    """One DEM run of the program: at ``values`` (``name``: "fit" or "drawK"), in its folder ``out``;
    ``dem`` the raw DEM curve at the times (None when it failed: ``error``), ``reduced`` the
    reduced model's at the same values."""
    name: str
    values: dict
    out: Path
    reduced: np.ndarray
    phi: float = math.nan          # the green density of its specimen (its values')
    specimen: Path | None = None
    dem: np.ndarray | None = None
    error: str | None = None
    max_ke_el: float = math.nan
    wall_s: float = math.nan

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass
class ProgramDem:
    """The DEM runs of one program: ``times_s``, the ``runs``, how they ran (``phi``: the fit's
    green density, its specimen the first run's)."""
    times_s: np.ndarray
    runs: list
    phi: float
    scale: float
    seed: int
    engine: str
    wall_s: float = 0.0
    settings: dict = field(default_factory=dict)

    @property
    def failed(self) -> list:
        return [r for r in self.runs if not r.ok]

    def failure(self) -> str:
        """One line naming each failed run, its folder and its error."""
        return (f"{len(self.failed)} of {len(self.runs)} DEM run(s) failed: "
                + "; ".join(f"{r.name} in {r.out}: {r.error}" for r in self.failed))

    def table(self) -> pd.DataFrame:
        """time_s and, per run that finished, relative_density_dem_NAME and relative_density_reduced_NAME."""
        out = {"time_s": self.times_s}
        for r in self.runs:
            if r.ok:
                out[DEM_PREFIX + r.name] = r.dem
                out[REDUCED_PREFIX + r.name] = r.reduced
        return pd.DataFrame(out)

    def runs_table(self, names=()) -> pd.DataFrame:
        """One row per run: outcome, folder, final densities, quasi-static measure, wall time and
        the values of ``names``."""
        return pd.DataFrame([{"run": r.name, "ok": r.ok, "error": r.error or "", "folder": str(r.out),
                              "specimen": str(r.specimen or ""), "phi": r.phi,
                              "density_end_dem": float(r.dem[-1]) if r.ok else math.nan,
                              "density_end_reduced": float(r.reduced[-1]), "max_ke_el": r.max_ke_el,
                              "wall_s": r.wall_s, **{k: float(r.values[k]) for k in names if k in r.values}}
                             for r in self.runs])

    def summary(self) -> dict:
        return {"scale": self.scale, "seed": self.seed, "phi": self.phi,
                "specimen": str(self.runs[0].specimen) if self.runs and self.runs[0].specimen else None,
                "engine": self.engine,
                "wall_s": self.wall_s, **self.settings,
                "compared": "raw DEM against the reduced model at the same values (no space mapping)"}


def run_program(cal, schedule, times_s, values: dict, scale: float, out_dir, seed: int = DEM_SEED, liggghts=None,
                jobs: int = 1, dask=None, time_scale: float = DEM_TIME_SCALE, adapt_rate: float = DEM_ADAPT_RATE,
                timeout: float | None = None, log=print) -> ProgramDem:
    """DEM runs of ``schedule`` on the calibration's powder, one per ``values`` entry (name ->
    full values dict), each in ``out_dir/NAME``, on a specimen of scale ``scale`` of Table 1's
    counts at its values' green density (``out_dir/specimen`` at the fit's; one more,
    ``out_dir/specimen_NAME``, for a run whose green density differs from every earlier one's by
    more than OFFSET_TOLERANCE). A run that fails (or whose specimen cannot be made) is a run
    with its error: the others go on."""
    from ..specimen.generator import liggghts_binary
    from .. import materials
    from .runner import open_engine
    t0 = time.time()
    ds = cal.dataset
    out = Path(out_dir).resolve()
    times = np.asarray(times_s, float)
    curve = program_curve(schedule, times)
    powder = dem_powder(ds)
    phi = float(cal.values.get("green_density", ds.green_density))
    runs = [ProgramRun(name, v, out / name, cal.simulate(schedule, v, times).relative_density.to_numpy())
            for name, v in values.items()]
    binary = str(liggghts_binary(liggghts).resolve())
    made = {}                              # phi -> specimen folder, or the error of making it
    for k, r in enumerate(runs):
        r.phi = float(r.values.get("green_density", phi))
        near = next((p for p in made if abs(p - r.phi) <= OFFSET_TOLERANCE), None)
        if near is None:
            near = r.phi
            try:
                made[near] = _specimen(out / ("specimen" if k == 0 else f"specimen_{r.name}"), ds, powder, r.phi,
                                       scale, seed, binary)
            except (RuntimeError, ValueError, OSError) as exc:
                made[near] = f"no specimen at green density {r.phi:.4f}: {exc}"
        if isinstance(made[near], Path):
            r.specimen, r.phi = made[near], near
        else:
            r.error = made[near]
    todo = [r for r in runs if r.ok]
    with open_engine(dask, jobs) as engine:
        res = ProgramDem(times, runs, phi, scale, seed, engine.description,
                         settings=dict(time_scale=time_scale, adapt_rate=adapt_rate, f=powder["f"]))
        material = materials.load(ds.material)
        tasks = [DemTask(model=r.name, step="program", curve=curve, role="program", values=dict(r.values),
                         effects=cal.effects(r.values), specimen=r.specimen, out=r.out, time_scale=time_scale,
                         adapt_rate=adapt_rate, phi=r.phi, material=material, powder=powder, liggghts=binary,
                         timeout=timeout) for r in todo]
        log(f"dem: {len(tasks)} DEM run(s) of the program ({engine.description})")
        for r, o in zip(todo, engine.run(tasks, log=log)):
            if o.ok:
                df, r.max_ke_el, r.wall_s, _ = o.value
                r.dem = df.relative_density.to_numpy(float)
                if not np.all(np.isfinite(r.dem)):
                    r.dem, r.error = None, "the DEM curve is not a number at some times"
            else:
                r.error = o.error
    res.wall_s = time.time() - t0
    return res
