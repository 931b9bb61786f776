"""A finished hot-pressing cycle run (compaction, heating, hold at Ts, cooling, unloading) as DataFrames.

A cycle run is a folder ``RUN/`` with

* ``log.lammps``: every ``run`` block has ``thermo_style custom`` with the columns of
  :data:`THERMO_NAMES` (renamed here to short names, see :func:`friendly_thermo`);
* ``particles.dump``: ``dump custom`` snapshots with ``id type x y z radius vx vy vz fx fy fz
  c_stress[1..6]`` (``compute stress/atom``: stress * volume [Pa m^3], tension positive);
* ``contacts.dump``: ``dump local`` at the same steps, columns :data:`CYCLE_CONTACT_COLUMNS`.

:func:`read_cycle_thermo` gives the thermo output, :func:`micromechanics_table` one row per
dump snapshot with the relative density of the same step and the micromechanical measures of
Sec. 3.4 (computed by :mod:`liggghts_sinter.micromechanics`), :func:`read_snapshot` one snapshot.
Bad input raises :class:`~liggghts_sinter.readers.ReadError` (or ValueError) naming the file.
"""
from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from . import micromechanics as mm
from .contact_layout import INT_COLUMNS, local_columns
from .readers import ReadError, read_dump, read_dump_local, read_thermo, require_columns

__all__ = [
    "LOG", "PARTICLES", "CONTACTS", "THERMO_NAMES", "THERMO_UNITS", "CYCLE_CONTACT_COLUMNS",
    "STAGE_NAMES", "SINTERING_STAGES", "PARTICLE_COLUMNS",
    "run_file", "friendly_thermo", "read_cycle_thermo", "thermo_series", "stage_end_steps",
    "wall_time", "snapshot_measures", "micromechanics_table", "read_snapshot", "read_snapshots", "snapshot_steps",
    "choose_snapshots", "column",
]

LOG, PARTICLES, CONTACTS = "log.lammps", "particles.dump", "contacts.dump"

#: thermo header name -> short name. The only place that knows the log's column names.
THERMO_NAMES = {
    "Step": "step", "v_stage": "stage", "v_time": "time", "v_T_C": "T_C",
    "v_p_set": "p_set", "v_p_zz": "p_zz", "v_rho_rel": "rho_rel", "v_rho_theo": "rho_theo",
    "v_Lz": "Lz", "v_n_11": "n_11", "v_n_12": "n_12", "v_n_22": "n_22",
    "v_eq_11": "eq_11", "v_eq_12": "eq_12", "v_eq_22": "eq_22",
    "v_ke_el": "ke_el", "v_progress": "progress", "CPULeft": "cpu_left",
}
THERMO_UNITS = {
    "step": "1", "stage": "1", "time": "s", "time_min": "min", "T_C": "degC", "p_set": "Pa",
    "p_zz": "Pa", "rho_rel": "1", "rho_theo": "kg/m^3", "Lz": "m", "ke_el": "1", "progress": "1",
    "cpu_left": "s", **{f"{k}_{p}": "1" for k in ("n", "eq") for p in ("11", "12", "22")},
}
#: stage codes of the cycle (v_stage)
STAGE_NAMES = {1: "compaction", 2: "heating", 3: "hold", 4: "cooling", 5: "unloading"}
SINTERING_STAGES = (2, 3)       # heating + hold at Ts: the window of Fig. 10
#: entry columns of contacts.dump (its header says c_cpgl[1] ...; renamed on reading)
CYCLE_CONTACT_COLUMNS = local_columns(force=True)   # ids, force, the sinter history slots
#: columns particles.dump must have
PARTICLE_COLUMNS = ["id", "type", "x", "y", "z", "radius", "vx", "vy", "vz", "fx", "fy", "fz",
                    *[f"c_stress[{i}]" for i in range(1, 7)]]
_CONTACT_INTS = INT_COLUMNS


def column(kind: str, label: str) -> str:
    """Name of a per-pair / per-phase column of :func:`micromechanics_table`, e.g.
    ``column("contacts", "NiAl-Al2O3") == "contacts_NiAl-Al2O3"``."""
    return f"{kind}_{label}"


# --- files and thermo -------------------------------------------------------------------------

def run_file(run, name: str) -> Path:
    """``run/name``; ReadError if the run folder or the file is missing."""
    run = Path(run)
    if not run.is_dir():
        raise ReadError(run, None, "no such run folder")
    path = run / name
    if not path.is_file():
        raise ReadError(path, None, f"missing file: a cycle run folder has {LOG}, {PARTICLES}, {CONTACTS}")
    return path


