"""Figure of one two-particle contact's history (:func:`liggghts_sinter.pair_history.read_pair_history`)."""
from __future__ import annotations

import pandas as pd

from ..pair_history import STATE_NAMES
from .common import pyplot, save_figure

__all__ = ["plot_pair_history"]


def plot_pair_history(df: pd.DataFrame, path) -> None:
    """Two panels: neck radius a/r_min with the contact state, and the temperature program."""
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True, constrained_layout=True)
    for state, name in STATE_NAMES.items():
        sel = df.state == state
        ax1.plot(df.time[sel], df.neck_over_rmin[sel], ".", ms=3, label=name)
    ax1.set_ylabel(r"neck radius $a/r_\mathrm{min}$")
    ax1.legend(title="contact state", loc="lower right")
    ax1.grid(alpha=0.3)
    if "T_C" in df:
        ax2.plot(df.time, df.T_C, color="tab:red")
        ax2.set_ylabel("temperature [°C]")
    ax2b = ax2.twinx()
    ax2b.plot(df.time, df.u * 1e9, color="tab:gray", ls="--")
    ax2b.set_ylabel("overlap u [nm] (dashed)")
    ax2.set_xlabel("time [s] (scaled)")
    ax2.grid(alpha=0.3)
    save_figure(fig, path, tight=False)
