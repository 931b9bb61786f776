"""The forecast of a furnace program (``liggghts-sinter predict``): relative density against
process time with the predictive and parameter bands, the curve at the fit's values, a measured
curve where given; the furnace temperature on the right axis."""
from __future__ import annotations

import pandas as pd

from .common import pyplot, save_figure

__all__ = ["plot_forecast"]


def plot_forecast(table: pd.DataFrame, path_png, measured: pd.DataFrame | None = None) -> None:
    """``table``: a forecast (loop.calibration.FORECAST_COLUMNS); ``measured``: time_s, relative_density."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    t = table.time_s / 60.0
    ax.fill_between(t, table.relative_density_pred_p05, table.relative_density_pred_p95, color="tab:blue", alpha=0.2,
                    lw=0, label="5-95 % predictive (parameters + residual scatter)")
    ax.fill_between(t, table.relative_density_p05, table.relative_density_p95, color="tab:blue", alpha=0.45, lw=0,
                    label="5-95 % parameters")
    ax.plot(t, table.relative_density_median, color="tab:blue", lw=1, ls="--", label="median of the draws")
    ax.plot(t, table.relative_density_fit, color="k", lw=1.2, label="at the fit's values")
    if measured is not None:
        ax.plot(measured.time_s / 60.0, measured.relative_density, "o", ms=4, mfc="none", color="tab:red",
                label="measured")
    ax.set_xlabel("process time [min]")
    ax.set_ylabel("relative density")
    right = ax.twinx()
    right.plot(t, table.temperature_C, color="0.5", lw=0.8, ls=":")
    right.set_ylabel("furnace temperature [°C] (dotted)", color="0.4")
    ax.legend(loc="upper left", fontsize=8)
    save_figure(fig, path_png)
