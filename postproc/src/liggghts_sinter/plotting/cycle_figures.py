"""Figures of the hot-pressing cycle (Nosewicz, Rojek et al., Materials 2019, Fig. 3, 8-15,
residual stresses) from :mod:`liggghts_sinter.cycle` DataFrames.

Every figure is a table (``*_table`` functions) and a plot drawn only from that table
(``plot_*``); :func:`liggghts_sinter.plotting.common.write_figure` writes ``name.csv`` (exactly the
plotted numbers) and ``name.png``. Tables carry plot titles etc. in ``attrs``. The densification
rate of Fig. 9b is computed by :func:`liggghts_sinter.compute.statistics.densification_rate`.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..compute import micromechanics as mm
from ..compute.statistics import RATE_POLYORDER, RATE_WINDOW_S, column, densification_rate
from ..cycle import SINTERING_STAGES, STAGE_NAMES
from ..readers import require_columns
from .common import pyplot, save_figure

__all__ = [
    "PAIR_COLORS", "PHASE_COLORS", "pretty", "DENSITY_COLUMNS", "solid_fraction_series_label", "density_table",
    "plot_density",
    "density_runs_table", "plot_density_runs", "rate_table", "plot_rate",
    "sintering_table", "plot_sintering", "specimen_table", "plot_specimen", "network_table",
    "plot_network", "VS_DENSITY_STAGES", "vs_density_table", "plot_vs_density", "neck_histogram_table",
    "plot_neck_histograms", "residual_stress_table", "plot_residual_stress",
]

PAIR_COLORS = {"NiAl-NiAl": "tab:blue", "Al2O3-Al2O3": "tab:red", "NiAl-Al2O3": "tab:purple",
               "all": "black"}
PHASE_COLORS = {"NiAl": "tab:blue", "Al2O3": "tab:red", "all": "black"}


def pretty(label: str) -> str:
    """Label for plots: subscripts in Al2O3, en dash between the phases of a pair."""
    return str(label).replace("Al2O3", "Al$_2$O$_3$").replace("-", "–")


def _color(label, i=0):
    return PAIR_COLORS.get(label) or PHASE_COLORS.get(label) or f"C{i % 10}"


# --- Fig. 8: rho_rel(t) and temperature -------------------------------------------------------------

#: the columns of the Fig. 8 table (and its CSV); solid_fraction(_err) only on the rows of the
#: series ``"<label> (solid fraction)"``, NaN elsewhere
DENSITY_COLUMNS = ["series", "stage", "time_min", "rho_rel", "rho_rel_err", "T_C", "solid_fraction",
                   "solid_fraction_err"]


def solid_fraction_series_label(label: str) -> str:
    """The ``series`` of the solid-fraction rows of the Fig. 8 table of the run ``label``."""
    return f"{label} (solid fraction)"


def density_table(series: pd.DataFrame, measured: pd.DataFrame | None = None, label="simulation",
                  measured_label="measured", solid: pd.DataFrame | None = None) -> pd.DataFrame:
    """Fig. 8: long table of :data:`DENSITY_COLUMNS`: series (``label`` / ``measured_label`` /
    :func:`solid_fraction_series_label`), stage, time_min, rho_rel (Eq. 15), rho_rel_err (measured
    only), T_C, solid_fraction and its standard error (solid rows only). ``series``:
    :func:`liggghts_sinter.cycle.thermo_series`; ``solid``: columns step, solid_fraction,
    solid_fraction_err (snapshots; time, stage and T_C taken from the thermo rows by step)."""
    require_columns(series, ["time_min", "rho_rel", "T_C", "stage"], "thermo")
    nan = np.nan
    sim = pd.DataFrame({"series": label, "stage": series.stage.to_numpy(),
                        "time_min": series.time_min.to_numpy(), "rho_rel": series.rho_rel.to_numpy(),
                        "rho_rel_err": nan, "T_C": series.T_C.to_numpy()})
    parts = [sim]
    if measured is not None:
        parts.append(pd.DataFrame({"series": measured_label, "stage": -1,
                                   "time_min": measured.time_min.to_numpy(),
                                   "rho_rel": measured.rho_rel.to_numpy(),
                                   "rho_rel_err": measured.rho_rel_err.to_numpy(),
                                   "T_C": measured.T_C.to_numpy()}))
    if solid is not None and len(solid):
        require_columns(series, ["step"], "thermo")
        require_columns(solid, ["step", "solid_fraction", "solid_fraction_err"], "solid fraction")
        steps = series.step.to_numpy(dtype=float)
        at = solid.step.to_numpy(dtype=float)
        # a dump step need not be a thermo step: time and T interpolated, the stage of the row before
        row = np.clip(np.searchsorted(steps, at, side="right") - 1, 0, len(steps) - 1)
        parts.append(pd.DataFrame({"series": solid_fraction_series_label(label),
                                   "stage": series.stage.to_numpy()[row],
                                   "time_min": np.interp(at, steps, series.time_min.to_numpy(dtype=float)),
                                   "rho_rel": nan, "rho_rel_err": nan,
                                   "T_C": np.interp(at, steps, series.T_C.to_numpy(dtype=float)),
                                   "solid_fraction": solid.solid_fraction.to_numpy(dtype=float),
                                   "solid_fraction_err": solid.solid_fraction_err.to_numpy(dtype=float)}))
    table = pd.concat(parts, ignore_index=True).reindex(columns=DENSITY_COLUMNS)
    table.attrs.update(simulation=label, measured=measured_label if measured is not None else None)
    return table


def plot_density(table: pd.DataFrame, path_png) -> None:
    """Fig. 8: rho_rel (Eq. 15) and, if the table has it, the solid fraction (union of the spheres)
    vs time [min] (left axis) and the temperature program (right axis)."""
    plt = pyplot()
    sim_label = table.attrs.get("simulation") or table.series.iloc[0]
    sim = table[table.series == sim_label]
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    ax.plot(sim.time_min, sim.rho_rel, color="tab:blue", lw=1.8,
            label=f"{pretty(sim_label)}: relative density, Eq. (15) (sum of sphere volumes)")
    if "solid_fraction" in table:
        sf = table[(table.series == solid_fraction_series_label(sim_label)) & table.solid_fraction.notna()]
        if len(sf):
            ax.errorbar(sf.time_min, sf.solid_fraction, yerr=sf.solid_fraction_err, fmt="s-", ms=3, lw=1.2,
                        color="tab:red", capsize=2,
                        label=f"{pretty(sim_label)}: solid fraction (union of the spheres, Monte-Carlo)")
    meas_label = table.attrs.get("measured")
    if meas_label:
        m = table[table.series == meas_label]
        ax.errorbar(m.time_min, m.rho_rel, yerr=m.rho_rel_err, fmt="o", ms=4, color="tab:green",
                    capsize=2, label=f"{meas_label}: relative density")
    ax.set_xlabel("time t [min]")
    ax.set_ylabel(r"relative density $\rho_{rel}$ [-]")
    ax2 = ax.twinx()
    ax2.plot(sim.time_min, sim.T_C, color="tab:orange", lw=1.4, ls="--", label="temperature")
    ax2.set_ylabel("temperature T [°C]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize="small")
    ax.set_title("Evolution of the relative density (Fig. 8)")
    ax.grid(alpha=0.3)
    save_figure(fig, path_png)


# --- Fig. 9: several runs ---------------------------------------------------------------------------

def density_runs_table(runs: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Fig. 9a: columns label, stage, time_min, rho_rel, T_C for each run (``{label: thermo_series}``)."""
    parts = []
    for label, s in runs.items():
        require_columns(s, ["time_min", "rho_rel", "T_C", "stage"], f"thermo of {label}")
        parts.append(pd.DataFrame({"label": label, "stage": s.stage.to_numpy(), "time_min": s.time_min.to_numpy(),
                                   "rho_rel": s.rho_rel.to_numpy(), "T_C": s.T_C.to_numpy()}))
    return pd.concat(parts, ignore_index=True)


