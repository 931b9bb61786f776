"""Statistics of a cycle run: micromechanical measures per snapshot (Sec. 3.4), the snapshot
table of a run, the choice of the Fig. 14 moments, and the densification rate (Fig. 9b).
No plotting here: :mod:`liggghts_sinter.plotting` draws what these functions compute.

Densification rate (:func:`densification_rate`): rho_rel(t) of the thermo output is linearly
interpolated onto a uniform time grid (step ``dt``: the median thermo time spacing), then a
Savitzky-Golay filter (polynomial order 2, window ``window_s``, default 60 s of process time,
at least 5 grid points) gives the smoothed rho_rel and its derivative d(rho_rel)/dt [1/s].
"""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from .. import cycle
from ..readers import ReadError, read_dump, steps_text
from . import micromechanics as mm

__all__ = ["column", "snapshot_measures", "micromechanics_table", "choose_snapshots",
           "densification_rate", "RATE_WINDOW_S", "RATE_POLYORDER"]

RATE_WINDOW_S = 60.0
RATE_POLYORDER = 2


def column(kind: str, label: str) -> str:
    """Name of a per-pair / per-phase column of :func:`micromechanics_table`, e.g.
    ``column("contacts", "NiAl-Al2O3") == "contacts_NiAl-Al2O3"``."""
    return f"{kind}_{label}"


def snapshot_measures(atoms: pd.DataFrame, contacts: pd.DataFrame, box: dict | None = None,
                      phase_names=mm.PHASE_NAMES, neck_states=None) -> dict:
    """Micromechanical measures of one snapshot (Sec. 3.4), from :mod:`liggghts_sinter.compute.micromechanics`:

    ``n_particles``, ``np_<phase>``; ``contacts_<pair>`` and ``contacts_all`` (unique contacts,
    Fig. 12a); ``coord_all``, ``coord_<phase>`` (Eq. 17-18, Fig. 12b); ``neck_<pair>``,
    ``neck_all`` (mean a / r_min, Fig. 13; contacts in ``neck_states`` only, default all
    states); ``eq_<pair>``, ``eq_all`` (bond /
    all, Fig. 15); with ``box``, ``packing_fraction`` = sum of sphere volumes / box volume
    (overlaps not subtracted: a check of rho_rel, not Eq. 15)."""
    types = atoms.set_index("id")["type"]
    radii = atoms.set_index("id")["radius"]
    row = {"n_particles": int(atoms.type.isin(list(phase_names)).sum())}
    for k, name in phase_names.items():
        row[column("np", name)] = int((atoms.type == k).sum())
    counts = mm.contact_counts(contacts, types, phase_names)
    for label, v in counts.items():
        row[column("contacts", label)] = int(v)
    row["contacts_all"] = int(counts.sum())
    for label, v in mm.coordination_numbers(contacts, types, phase_names).items():
        row[column("coord", label)] = float(v)
    for label, v in mm.mean_normalized_neck_by_pair(contacts, radii, types, phase_names,
                                                    neck_states).items():
        row[column("neck", label)] = float(v)
    for label, v in mm.equilibrium_fraction(contacts, types, phase_names).items():
        row[column("eq", label)] = float(v)
    if box is not None:
        vol = np.prod([box[a + "hi"] - box[a + "lo"] for a in "xyz"])
        row["packing_fraction"] = float(np.sum(4.0 / 3.0 * np.pi * atoms.radius.to_numpy() ** 3) / vol)
    return row


def _thermo_at(series: pd.DataFrame, steps: np.ndarray) -> pd.DataFrame:
    """Thermo values at ``steps``: the row of that step, else linear interpolation in step
    (``thermo_exact`` False; stage of the preceding row)."""
    st = series.step.to_numpy()
    out = pd.DataFrame({"step": steps})
    exact = np.isin(steps, st)
    out["thermo_exact"] = exact
    for c in ("time", "time_min", "T_C", "p_zz", "rho_rel", "rho_theo", "Lz", "ke_el"):
        out[c] = np.interp(steps, st, series[c].to_numpy(dtype=float), left=np.nan, right=np.nan)
    idx = np.clip(np.searchsorted(st, steps, side="right") - 1, 0, len(st) - 1)
    out["stage"] = series.stage.to_numpy()[idx]
    return out


def micromechanics_table(run, every: int = 1, progress: bool = False, phase_names=mm.PHASE_NAMES,
                         neck_states=None, thermo: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per dump snapshot of ``run``: step, time [s], time_min, stage, T_C, rho_rel (thermo
    row of the same step; linear interpolation in step if the log has no such row, flagged by
    ``thermo_exact``), then :func:`snapshot_measures`. ``every=k``: every k-th snapshot.

    The two dumps are read together, one frame at a time; a step in only one of them is skipped
    with a warning. ReadError for an empty dump or missing columns."""
    ppath, cpath = cycle.run_file(run, cycle.PARTICLES), cycle.run_file(run, cycle.CONTACTS)
    if thermo is None:
        thermo = cycle.read_cycle_thermo(run)
    series = cycle.thermo_series(thermo)
    contacts_iter = iter(cycle.contact_frames(cpath, every=1, progress=False))
    pending = next(contacts_iter, None)
    rows, unmatched = [], []
    for step, box, atoms in read_dump(ppath, every=every, progress=progress):
        cycle.check_particles(atoms, ppath, step)
        while pending is not None and pending[0] < step:
            pending = next(contacts_iter, None)
        if pending is None or pending[0] != step:
            unmatched.append(step)
            continue
        rows.append({"step": step, **snapshot_measures(atoms, pending[2], box, phase_names, neck_states)})
    if unmatched:
        warnings.warn(f"{cpath}: no contact frame at step(s) {steps_text(unmatched)} of "
                      f"{ppath.name}; those snapshots are skipped", stacklevel=2)
    if not rows:
        raise ReadError(cpath, None, f"no step in common with {ppath.name}")
    table = pd.DataFrame(rows)
    th = _thermo_at(series, table.step.to_numpy())
    if th.rho_rel.isna().any():
        bad = table.step[th.rho_rel.isna()].tolist()
        warnings.warn(f"{run}: snapshot step(s) {steps_text(bad)} outside the log's steps: "
                      f"rho_rel NaN", stacklevel=2)
    table = pd.concat([th, table.drop(columns="step")], axis=1)
    table.attrs["units"] = {"time": "s", "time_min": "min", "T_C": "degC", "p_zz": "Pa",
                            "rho_theo": "kg/m^3", "Lz": "m"}
    table.attrs["neck_states"] = neck_states
    return table


def choose_snapshots(rho: np.ndarray, targets=(0.75, 0.87, 0.995)) -> list[int]:
    """Indices of the snapshots used for the Fig. 14 histograms: for each target, the first
    snapshot whose rho_rel >= target; if rho_rel never reaches it, the snapshot of the highest
    rho_rel (the nearest reached; the first one on ties). NaN values are never chosen."""
    rho = np.asarray(rho, dtype=float)
    valid = ~np.isnan(rho)
    if not valid.any():
        raise ValueError("choose_snapshots: no snapshot with a relative density")
    out = []
    for t in targets:
        hit = np.flatnonzero(valid & (rho >= t))
        out.append(int(hit[0]) if len(hit) else int(np.nanargmax(rho)))
    return out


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
