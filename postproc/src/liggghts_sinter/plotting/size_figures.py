"""Particle size figures of the paper (Nosewicz, Rojek et al., Materials 2019): a table plus a
plot drawn only from it (:func:`liggghts_sinter.plotting.common.write_figure` writes both).

* Fig. 4 / Fig. 5: particle size distribution of each phase and of the mixture, by number
  and by volume (:func:`size_distribution`, :func:`plot_size_distribution`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..compute.micromechanics import PHASE_NAMES
from ..readers import require_columns
from .common import pyplot, save_figure

__all__ = ["size_distribution", "plot_size_distribution"]

MIXTURE = "mixture"


def _phase_column(sizes: pd.DataFrame, phase_names) -> pd.Series:
    """Phase name per particle: the ``phase`` column if present, else ``phase_names[type]``."""
    if "phase" in sizes:
        return sizes.phase.astype(str)
    require_columns(sizes, ["type"], "sizes")
    return sizes.type.map(lambda t: phase_names.get(int(t), f"type {int(t)}"))


def size_distribution(sizes: pd.DataFrame, bins=None, phase_names=PHASE_NAMES) -> pd.DataFrame:
    """Number and volume fractions of the particle diameters per bin (Fig. 4 and Fig. 5).

    ``sizes``: columns ``diameter_um`` and ``phase`` or ``type`` (e.g. sizes.csv of the
    specimen generator). ``bins``: edges [um]; default 1 um wide bins [n, n + 1) over all
    integers n from floor(min) to floor(max) diameter. Bins are [lo, hi), the last [lo, hi];
    a diameter outside the edges is a ValueError (the fractions would not sum to 1).

    Columns: bin_lo_um, bin_hi_um, bin_centre_um, then ``<group>_number`` (particles in the bin /
    particles of the group) and ``<group>_volume`` (sum d^3 in the bin / sum d^3 of the group)
    for each phase (in order of first appearance) and the ``mixture``: each column sums to 1.
    """
    require_columns(sizes, ["diameter_um"], "sizes")
    d = sizes.diameter_um.to_numpy(dtype=float)
    if len(d) == 0 or not np.all(d > 0):
        raise ValueError("sizes: need at least one diameter, all positive")
    if bins is None:
        bins = np.arange(np.floor(d.min()), np.floor(d.max()) + 1.5, 1.0)
    bins = np.asarray(bins, dtype=float)
    if bins.ndim != 1 or len(bins) < 2 or np.any(np.diff(bins) <= 0):
        raise ValueError("bins: need at least two increasing edges [um]")
    if d.min() < bins[0] or d.max() > bins[-1]:
        raise ValueError(f"sizes: diameters {d.min():g} .. {d.max():g} um are not all within "
                         f"the bins {bins[0]:g} .. {bins[-1]:g} um")
    phase = _phase_column(sizes, phase_names).to_numpy()
    table = pd.DataFrame({"bin_lo_um": bins[:-1], "bin_hi_um": bins[1:],
                          "bin_centre_um": (bins[:-1] + bins[1:]) / 2})
    groups = [(p, phase == p) for p in pd.unique(phase)] + [(MIXTURE, np.ones(len(d), bool))]
    for name, mask in groups:
        x = d[mask]
        table[f"{name}_number"] = np.histogram(x, bins)[0] / len(x)
        table[f"{name}_volume"] = np.histogram(x, bins, weights=x ** 3)[0] / np.sum(x ** 3)
    table.attrs["units"] = {"bin_lo_um": "um", "bin_hi_um": "um", "bin_centre_um": "um"}
    return table


def _groups(table: pd.DataFrame) -> list[str]:
    return [c[: -len("_number")] for c in table.columns if c.endswith("_number")]


def plot_size_distribution(table: pd.DataFrame, path_png) -> None:
    """Two panels from a :func:`size_distribution` table: number fraction (Fig. 4) and volume
    fraction (Fig. 5) per diameter bin, one bar per group (phases and mixture) side by side."""
    plt = pyplot()
    require_columns(table, ["bin_lo_um", "bin_hi_um"], "size distribution table")
    groups = _groups(table)
    if not groups:
        raise ValueError("size distribution table: no '<group>_number' column")
    lo, hi = table.bin_lo_um.to_numpy(), table.bin_hi_um.to_numpy()
    width = (hi - lo) / len(groups)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, kind, title in zip(axes, ("number", "volume"), ("by number (Fig. 4)", "by volume (Fig. 5)")):
        for i, g in enumerate(groups):
            ax.bar(lo + i * width, table[f"{g}_{kind}"], width=width, align="edge", label=g)
        ax.set_xlabel("particle diameter d [µm]")
        ax.set_ylabel(f"{kind} fraction [-]")
        ax.set_title(f"Particle size distribution {title}")
        ax.set_xlim(lo[0], hi[-1])
        ax.legend()
    save_figure(fig, path_png, dpi=120)