def plot_density_runs(table: pd.DataFrame, path_png) -> None:
    """Fig. 9a: rho_rel vs time [min], one line per run."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for i, (label, g) in enumerate(table.groupby("label", sort=False)):
        ax.plot(g.time_min, g.rho_rel, lw=1.8, color=f"C{i}", label=pretty(label))
    ax.set_xlabel("time t [min]")
    ax.set_ylabel(r"relative density $\rho_{rel}$ [-]")
    ax.set_title("(a) Relative density evolution (Fig. 9a)")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, path_png)


def rate_table(runs: dict[str, pd.DataFrame], dt=None, window_s=RATE_WINDOW_S, stages=None) -> pd.DataFrame:
    """Fig. 9b: :func:`densification_rate` of each run (``{label: thermo_series}``, optionally
    only rows of ``stages``) with a column label."""
    parts = []
    for label, s in runs.items():
        if stages is not None:
            s = s[s.stage.isin(list(stages))]
        d = densification_rate(s.time.to_numpy(), s.rho_rel.to_numpy(), dt, window_s)
        d.insert(0, "label", label)
        parts.append(d)
    table = pd.concat(parts, ignore_index=True)
    table.attrs["method"] = "; ".join(f"{k}: {p.attrs['method']}" for k, p in zip(runs, parts))
    return table


def plot_rate(table: pd.DataFrame, path_png) -> None:
    """Fig. 9b: densification rate [1/s] vs smoothed rho_rel, one line per run."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for i, (label, g) in enumerate(table.groupby("label", sort=False)):
        ax.plot(g.rho_rel_smooth, g.rate_per_s, lw=1.5, color=f"C{i}", label=pretty(label))
    ax.set_xlabel(r"relative density $\rho_{rel}$ [-]")
    ax.set_ylabel(r"densification rate d$\rho_{rel}$/dt [1/s]")
    ax.set_title("(b) Densification rate (Fig. 9b)")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    w = table.window_s.iloc[0]
    ax.text(0.01, 0.99, f"Savitzky–Golay (order {RATE_POLYORDER}, window {w:g} s) of ρ(t)\n"
                        f"resampled every {table.dt_s.iloc[0]:g} s", transform=ax.transAxes,
            va="top", fontsize=8)
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    save_figure(fig, path_png)


