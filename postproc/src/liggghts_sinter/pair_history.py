"""Time history of one two-particle contact (examples/two_particle): overlap from the particle
dump, neck radius / viscous overlap / state from the contact dump, temperature from the log."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .contact_layout import HISTORY_COLUMNS, STATE_LABELS, local_columns
from .readers import read_dump, read_dump_local, read_log

# dump local columns written by the examples and tests: c_cpgl[1..9] of
# `compute pair/gran/local id history` with pair_style gran model sinter tangential history
CONTACT_COLUMNS = local_columns()              # id1 id2 periodic + the sinter history slots
STATE_NAMES = STATE_LABELS


def read_pair_history(folder, dt: float | None = None, particles: str = "particles.dump",
                      contacts: str = "contacts.dump") -> pd.DataFrame:
    """One row per dump step: step, time (step*dt; dt from the log when not given), overlap u [m]
    = r1 + r2 - |x2 - x1|, radii, masses, forces, and the contact's state, neck [m], uv [m],
    pair code (NaN when the particles do not touch)."""
    folder = Path(folder)
    if dt is None:
        dt = _timestep_from_log(folder / "log.liggghts")
    frames = {step: df for step, _, df in read_dump_local(folder / contacts, columns=CONTACT_COLUMNS,
                                                            int_columns=["id1", "id2"])}
    rows = []
    for step, _, atoms in read_dump(folder / particles):
        if len(atoms) != 2:
            raise ValueError(f"{folder / particles}: step {step} has {len(atoms)} particles, expected 2")
        a = atoms.sort_values("id").reset_index(drop=True)
        xyz = a[["x", "y", "z"]].to_numpy()
        row = {"step": step, "time": step * dt, "u": a.radius[0] + a.radius[1] - float(np.linalg.norm(xyz[1] - xyz[0])),
               "r1": a.radius[0], "r2": a.radius[1], "x1": xyz[0, 0]}
        for col in ("mass", "fx", "fz"):
            if col in a:
                row[col + "1"], row[col + "2"] = a[col][0], a[col][1]
        c = frames.get(step)
        if c is not None and len(c):
            row.update({k: float(c[k].iloc[0]) for k in HISTORY_COLUMNS})
        rows.append(row)
    df = pd.DataFrame(rows)
    for k in HISTORY_COLUMNS:
        if k not in df:
            df[k] = np.nan
    df["neck_over_rmin"] = df.neck / np.minimum(df.r1, df.r2)
    df.attrs["units"] = {"time": "s", "u": "m", "neck": "m", "uv": "m", "r1": "m", "r2": "m"}
    return df


def _timestep_from_log(log) -> float:
    """dt from a thermo block with Step and Time columns, else from an echoed `timestep` line"""
    for block in read_log(log):
        if "Time" in block and (block.Step > 0).any():
            row = block[block.Step > 0].iloc[-1]
            return float(row.Time / row.Step)
    for line in Path(log).read_text(errors="replace").splitlines():
        words = line.split()
        if len(words) == 2 and words[0] == "timestep":
            return float(words[1])
    raise ValueError(f"{log}: no thermo 'time' column and no echoed 'timestep'; pass dt")


def with_temperature(df: pd.DataFrame, log) -> pd.DataFrame:
    """Adds the temperature [degC] interpolated from the thermo column `temp` (fix sinter/temperature ID temp)."""
    blocks = [b for b in read_log(log) if "temp" in b.columns]
    if not blocks:
        raise ValueError(f"{log}: no thermo column 'temp' (f_temp)")
    th = pd.concat(blocks)
    out = df.copy()
    out["T_C"] = np.interp(out.step, th.Step, th.temp) - 273.15
    return out
