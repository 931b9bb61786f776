"""The forecast of a furnace program (``liggghts-sinter predict``): relative density against
process time with the curve at the fit's values, the median, the predictive and parameter bands
and a measured curve where given (the furnace temperature on the right axis); below, the same
about the curve at the fit's values, where bands a percent wide can be seen. With ``predict --dem``
the DEM runs' curves (raw, at the fit's values and at parameter draws) are drawn too."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..loop.dem_check import DEM_PREFIX
from .common import pyplot, save_figure

__all__ = ["plot_forecast"]


def plot_forecast(table: pd.DataFrame, path_png, measured: pd.DataFrame | None = None,
                  dem: pd.DataFrame | None = None) -> None:
    """``table``: a forecast (loop.calibration.FORECAST_COLUMNS); ``measured``: time_s, relative_density;
    ``dem``: time_s and relative_density_dem_NAME per DEM run (predict_dem.csv)."""
    plt = pyplot()
    fig, (ax, dev) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    t = table.time_s / 60.0
    for a, base in ((ax, 0.0), (dev, table.relative_density_fit)):
        a.fill_between(t, table.relative_density_pred_p05 - base, table.relative_density_pred_p95 - base,
                       color="tab:blue", alpha=0.2, lw=0, label="5-95 % predictive (parameters + residual scatter)")
        a.fill_between(t, table.relative_density_p05 - base, table.relative_density_p95 - base, color="tab:blue",
                       alpha=0.45, lw=0, label="5-95 % parameters")
        a.plot(t, table.relative_density_median - base, color="tab:blue", lw=1, ls="--", label="median of the draws")
        a.plot(t, table.relative_density_fit - base, color="k", lw=1.2, label="at the fit's values")
        if measured is not None:
            at = np.interp(measured.time_s, table.time_s, table.relative_density_fit) if a is dev else 0.0
            a.plot(measured.time_s / 60.0, measured.relative_density - at, "o", ms=4, mfc="none", color="tab:red",
                   label="measured")
        for col in [] if dem is None else [c for c in dem if c.startswith(DEM_PREFIX)]:
            name = col[len(DEM_PREFIX):]
            at = np.interp(dem.time_s, table.time_s, table.relative_density_fit) if a is dev else 0.0
            a.plot(dem.time_s / 60.0, dem[col] - at, color="tab:green", lw=1.2 if name == "fit" else 0.8,
                   ls="-" if name == "fit" else "--", label=f"DEM, {'the fit' if name == 'fit' else name} (raw)")
    ax.set_ylabel("relative density")
    dev.set_ylabel("minus the curve at the fit's values")
    dev.set_xlabel("process time [min]")
    right = ax.twinx()
    right.plot(t, table.temperature_C, color="0.5", lw=0.8, ls=":")
    right.set_ylabel("furnace temperature [°C] (dotted)", color="0.4")
    ax.legend(loc="upper left", fontsize=8)
    save_figure(fig, path_png)