# --- Fig. 10: sintering window, simulated vs measured ---------------------------------------------

def sintering_table(runs: dict[str, pd.DataFrame], measured: dict[str, pd.DataFrame] | None = None,
                    stages=SINTERING_STAGES, measured_label="measured") -> pd.DataFrame:
    """Fig. 10: for each run (``{label: thermo_series}``) the rows of the heating + hold stages
    and the measured points of that run (``{label: read_measured table}``), time counted from
    the start of heating: the row before the first row of ``stages`` (the end of loading, where
    the heating starts), included. Columns label, series
    (simulation / ``measured_label``), time_min (since start of heating), rho_rel, rho_rel_err, T_C."""
    measured = measured or {}
    parts = []
    for label, s in runs.items():
        pos = np.flatnonzero(s.stage.isin(list(stages)).to_numpy())
        if not len(pos):
            raise ValueError(f"{label}: no thermo rows in stages {list(stages)} (heating, hold)")
        w = s.iloc[max(pos[0] - 1, 0):pos[-1] + 1]     # from the last row before heating on
        t0 = float(w.time.iloc[0])
        parts.append(pd.DataFrame({"label": label, "series": "simulation", "time_min": (w.time.to_numpy() - t0) / 60,
                                   "rho_rel": w.rho_rel.to_numpy(), "rho_rel_err": np.nan, "T_C": w.T_C.to_numpy()}))
        m = measured.get(label)
        if m is not None:
            parts.append(pd.DataFrame({"label": label, "series": measured_label,
                                       "time_min": (m.time_s.to_numpy() - t0) / 60, "rho_rel": m.rho_rel.to_numpy(),
                                       "rho_rel_err": m.rho_rel_err.to_numpy(), "T_C": m.T_C.to_numpy()}))
    return pd.concat(parts, ignore_index=True)


def plot_sintering(table: pd.DataFrame, path_png) -> None:
    """Fig. 10: one panel per run, simulated line and measured points with error bars."""
    plt = pyplot()
    labels = list(dict.fromkeys(table.label))
    fig, axes = plt.subplots(1, len(labels), figsize=(4.6 * len(labels), 4.2), squeeze=False, sharey=True)
    for i, (ax, label) in enumerate(zip(axes[0], labels)):
        g = table[table.label == label]
        sim = g[g.series == "simulation"]
        ax.plot(sim.time_min, sim.rho_rel, color="tab:blue", lw=1.8, label="simulation")
        for name, m in g[g.series != "simulation"].groupby("series"):
            ax.errorbar(m.time_min, m.rho_rel, yerr=m.rho_rel_err, fmt="o", ms=4, capsize=2,
                        color="tab:green", label=name)
        ax.set_title(f"({chr(97 + i)}) {pretty(label)}")
        ax.set_xlabel("time since start of heating [min]")
        ax.grid(alpha=0.3)
        ax.legend(loc="best")
    axes[0][0].set_ylabel(r"relative density $\rho_{rel}$ [-]")
    fig.suptitle("Density evolution during sintering (heating + hold), Fig. 10")
    save_figure(fig, path_png)