def friendly_thermo(thermo: pd.DataFrame, source="thermo") -> pd.DataFrame:
    """Rename the log's thermo columns to short names (:data:`THERMO_NAMES`) and add ``time_min``.

    LIGGGHTS prints the header of ``thermo_style custom ... v_stage ...`` either as ``v_stage``
    or as ``stage``: both are accepted (a leading ``v_`` is removed from every column), so are
    additional columns (e.g. ``rho_lens``); ``Step`` -> ``step``, ``CPULeft`` -> ``cpu_left``.
    Columns are found by name, never by position. All short names of :data:`THERMO_NAMES` are
    required (ReadError naming ``source`` otherwise); ``stage`` and ``step`` become int, other
    columns (e.g. ``run`` of :func:`~liggghts_sinter.readers.read_thermo`) are kept. Units in
    ``attrs["units"]``."""
    def short(c):
        c = str(c)
        return THERMO_NAMES.get(c, c[2:] if c.startswith("v_") else c)
    df = thermo.rename(columns=short)
    required = list(THERMO_NAMES.values())
    missing = [c for c in required if c not in df]
    if missing:
        raise ReadError(source, None, f"missing thermo column(s) {', '.join(missing)} (as NAME or v_NAME); "
                                      f"available: {', '.join(map(str, thermo.columns))}")
    if df.columns.duplicated().any():
        raise ReadError(source, None, f"thermo columns repeat after removing 'v_': {list(thermo.columns)}")
    if df.stage.isna().any():
        raise ReadError(source, None, "column stage has missing values (a run block without it?)")
    df["stage"] = np.rint(df.stage.to_numpy(dtype=float)).astype(np.int64)
    df["step"] = df.step.astype(np.int64)
    df["time_min"] = df.time / 60.0
    df.attrs["units"] = {c: u for c, u in THERMO_UNITS.items() if c in df}
    return df


def read_cycle_thermo(run) -> pd.DataFrame:
    """All thermo rows of ``run/log.lammps`` with short names (:func:`friendly_thermo`) and the
    0-based ``run`` block. A step repeated at a run boundary appears twice (see :func:`thermo_series`)."""
    path = run_file(run, LOG)
    thermo = friendly_thermo(read_thermo(path), path)
    if thermo.empty:
        raise ReadError(path, None, "no thermo rows")
    return thermo


def thermo_series(thermo: pd.DataFrame) -> pd.DataFrame:
    """One row per step, in step order: the curve to plot and differentiate. Of the two rows
    LAMMPS prints for the step at a run boundary the first is kept, so that step belongs to the
    stage that ended there (the state after loading is labelled stage 1)."""
    out = thermo.drop_duplicates("step", keep="first").sort_values("step", kind="stable")
    out = out.reset_index(drop=True)
    out.attrs = dict(thermo.attrs)
    return out


def stage_end_steps(thermo: pd.DataFrame) -> dict[int, int]:
    """{stage: last step printed with that stage code} (from all rows, boundary copies included)."""
    return {int(s): int(g.step.max()) for s, g in thermo.groupby("stage")}


def wall_time(run) -> dict:
    """Wall time of the run from its log: ``loop_s`` (sum of the 'Loop time of X on P procs'
    lines), ``procs`` and ``total_s`` (the final 'Total wall time: h:mm:ss', NaN if absent)."""
    loop, procs, total = 0.0, None, float("nan")
    with open(run_file(run, LOG)) as f:
        for line in f:
            m = re.match(r"Loop time of ([0-9.eE+-]+) on (\d+) procs", line)
            if m:
                loop += float(m.group(1))
                procs = int(m.group(2))
            m = re.match(r"Total wall time: (\d+):(\d+):(\d+)", line)
            if m:
                h, mi, s = map(int, m.groups())
                total = 3600.0 * h + 60.0 * mi + s
    return {"loop_s": loop, "procs": procs, "total_s": total}


# --- snapshots --------------------------------------------------------------------------------

def _check_particles(atoms: pd.DataFrame, path, step) -> None:
    require_columns(atoms, PARTICLE_COLUMNS, f"{path} (step {step})")


def _contact_frames(path, every=1, progress=False):
    return read_dump_local(path, every=every, progress=progress, columns=CYCLE_CONTACT_COLUMNS,
                           int_columns=_CONTACT_INTS)


def snapshot_steps(run) -> list[int]:
    """Timesteps of the complete frames of ``run/particles.dump`` (frames not parsed)."""
    path = run_file(run, PARTICLES)
    steps = []
    with open(path) as f:
        prev = ""
        for line in f:
            if prev.startswith("ITEM: TIMESTEP"):
                try:
                    steps.append(int(line))
                except ValueError:
                    raise ReadError(path, None, f"bad TIMESTEP value {line.strip()!r}") from None
            prev = line
    if not steps:
        raise ReadError(path, 1, "no ITEM: TIMESTEP (not a dump file, or empty)")
    return steps


