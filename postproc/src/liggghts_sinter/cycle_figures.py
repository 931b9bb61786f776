"""Figures of the hot-pressing cycle (Nosewicz, Rojek et al., Materials 2019, Fig. 3, 8-15,
residual stresses) from :mod:`liggghts_sinter.cycle` DataFrames.

As in :mod:`liggghts_sinter.figures`, every figure is a table (``*_table`` functions) and a plot drawn
only from that table (``plot_*``); :func:`liggghts_sinter.figures.write_figure` writes ``name.csv``
(exactly the plotted numbers) and ``name.png``. Tables carry plot titles etc. in ``attrs``.

Densification rate (Fig. 9b, :func:`densification_rate`): rho_rel(t) of the thermo output is
linearly interpolated onto a uniform time grid (step ``dt``: the median thermo time spacing),
then a Savitzky-Golay filter (polynomial order 2, window ``window_s``, default 60 s of process
time, at least 5 grid points) gives the smoothed rho_rel and its derivative d(rho_rel)/dt [1/s].
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import micromechanics as mm
from .cycle import SINTERING_STAGES, STAGE_NAMES, column
from .readers import ReadError, require_columns

__all__ = [
    "PAIR_COLORS", "PHASE_COLORS", "pretty", "read_measured", "density_table", "plot_density",
    "density_runs_table", "plot_density_runs", "densification_rate", "rate_table", "plot_rate",
    "sintering_table", "plot_sintering", "specimen_table", "plot_specimen", "network_table",
    "plot_network", "VS_DENSITY_STAGES", "vs_density_table", "plot_vs_density", "neck_histogram_table",
    "plot_neck_histograms", "residual_stress_table", "plot_residual_stress",
]

PAIR_COLORS = {"NiAl-NiAl": "tab:blue", "Al2O3-Al2O3": "tab:red", "NiAl-Al2O3": "tab:purple",
               "all": "black"}
PHASE_COLORS = {"NiAl": "tab:blue", "Al2O3": "tab:red", "all": "black"}
DEFAULT_MEASURED_ERR = 0.005
RATE_WINDOW_S = 60.0
RATE_POLYORDER = 2


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def pretty(label: str) -> str:
    """Label for plots: subscripts in Al2O3, en dash between the phases of a pair."""
    return str(label).replace("Al2O3", "Al$_2$O$_3$").replace("-", "–")


def _color(label, i=0):
    return PAIR_COLORS.get(label) or PHASE_COLORS.get(label) or f"C{i % 10}"


def _save(fig, path_png):
    fig.tight_layout()
    fig.savefig(path_png, dpi=150)
    _plt().close(fig)


# --- measured data ------------------------------------------------------------------------------

def read_measured(path, heating_rate_C_per_min: float | None = None, T_start_C: float | None = None,
                  t_heat_start_s: float = 0.0, default_err: float = DEFAULT_MEASURED_ERR) -> pd.DataFrame:
    """Measured relative density as columns time_s, time_min (process time of the cycle),
    rho_rel, rho_rel_err and T_C (NaN when not given).

    The CSV needs ``relative_density`` and either ``time_min`` / ``time_s`` (process time, the
    origin of the simulation's ``time``) or ``temperature_C`` with ``heating_rate_C_per_min``:
    then t = t_heat_start_s + (T - T_start_C) / rate, T_start_C defaulting to the CSV's first
    temperature (with the run's temperature at the start of heating, a measurement at the same
    heating rate lines up with the simulated program). ``relative_density_err`` is optional
    (else ``default_err`` for every point)."""
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ReadError(path, None, f"cannot read measured CSV: {exc}") from None
    require_columns(df, ["relative_density"], path)
    if df.empty:
        raise ReadError(path, None, "measured CSV has no rows")
    if "time_min" in df:
        t = df.time_min.to_numpy(dtype=float) * 60.0
    elif "time_s" in df:
        t = df.time_s.to_numpy(dtype=float)
    elif "temperature_C" in df:
        if heating_rate_C_per_min is None or heating_rate_C_per_min <= 0:
            raise ValueError(f"{path}: has temperature_C but no time column; give a positive "
                             f"heating rate [degC/min] to convert temperature to time")
        T = df.temperature_C.to_numpy(dtype=float)
        t0 = T[0] if T_start_C is None else T_start_C
        t = t_heat_start_s + (T - t0) / heating_rate_C_per_min * 60.0
    else:
        raise ReadError(path, None, "need a time_min, time_s or temperature_C column; available: "
                                    + ", ".join(df.columns))
    err = (df.relative_density_err.to_numpy(dtype=float) if "relative_density_err" in df
           else np.full(len(df), float(default_err)))
    out = pd.DataFrame({"time_s": t, "time_min": t / 60.0,
                        "rho_rel": df.relative_density.to_numpy(dtype=float), "rho_rel_err": err,
                        "T_C": df.temperature_C.to_numpy(dtype=float) if "temperature_C" in df else np.nan})
    if out[["time_s", "rho_rel"]].isna().any().any():
        raise ReadError(path, None, "non-numeric or missing time / relative_density values")
    return out


# --- Fig. 8: rho_rel(t) and temperature -------------------------------------------------------------

def density_table(series: pd.DataFrame, measured: pd.DataFrame | None = None, label="simulation",
                  measured_label="measured") -> pd.DataFrame:
    """Fig. 8: long table with columns series (``label`` / ``measured_label``), stage, time_min,
    rho_rel, rho_rel_err (measured only), T_C. ``series``: :func:`liggghts_sinter.cycle.thermo_series`."""
    require_columns(series, ["time_min", "rho_rel", "T_C", "stage"], "thermo")
    sim = pd.DataFrame({"series": label, "stage": series.stage.to_numpy(),
                        "time_min": series.time_min.to_numpy(), "rho_rel": series.rho_rel.to_numpy(),
                        "rho_rel_err": np.nan, "T_C": series.T_C.to_numpy()})
    parts = [sim]
    if measured is not None:
        parts.append(pd.DataFrame({"series": measured_label, "stage": -1,
                                   "time_min": measured.time_min.to_numpy(),
                                   "rho_rel": measured.rho_rel.to_numpy(),
                                   "rho_rel_err": measured.rho_rel_err.to_numpy(),
                                   "T_C": measured.T_C.to_numpy()}))
    table = pd.concat(parts, ignore_index=True)
    table.attrs.update(simulation=label, measured=measured_label if measured is not None else None)
    return table


def plot_density(table: pd.DataFrame, path_png) -> None:
    """Fig. 8: rho_rel vs time [min] (left axis) and the temperature program (right axis)."""
    plt = _plt()
    sim_label = table.attrs.get("simulation") or table.series.iloc[0]
    sim = table[table.series == sim_label]
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    ax.plot(sim.time_min, sim.rho_rel, color="tab:blue", lw=1.8, label=f"{pretty(sim_label)}: relative density")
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
    ax.legend(h1 + h2, l1 + l2, loc="best")
    ax.set_title("Evolution of the relative density (Fig. 8)")
    ax.grid(alpha=0.3)
    _save(fig, path_png)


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
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for i, (label, g) in enumerate(table.groupby("label", sort=False)):
        ax.plot(g.time_min, g.rho_rel, lw=1.8, color=f"C{i}", label=pretty(label))
    ax.set_xlabel("time t [min]")
    ax.set_ylabel(r"relative density $\rho_{rel}$ [-]")
    ax.set_title("(a) Relative density evolution (Fig. 9a)")
    ax.legend()
    ax.grid(alpha=0.3)
    _save(fig, path_png)


def densification_rate(time_s, rho, dt: float | None = None, window_s: float = RATE_WINDOW_S,
                       polyorder: int = RATE_POLYORDER) -> pd.DataFrame:
    """Densification rate d(rho_rel)/dt [1/s] of a sampled curve rho(t).

    Method: rows with a repeated time keep the last value; rho is interpolated linearly onto
    the uniform grid t0, t0 + dt, ... (``dt`` default: median spacing of the distinct times);
    a Savitzky-Golay filter of order ``polyorder`` over a window of ``window_s`` seconds
    (rounded to an odd number of grid points, at least polyorder + 3, at most the grid) gives
    the smoothed rho and its first derivative (edges: polynomial fit of the first / last window).

    Returns columns time_s, time_min, rho_rel (interpolated), rho_rel_smooth, rate_per_s,
    dt_s, window_s (the window actually used)."""
    from scipy.signal import savgol_filter
    t = np.asarray(time_s, dtype=float)
    r = np.asarray(rho, dtype=float)
    ok = ~(np.isnan(t) | np.isnan(r))
    t, r = t[ok], r[ok]
    keep = np.r_[t[1:] != t[:-1], True] if len(t) else np.array([], bool)
    t, r = t[keep], r[keep]
    if len(t) < polyorder + 3:
        raise ValueError(f"densification rate: need at least {polyorder + 3} distinct times, got {len(t)}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("densification rate: time must increase (a restarted run with a reset clock?)")
    if dt is None:
        dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise ValueError(f"densification rate: dt must be positive, got {dt}")
    n = int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    grid = t[0] + dt * np.arange(n)
    rg = np.interp(grid, t, r)
    w = int(round(window_s / dt))
    w = max(w, polyorder + 3)
    w += (w + 1) % 2            # odd
    if w > n:
        w = n if n % 2 else n - 1
    if w < polyorder + 2:
        raise ValueError(f"densification rate: only {n} grid points (dt = {dt:g} s)")
    smooth = savgol_filter(rg, w, polyorder, mode="interp")
    rate = savgol_filter(rg, w, polyorder, deriv=1, delta=dt, mode="interp")
    out = pd.DataFrame({"time_s": grid, "time_min": grid / 60.0, "rho_rel": rg, "rho_rel_smooth": smooth,
                        "rate_per_s": rate, "dt_s": dt, "window_s": w * dt})
    out.attrs["method"] = (f"linear interpolation on a uniform grid (dt = {dt:g} s), Savitzky-Golay "
                           f"order {polyorder}, window {w} points = {w * dt:g} s")
    return out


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
    plt = _plt()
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
    _save(fig, path_png)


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
    plt = _plt()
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
    _save(fig, path_png)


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
    plt = _plt()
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
    fig.suptitle("DEM specimen of NiAl–Al$_2$O$_3$ (Fig. 3)" + (f", step {step}" if step is not None else ""))
    _save(fig, path_png)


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
    plt = _plt()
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
    _save(fig, path_png)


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
    :func:`liggghts_sinter.cycle.micromechanics_table` (kind: contacts, coord, neck or eq), per pair type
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
    plt = _plt()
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
    _save(fig, path_png)


# --- Fig. 14: neck histograms at three moments -------------------------------------------------------

def neck_histogram_table(snapshots: list[tuple], bins=mm.NECK_BINS, phase_names=mm.PHASE_NAMES,
                         neck_states=None) -> pd.DataFrame:
    """Fig. 14: long table, one block per moment: moment (a, b, c ...), target_rho, step, stage,
    rho_rel, bin_lo, bin_hi and the number of contacts per pair type and all in each a/r_min bin
    (:func:`liggghts_sinter.micromechanics.neck_histograms`). ``snapshots``: (target_rho, step, stage,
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
    plt = _plt()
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
    _save(fig, path_png)


# --- residual stresses -----------------------------------------------------------------------------

def residual_stress_table(atoms: pd.DataFrame, phase_names=mm.PHASE_NAMES, step=None, stage=None) -> pd.DataFrame:
    """Volume-averaged stress per phase and all (:func:`liggghts_sinter.micromechanics.residual_stress_by_phase`:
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
    plt = _plt()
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
    _save(fig, path_png)