# --- Fig. 3 / Fig. 11: pictures of the specimen -------------------------------------------------------

def specimen_table(atoms: pd.DataFrame, box: dict, phase_names=mm.PHASE_NAMES, section_axis="z") -> pd.DataFrame:
    """Fig. 3: id, type, phase, x_um, y_um, z_um, radius_um of every phase particle, and its
    circle in the mid-plane section normal to ``section_axis``: in_section, section_radius_um
    (sqrt(r^2 - d^2), d the distance of the centre from the plane; NaN if not cut)."""
    require_columns(atoms, ["id", "type", "x", "y", "z", "radius"], "particles")
    a = atoms[atoms.type.isin(list(phase_names))].sort_values("id")
    plane = (box[section_axis + "lo"] + box[section_axis + "hi"]) / 2
    d = a[section_axis].to_numpy() - plane
    r = a.radius.to_numpy()
    cut = np.abs(d) < r
    t = pd.DataFrame({"id": a.id.to_numpy(), "type": a.type.to_numpy(),
                      "phase": a.type.map(phase_names).to_numpy(),
                      "x_um": a.x.to_numpy() * 1e6, "y_um": a.y.to_numpy() * 1e6, "z_um": a.z.to_numpy() * 1e6,
                      "radius_um": r * 1e6, "in_section": cut,
                      "section_radius_um": np.where(cut, np.sqrt(np.clip(r ** 2 - d ** 2, 0, None)), np.nan) * 1e6})
    t.attrs.update(box_um={k: box[k] * 1e6 for k in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi")},
                   section_axis=section_axis, section_um=plane * 1e6, step=atoms.attrs.get("timestep"))
    return t


def _few_ticks(ax, n=5):
    from matplotlib.ticker import MaxNLocator
    for axis in (ax.xaxis, ax.yaxis, getattr(ax, "zaxis", None)):
        if axis is not None:
            axis.set_major_locator(MaxNLocator(n))


def _marker_area(radius, length, axes_pt=330.0):
    """Marker area [pt^2] of a sphere of ``radius`` in an axes of ``axes_pt`` points for ``length``."""
    return (2 * np.asarray(radius) / length * axes_pt * 0.42) ** 2


def plot_specimen(table: pd.DataFrame, path_png) -> None:
    """Fig. 3: 3D view (marker area scaled with the radius) and a mid-plane section (circles of
    the true cut radius), coloured by phase."""
    plt = pyplot()
    from matplotlib.patches import Circle
    box = table.attrs["box_um"]
    ax_n = table.attrs.get("section_axis", "z")
    axes2 = [a for a in "xyz" if a != ax_n]
    L = max(box[a + "hi"] - box[a + "lo"] for a in "xyz")
    fig = plt.figure(figsize=(11, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for name, g in table.groupby("phase", sort=False):
        ax.scatter(g.x_um, g.y_um, g.z_um, s=_marker_area(g.radius_um, L), color=PHASE_COLORS.get(name),
                   alpha=0.85, edgecolors="k", linewidths=0.2, depthshade=True)
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]")
    ax.set_zlabel("z [µm]")
    for a in "xyz":
        getattr(ax, f"set_{a}lim")(box[a + "lo"], box[a + "hi"])
    ax.set_box_aspect([box[a + "hi"] - box[a + "lo"] for a in "xyz"])
    _few_ticks(ax)
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(color=PHASE_COLORS.get(n), label=pretty(n)) for n in pd.unique(table.phase)],
              loc="upper left", fontsize=8)
    ax.set_title(f"Specimen coloured by phase ({len(table)} particles)")
    ax2 = fig.add_subplot(1, 2, 2)
    cut = table[table.in_section]
    for _, p in cut.iterrows():
        ax2.add_patch(Circle((p[f"{axes2[0]}_um"], p[f"{axes2[1]}_um"]), p.section_radius_um,
                             facecolor=PHASE_COLORS.get(p.phase, "grey"), edgecolor="k", lw=0.3, alpha=0.85))
    ax2.set_xlim(box[axes2[0] + "lo"], box[axes2[0] + "hi"])
    ax2.set_ylim(box[axes2[1] + "lo"], box[axes2[1] + "hi"])
    ax2.set_aspect("equal")
    ax2.set_xlabel(f"{axes2[0]} [µm]")
    ax2.set_ylabel(f"{axes2[1]} [µm]")
    ax2.set_title(f"Section {ax_n} = {table.attrs['section_um']:.2f} µm ({len(cut)} particles cut)")
    ax2.legend(handles=[Patch(color=PHASE_COLORS.get(n), label=pretty(n)) for n in pd.unique(table.phase)],
               loc="upper right", fontsize=8)
    step = table.attrs.get("step")
    phases = "–".join(pretty(n) for n in pd.unique(table.phase))
    fig.suptitle(f"DEM specimen of {phases} (Fig. 3)" + (f", step {step}" if step is not None else ""))
    save_figure(fig, path_png)


