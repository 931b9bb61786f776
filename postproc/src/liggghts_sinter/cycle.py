"""A hot-pressing cycle run folder (compaction, heating, hold at Ts, cooling, unloading): its files,
thermo column names and stage codes, and reading its thermo output and snapshots.

A cycle run is a folder ``RUN/`` with

* ``log.lammps``: every ``run`` block has ``thermo_style custom`` with the columns of
  :data:`THERMO_NAMES` (renamed here to short names, see :func:`friendly_thermo`);
* ``particles.dump``: ``dump custom`` snapshots with ``id type x y z radius vx vy vz fx fy fz
  c_stress[1..6]`` (``compute stress/atom``: stress * volume [Pa m^3], tension positive);
* ``contacts.dump``: ``dump local`` at the same steps, columns :data:`CYCLE_CONTACT_COLUMNS`.

:func:`read_cycle_thermo` gives the thermo output, :func:`read_snapshot` / :func:`read_snapshots`
one or a few snapshots (a seek each, through the dumps' frame index). The measures per snapshot
are in :mod:`liggghts_sinter.compute.statistics`. Bad input raises
:class:`~liggghts_sinter.readers.ReadError` (or ValueError) naming the file.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from .compute.micromechanics import PHASE_NAMES as PAPER_PHASE_NAMES
from .contact_layout import INT_COLUMNS, local_columns
from .materials import include_phase_names
from .readers import (ReadError, frame_index, read_dump_last, read_dump_local, read_dump_local_step,
                      read_dump_step, read_thermo, require_columns, steps_text)

LOG, PARTICLES, CONTACTS = "log.lammps", "particles.dump", "contacts.dump"
MATERIALS = "materials.in"      # the run's material include (run-example.sh and the README copy it there)

__all__ = [
    "LOG", "PARTICLES", "CONTACTS", "MATERIALS", "STEPS_LEFT", "CONTACT_COUNT_PREFIX", "BOND_COUNT_PREFIX",
    "contact_count_columns", "bond_count_columns", "pair_count_columns", "THERMO_NAMES",
    "THERMO_UNITS", "CYCLE_CONTACT_COLUMNS",
    "STAGE_NAMES", "SINTERING_STAGES", "PARTICLE_COLUMNS",
    "run_file", "short_thermo_name", "friendly_thermo", "read_cycle_thermo", "thermo_series",
    "stage_end_steps", "wall_time", "phase_names", "check_particles", "contact_frames", "snapshot_steps",
    "read_snapshot", "read_snapshots",
]


#: prefixes of the thermo columns that count, per pair of types I <= J, the contacts (n_IJ) and the
#: bonds (eq_IJ); in.cycle writes them for every pair of its mat_ntypes (>= 2) types
CONTACT_COUNT_PREFIX, BOND_COUNT_PREFIX = "n_", "eq_"
_REQUIRED_PAIRS = ("11", "12", "22")

#: thermo header name -> short name. The only place that knows the log's column names.
THERMO_NAMES = {
    "Step": "step", "v_stage": "stage", "v_time": "time", "v_T_C": "T_C",
    "v_p_set": "p_set", "v_p_zz": "p_zz", "v_rho_rel": "rho_rel", "v_rho_theo": "rho_theo", "v_Lz": "Lz",
    **{f"v_{p}{ij}": f"{p}{ij}" for p in (CONTACT_COUNT_PREFIX, BOND_COUNT_PREFIX) for ij in _REQUIRED_PAIRS},
    "v_ke_el": "ke_el", "v_progress": "progress", "CPULeft": "cpu_left",
}
#: in.cycle's estimate of the steps the rest of the cycle needs (v_stepleft; the ETA of watch)
STEPS_LEFT = "stepleft"
#: units of the short names; the pair counts of every pair (pair_count_columns) are "1"
THERMO_UNITS = {
    "step": "1", "stage": "1", "time": "s", "time_min": "min", "T_C": "degC", "p_set": "Pa",
    "p_zz": "Pa", "rho_rel": "1", "rho_theo": "kg/m^3", "Lz": "m", "ke_el": "1", "progress": "1",
    "cpu_left": "s",
}


def _pair_columns(names, prefix: str) -> list[str]:
    return [c for c in names if str(c).startswith(prefix) and str(c)[len(prefix):].isdigit()]


def contact_count_columns(names) -> list[str]:
    """The contact-count columns (n_IJ) among thermo column names."""
    return _pair_columns(names, CONTACT_COUNT_PREFIX)


def bond_count_columns(names) -> list[str]:
    """The bond-count columns (eq_IJ) among thermo column names."""
    return _pair_columns(names, BOND_COUNT_PREFIX)


def pair_count_columns(names) -> list[str]:
    """The per-pair count columns, contacts (n_IJ) and bonds (eq_IJ), among thermo column names."""
    return contact_count_columns(names) + bond_count_columns(names)


#: stage codes of the cycle (v_stage)
STAGE_NAMES = {1: "compaction", 2: "heating", 3: "hold", 4: "cooling", 5: "unloading"}
SINTERING_STAGES = (2, 3)       # heating + hold at Ts: the window of Fig. 10
#: entry columns of contacts.dump (its header says c_cpgl[1] ...; renamed on reading)
CYCLE_CONTACT_COLUMNS = local_columns(force=True)   # ids, force, the sinter history slots
#: columns particles.dump must have
PARTICLE_COLUMNS = ["id", "type", "x", "y", "z", "radius", "vx", "vy", "vz", "fx", "fy", "fz",
                    *[f"c_stress[{i}]" for i in range(1, 7)]]
_CONTACT_INTS = INT_COLUMNS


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


def short_thermo_name(header: str) -> str:
    """Short name of a thermo header word: :data:`THERMO_NAMES`, else without a leading ``v_``."""
    header = str(header)
    return THERMO_NAMES.get(header, header[2:] if header.startswith("v_") else header)


def friendly_thermo(thermo: pd.DataFrame, source="thermo") -> pd.DataFrame:
    """Rename the log's thermo columns to short names (:data:`THERMO_NAMES`) and add ``time_min``.

    LIGGGHTS prints the header of ``thermo_style custom ... v_stage ...`` either as ``v_stage``
    or as ``stage``: both are accepted (a leading ``v_`` is removed from every column), so are
    additional columns (e.g. ``rho_lens``); ``Step`` -> ``step``, ``CPULeft`` -> ``cpu_left``.
    Columns are found by name, never by position. All short names of :data:`THERMO_NAMES` are
    required (ReadError naming ``source`` otherwise); ``stage`` and ``step`` become int, other
    columns (e.g. ``run`` of :func:`~liggghts_sinter.readers.read_thermo`) are kept. Units in
    ``attrs["units"]``."""
    df = thermo.rename(columns=short_thermo_name)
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
    df.attrs["units"] = {**{c: u for c, u in THERMO_UNITS.items() if c in df}, **{c: "1" for c in pair_count_columns(df.columns)}}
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


def phase_names(run) -> tuple[dict[int, str], str]:
    """({type: name} of the run's particle types, where they come from): from the run folder's
    material include (:data:`MATERIALS`), else the paper's NiAl and Al2O3."""
    path = Path(run) / MATERIALS
    if path.is_file():
        return include_phase_names(path), str(path)
    return dict(PAPER_PHASE_NAMES), f"the paper's (no {MATERIALS} in the run folder)"


# --- snapshots --------------------------------------------------------------------------------

def check_particles(atoms: pd.DataFrame, path, step) -> None:
    require_columns(atoms, PARTICLE_COLUMNS, f"{path} (step {step})")


def contact_frames(path, every=1, progress=False):
    """Iterator over the frames of a contacts.dump, columns :data:`CYCLE_CONTACT_COLUMNS`."""
    return read_dump_local(path, every=every, progress=progress, columns=CYCLE_CONTACT_COLUMNS,
                           int_columns=_CONTACT_INTS)


def snapshot_steps(run) -> list[int]:
    """Timesteps of the frames of ``run/particles.dump``, from its frame index (not parsed)."""
    path = run_file(run, PARTICLES)
    index = frame_index(path)
    if not len(index):
        raise ReadError(path, 1, "no ITEM: TIMESTEP (not a dump file, or empty)")
    bad = [line for line, s in zip(index.lines, index.steps) if s < 0]
    if bad and bad[0] != index.lines[-1]:     # a cut last frame is the readers' business
        raise ReadError(path, bad[0] + 1, "bad TIMESTEP value")
    return [s for s in index.steps if s >= 0]


def read_snapshot(run, step: int | None = None):
    """``(step, box, atoms, contacts)`` of one snapshot (``step=None``: the last complete one of
    particles.dump), each file read by a seek to that frame.

    ``atoms``: the particles.dump frame (columns :data:`PARTICLE_COLUMNS`);
    ``contacts``: the contacts.dump frame of the same step (:data:`CYCLE_CONTACT_COLUMNS`).
    ReadError if the step is in neither file / only in one of them."""
    ppath, cpath = run_file(run, PARTICLES), run_file(run, CONTACTS)
    if step is None:
        s, box, atoms = read_dump_last(ppath)
    else:
        steps = frame_index(ppath).steps
        if int(step) not in steps:
            raise ReadError(ppath, None, f"no snapshot at step {step}; steps: {steps_text(s for s in steps if s >= 0)}")
        s, box, atoms = read_dump_step(ppath, int(step))
    check_particles(atoms, ppath, s)
    try:
        _, _, contacts = read_dump_local_step(cpath, s, columns=CYCLE_CONTACT_COLUMNS, int_columns=_CONTACT_INTS)
    except ReadError as exc:
        raise ReadError(cpath, None, f"no contact frame at step {s} (particles.dump has it)") from exc
    return s, box, atoms, contacts


def read_snapshots(run, steps) -> dict[int, tuple[dict, pd.DataFrame, pd.DataFrame]]:
    """{step: (box, atoms, contacts)} for the given steps (in step order), a seek per frame.
    ReadError naming the first step that is missing from either file."""
    out = {}
    for s in sorted({int(s) for s in steps}):
        _, box, atoms, contacts = read_snapshot(run, s)
        out[s] = (box, atoms, contacts)
    return out
