"""DEM confirmation of a loop's result: the final parameters and effects run through the DEM
model (loop-kernel's :func:`~.dem.simulate_dem`) on a reduced specimen, on the first fitted
curve's schedule, compared with the measured points and the reduced model (A64)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import materials
from .calibrate import predict
from .measurement import apply_measurement

__all__ = ["dem_confirm", "check_dem_applicable"]

ROOM_MAX_C = 50.0      # the DEM specimen starts at room temperature (loop.dem)


def check_dem_applicable(dataset, curve) -> None:
    """The DEM specimen has Table 1's size distributions and starts at room temperature: refuse
    (ValueError naming why) a dataset whose powder or schedule it cannot represent."""
    from ..specimen.sizes import TABLE1_SIZES
    table = materials.load(dataset.material)
    for t, d in zip(dataset.types, dataset.diameters_um):
        name = table.type(t).name
        if name not in TABLE1_SIZES or abs(TABLE1_SIZES[name]["mean"] - d) > 0.01 * d:
            raise ValueError(f"{dataset.path}: DEM confirmation needs a powder the specimen generator makes (Table 1 "
                             f"sizes); type {t} ({name}) has mean diameter {d:g} um")
    T0 = float(curve.schedule.temperature_C(0.0))
    if T0 > ROOM_MAX_C:
        raise ValueError(f"{dataset.path}: DEM confirmation needs a schedule from room temperature; curve "
                         f"{curve.label!r} starts at {T0:g} degC")


DEM_TIME_SCALE = 4000.0   # as the paper's-case curves (make_cycle_curves.sh): about 5 min a run on one core


def dem_confirm(result, scale: float, out_dir, seed: int = 4, ranks: int = 1,
                time_scale: float = DEM_TIME_SCALE, liggghts=None) -> list[str]:
    """Run the DEM model with ``result``'s final values on its first fitted curve; returns the
    report's markdown lines (RMSE of DEM and reduced model against the measured points)."""
    import time
    from .dem import simulate_dem
    ds = result.dataset
    curve = ds.curve(result.fit_labels[0])
    check_dem_applicable(ds, curve)
    fit = result.final
    effects = fit.effects()
    from .candidates import effect_table
    forward = {k: v for k, v in effects.items() if not effect_table()[k].is_measurement}
    params = {k: v for k, v in fit.forward_params().items() if k != "green_density"}   # the specimen's own
    t0 = time.time()
    liggghts = str(Path(liggghts).resolve()) if liggghts else None     # the runs change folder
    dem = simulate_dem(curve.schedule, ds.material, dict(scale=scale, seed=seed, mass_scale=1e10), params,
                       forward or None, Path(out_dir) / "dem", ranks=ranks, time_scale=time_scale,
                       liggghts=liggghts)
    dem = apply_measurement(dem, effects, float(curve.schedule.temperature_C(0.0)))
    wall = time.time() - t0
    t = curve.data.time_s.to_numpy()
    rho_dem = np.interp(t, dem.time_s.to_numpy(), dem.relative_density.to_numpy())
    rho_red = predict(curve, ds.system(), fit.values, effects).relative_density.to_numpy()
    meas = curve.data.relative_density.to_numpy()
    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))
    dem[["time_s", "temperature_C", "relative_density"]].to_csv(Path(out_dir) / "dem_confirm.csv", index=False)
    return ["## DEM confirmation", "",
            f"Curve {curve.label}, reduced specimen scale {scale} (seed {seed}), {ranks} rank(s), time scale "
            f"{time_scale:g}, {wall:.0f} s; final "
            f"parameters and effects ({', '.join(effects) or 'none'}), the specimen's own green density "
            f"({dem.attrs.get('green_density', float('nan')):.3f}).", "",
            "| model | RMSE vs measured | max \\|Δρ\\| |", "|---|---|---|",
            f"| reduced | {rms(rho_red - meas):.4f} | {np.abs(rho_red - meas).max():.4f} |",
            f"| DEM | {rms(rho_dem - meas):.4f} | {np.abs(rho_dem - meas).max():.4f} |", "",
            f"DEM quasi-static check: max ke_el {dem.attrs.get('max_ke_el', float('nan')):.2e} "
            f"({'quasi-static' if dem.attrs.get('quasi_static') else 'NOT quasi-static'}). Curve: `dem_confirm.csv`.", ""]