def network_table(atoms: pd.DataFrame, contacts: pd.DataFrame, box: dict, phase_names=mm.PHASE_NAMES) -> pd.DataFrame:
    """Fig. 11: one row per unique phase contact drawn as a segment between the two centres:
    id1, id2, pair_type, state, x1_um .. z2_um. Contacts across the periodic boundary (flag
    ``periodic`` set, or a centre distance above half the box in any direction) are left out;
    ``attrs["skipped_periodic"]`` counts them."""
    c = mm._typed_contacts(contacts, atoms, phase_names)
    pos = atoms.set_index("id")[["x", "y", "z"]]
    p1 = pos.reindex(c.id1.to_numpy()).to_numpy()
    p2 = pos.reindex(c.id2.to_numpy()).to_numpy()
    if np.isnan(p1).any() or np.isnan(p2).any():
        raise ValueError("contacts: a contact refers to a particle id not in the particle dump")
    half = np.array([(box[a + "hi"] - box[a + "lo"]) / 2 for a in "xyz"])
    across = np.any(np.abs(p2 - p1) > half, axis=1)
    if "periodic" in c:
        across |= c.periodic.to_numpy() != 0
    keep = ~across
    t = pd.DataFrame({"id1": c.id1.to_numpy()[keep], "id2": c.id2.to_numpy()[keep],
                      "pair_type": c.pair_type.to_numpy()[keep],
                      "state": c.state.to_numpy()[keep] if "state" in c else -1})
    for k, a in enumerate("xyz"):
        t[f"{a}1_um"] = p1[keep, k] * 1e6
    for k, a in enumerate("xyz"):
        t[f"{a}2_um"] = p2[keep, k] * 1e6
    t.attrs.update(skipped_periodic=int(across.sum()), step=atoms.attrs.get("timestep"),
                   box_um={k: box[k] * 1e6 for k in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi")},
                   labels=list(mm.pair_labels(phase_names).values()))
    return t


def plot_network(table: pd.DataFrame, path_png) -> None:
    """Fig. 11: the contact network, segments between the centres coloured by pair type."""
    plt = pyplot()
    from mpl_toolkits.mplot3d.art3d import Line3DCollection
    fig = plt.figure(figsize=(7, 6.4))
    ax = fig.add_subplot(projection="3d")
    for label in table.attrs.get("labels") or pd.unique(table.pair_type):
        g = table[table.pair_type == label]
        if g.empty:                      # e.g. the mixed pair in a pure powder
            continue
        segs = np.stack([g[["x1_um", "y1_um", "z1_um"]].to_numpy(), g[["x2_um", "y2_um", "z2_um"]].to_numpy()], axis=1)
        ax.add_collection3d(Line3DCollection(segs, colors=PAIR_COLORS.get(label, "grey"), linewidths=1.0,
                                             label=f"{pretty(label)} ({len(g)})"))
    box = table.attrs["box_um"]
    ax.set_xlim(box["xlo"], box["xhi"])
    ax.set_ylim(box["ylo"], box["yhi"])
    ax.set_zlim(box["zlo"], box["zhi"])
    ax.set_box_aspect([box[a + "hi"] - box[a + "lo"] for a in "xyz"])
    _few_ticks(ax)
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]")
    ax.set_zlabel("z [µm]")
    ax.legend(loc="upper left", fontsize=8)
    step = table.attrs.get("step")
    ax.set_title("Network of particle connections (Fig. 11)" + (f", step {step}" if step is not None else "")
                 + f"\n{table.attrs.get('skipped_periodic', 0)} contacts across the periodic boundary not drawn",
                 fontsize=10)
    save_figure(fig, path_png)