def read_snapshot(run, step: int | None = None, progress: bool = False):
    """``(step, box, atoms, contacts)`` of one snapshot (``step=None``: the last complete one).

    ``atoms``: the particles.dump frame (columns :data:`PARTICLE_COLUMNS`);
    ``contacts``: the contacts.dump frame of the same step (:data:`CYCLE_CONTACT_COLUMNS`).
    ReadError if the step is in neither file / only in one of them."""
    ppath, cpath = run_file(run, PARTICLES), run_file(run, CONTACTS)
    found = None
    steps = []
    for s, box, atoms in read_dump(ppath, progress=progress):
        steps.append(s)
        if step is None or s == step:
            found = (s, box, atoms)
            if step is not None:
                break
    if found is None:
        raise ReadError(ppath, None, f"no snapshot at step {step}; steps: {_steps_text(steps)}")
    s, box, atoms = found
    _check_particles(atoms, ppath, s)
    contacts = None
    for cs, _, c in _contact_frames(cpath, progress=progress):
        if cs == s:
            contacts = c
            if step is not None:
                break
    if contacts is None:
        raise ReadError(cpath, None, f"no contact frame at step {s} (particles.dump has it)")
    return s, box, atoms, contacts


def _steps_text(steps) -> str:
    steps = list(steps)
    if len(steps) > 8:
        return ", ".join(map(str, steps[:4])) + ", ..., " + ", ".join(map(str, steps[-3:]))
    return ", ".join(map(str, steps)) or "none"


def snapshot_measures(atoms: pd.DataFrame, contacts: pd.DataFrame, box: dict | None = None,
                      phase_names=mm.PHASE_NAMES, neck_states=None) -> dict:
    """Micromechanical measures of one snapshot (Sec. 3.4), from :mod:`liggghts_sinter.micromechanics`:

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
    ppath, cpath = run_file(run, PARTICLES), run_file(run, CONTACTS)
    if thermo is None:
        thermo = read_cycle_thermo(run)
    series = thermo_series(thermo)
    contacts_iter = iter(_contact_frames(cpath, every=1, progress=False))
    pending = next(contacts_iter, None)
    rows, unmatched = [], []
    for step, box, atoms in read_dump(ppath, every=every, progress=progress):
        _check_particles(atoms, ppath, step)
        while pending is not None and pending[0] < step:
            pending = next(contacts_iter, None)
        if pending is None or pending[0] != step:
            unmatched.append(step)
            continue
        rows.append({"step": step, **snapshot_measures(atoms, pending[2], box, phase_names, neck_states)})
    if unmatched:
        warnings.warn(f"{cpath}: no contact frame at step(s) {_steps_text(unmatched)} of "
                      f"{ppath.name}; those snapshots are skipped", stacklevel=2)
    if not rows:
        raise ReadError(cpath, None, f"no step in common with {ppath.name}")
    table = pd.DataFrame(rows)
    th = _thermo_at(series, table.step.to_numpy())
    if th.rho_rel.isna().any():
        bad = table.step[th.rho_rel.isna()].tolist()
        warnings.warn(f"{run}: snapshot step(s) {_steps_text(bad)} outside the log's steps: "
                      f"rho_rel NaN", stacklevel=2)
    table = pd.concat([th, table.drop(columns="step")], axis=1)
    table.attrs["units"] = {"time": "s", "time_min": "min", "T_C": "degC", "p_zz": "Pa",
                            "rho_theo": "kg/m^3", "Lz": "m"}
    table.attrs["neck_states"] = neck_states
    return table


def read_snapshots(run, steps, progress: bool = False) -> dict[int, tuple[dict, pd.DataFrame, pd.DataFrame]]:
    """{step: (box, atoms, contacts)} for the given steps, reading each dump once.
    ReadError naming the first step that is missing from either file."""
    want = {int(s) for s in steps}
    ppath, cpath = run_file(run, PARTICLES), run_file(run, CONTACTS)
    atoms = {}
    for s, box, a in read_dump(ppath, progress=progress):
        if s in want:
            _check_particles(a, ppath, s)
            atoms[s] = (box, a)
    contacts = {s: c for s, _, c in _contact_frames(cpath, progress=progress) if s in want}
    for s in sorted(want):
        if s not in atoms:
            raise ReadError(ppath, None, f"no snapshot at step {s}")
        if s not in contacts:
            raise ReadError(cpath, None, f"no contact frame at step {s} (particles.dump has it)")
    return {s: (atoms[s][0], atoms[s][1], contacts[s]) for s in sorted(want)}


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