# --- Fig. 12, 13, 15: measures vs rho_rel ---------------------------------------------------------

_VS_DENSITY = {
    # name: (column kind, y label, title, include "all")
    "fig12a_contacts": ("contacts", "number of contacts N$_c$ [-]", "(a) Number of contacts (Fig. 12a)", True),
    "fig12b_coordination": ("coord", "coordination number n$_c$ [-]", "(b) Coordination number, Eq. (17)-(18) (Fig. 12b)", True),
    "fig13_neck": ("neck", r"normalized mean neck radius a/r$_{min}$ [-]", "Normalized average neck radius (Fig. 13)", True),
    "fig15_equilibrium": ("eq", "equilibrium contacts / all contacts [-]", "Normalized number of equilibrium contacts (Fig. 15)", True),
}


VS_DENSITY_STAGES = (1, 2, 3)    # loading and sintering: rho_rel grows; cooling / unloading add vertical lines


def vs_density_table(table: pd.DataFrame, kind: str, phase_names=mm.PHASE_NAMES,
                     stages=VS_DENSITY_STAGES) -> pd.DataFrame:
    """Columns step, stage, time_min, rho_rel and the ``kind`` columns of a
    :func:`liggghts_sinter.compute.statistics.micromechanics_table` (kind: contacts, coord, neck or eq), per pair type
    (per phase for coord) and all, for the snapshots of ``stages`` (default compaction, heating,
    hold, as the paper's figures; None: all). attrs: kind, labels (the plotted columns' labels), stages."""
    labels = (list(phase_names.values()) if kind == "coord" else list(mm.pair_labels(phase_names).values())) + ["all"]
    cols = [column(kind, lab) for lab in labels]
    require_columns(table, ["step", "stage", "time_min", "rho_rel", *cols], "micromechanics table")
    rows = table if stages is None else table[table.stage.isin(list(stages))]
    if rows.empty:
        raise ValueError(f"micromechanics table: no snapshot in stages {list(stages)}")
    out = rows[["step", "stage", "time_min", "rho_rel", *cols]].reset_index(drop=True)
    out.attrs.update(kind=kind, labels=labels, stages=None if stages is None else tuple(stages))
    return out


def plot_vs_density(table: pd.DataFrame, path_png, ylabel=None, title=None) -> None:
    """Fig. 12a/12b/13/15: one line (in time order) per pair type / phase and all, vs rho_rel."""
    plt = pyplot()
    kind = table.attrs["kind"]
    name = next((k for k, v in _VS_DENSITY.items() if v[0] == kind), None)
    ylabel = ylabel or (_VS_DENSITY[name][1] if name else kind)
    title = title or (_VS_DENSITY[name][2] if name else kind)
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for i, lab in enumerate(table.attrs["labels"]):
        ax.plot(table.rho_rel, table[column(kind, lab)], marker="o", ms=3, lw=1.5, color=_color(lab, i),
                ls="--" if lab == "all" else "-", label=pretty(lab) if lab != "all" else "all")
    ax.set_xlabel(r"relative density $\rho_{rel}$ [-]")
    ax.set_ylabel(ylabel)
    stages = table.attrs.get("stages")
    if stages:
        title += "\nstages " + ", ".join(STAGE_NAMES.get(s, str(s)) for s in stages)
    ax.set_title(title, fontsize=11)
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, path_png)


# --- Fig. 14: neck histograms at three moments -------------------------------------------------------

def neck_histogram_table(snapshots: list[tuple], bins=mm.NECK_BINS, phase_names=mm.PHASE_NAMES,
                         neck_states=None) -> pd.DataFrame:
    """Fig. 14: long table, one block per moment: moment (a, b, c ...), target_rho, step, stage,
    rho_rel, bin_lo, bin_hi and the number of contacts per pair type and all in each a/r_min bin
    (:func:`liggghts_sinter.compute.micromechanics.neck_histograms`). ``snapshots``: (target_rho, step, stage,
    rho_rel, atoms, contacts) per moment."""
    parts = []
    for i, (target, step, stage, rho, atoms, contacts) in enumerate(snapshots):
        h = mm.neck_histograms(contacts, atoms.set_index("id")["radius"], atoms.set_index("id")["type"],
                               bins, phase_names, neck_states)
        h.insert(0, "moment", chr(97 + i))
        h.insert(1, "target_rho", target)
        h.insert(2, "step", step)
        h.insert(3, "stage", stage)
        h.insert(4, "rho_rel", rho)
        h["outside_all"] = h.attrs["outside"]["all"]     # contacts with a/r_min outside the bins
        parts.append(h)
    out = pd.concat(parts, ignore_index=True)
    out.attrs["labels"] = list(mm.pair_labels(phase_names).values()) + ["all"]
    return out


def plot_neck_histograms(table: pd.DataFrame, path_png) -> None:
    """Fig. 14: one panel per moment, step histograms of a/r_min per pair type and all."""
    plt = pyplot()
    moments = list(dict.fromkeys(table.moment))
    labels = table.attrs.get("labels") or [c for c in table.columns if c not in
                                           ("moment", "target_rho", "step", "stage", "rho_rel", "bin_lo", "bin_hi",
                                            "outside_all")]
    fig, axes = plt.subplots(1, len(moments), figsize=(4.8 * len(moments), 4.2), squeeze=False)
    for ax, m in zip(axes[0], moments):
        g = table[table.moment == m]
        edges = np.r_[g.bin_lo.to_numpy(), g.bin_hi.to_numpy()[-1]]
        for i, lab in enumerate(labels):
            ax.stairs(g[lab].to_numpy(), edges, color=_color(lab, i), lw=1.6 if lab != "all" else 1.2,
                      ls="--" if lab == "all" else "-", label=pretty(lab))
        r = g.iloc[0]
        stage = STAGE_NAMES.get(int(r.stage), str(r.stage))
        extra = f", {int(r.outside_all)} outside" if "outside_all" in g and r.outside_all > 0 else ""
        ax.set_title(f"({m}) ρ$_{{rel}}$ = {r.rho_rel:.3f} (target {r.target_rho:g})\nstep {int(r.step)}, {stage}{extra}",
                     fontsize=10)
        ax.set_xlabel(r"normalized neck radius a/r$_{min}$ [-]")
        ax.set_ylabel("number of contacts [-]")
        ax.set_xlim(edges[0], edges[-1])
        ax.grid(alpha=0.3)
    axes[0][0].legend()
    fig.suptitle("Distribution of normalized neck radii (Fig. 14)")
    save_figure(fig, path_png)


# --- residual stresses -----------------------------------------------------------------------------

def residual_stress_table(atoms: pd.DataFrame, phase_names=mm.PHASE_NAMES, step=None, stage=None) -> pd.DataFrame:
    """Volume-averaged stress per phase and all (:func:`liggghts_sinter.compute.micromechanics.residual_stress_by_phase`:
    sum of stress x volume over sum of volumes, tension positive) in MPa: columns phase, xx_MPa .. yz_MPa,
    hydrostatic_MPa, count, step, stage."""
    s = mm.residual_stress_by_phase(atoms, phase_names)
    out = pd.DataFrame({"phase": s.index})
    for c in (*mm.STRESS_COMPONENTS, "hydrostatic"):
        out[f"{c}_MPa"] = s[c].to_numpy() / 1e6
    out["count"] = s["count"].to_numpy().astype(int)
    out["step"] = step if step is not None else atoms.attrs.get("timestep")
    out["stage"] = stage
    return out


def plot_residual_stress(table: pd.DataFrame, path_png) -> None:
    """Bar chart of the mean residual stress components [MPa] per phase."""
    plt = pyplot()
    comps = [*mm.STRESS_COMPONENTS, "hydrostatic"]
    x = np.arange(len(comps))
    n = len(table)
    width = 0.8 / n
    fig, ax = plt.subplots(figsize=(8, 4.4))
    for i, (_, r) in enumerate(table.iterrows()):
        ax.bar(x + (i - (n - 1) / 2) * width, [r[f"{c}_MPa"] for c in comps], width,
               color=PHASE_COLORS.get(r.phase, f"C{i}"), alpha=0.6 if r.phase == "all" else 0.9,
               label=f"{pretty(r.phase)} ({int(r['count'])} particles)")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, [r"$\sigma_{%s}$" % c if c != "hydrostatic" else r"$\sigma_m$" for c in comps])
    ax.set_ylabel("mean stress [MPa] (tension +)")
    r0 = table.iloc[0]
    stage = STAGE_NAMES.get(int(r0.stage), "") if pd.notna(r0.stage) else ""
    ax.set_title(f"Residual stress per phase, step {r0.step} {stage}".rstrip())
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    save_figure(fig, path_png)
