"""A loose specimen as a diluted jammed one (A69): particles removed at random from a jammed
specimen, in its box, down to the target packing fraction.

Why: below about 0.5 the frictionless contraction of the generator leaves a gas, not a compact
(3Y-TZP at 0.43: coordination 2.0 within 1 % of contact, and its DEM curve at 20 K/min rose from
0.444 to 0.456 while the powder's rises to about 0.9). A real green compact that loose holds
together by adhesion and friction. Removing particles from a jammed packing keeps a connected
network whose coordination falls with the density roughly as Z_jam phi / phi_jam (measured for 3Y-TZP:
6.21 at 0.665 -> 3.92 at 0.430; German's 2 + 11 phi^2 gives 4.04), the size distribution in
expectation and the isotropy. Removal is per type, in proportion, so the volume fractions stay.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..readers import read_data_box
from ..readers.dump import read_dump_last
from .data_file import write_data, write_dump

__all__ = ["DILUTE_BELOW_PHI", "JAMMED_PREFIX", "dilute_specimen"]

JAMMED_PREFIX = "jammed"      # the jammed specimen is kept as jammed.{data,dump,restart}
# below this the loop's DEM stage dilutes (A69): contracted specimens measured at 0.59 (alumina)
# keep coordination 4.7 within 1 % of contact and sinter as a compact, at 0.43 (3Y-TZP) only 2.0
DILUTE_BELOW_PHI = 0.5


def _ntypes(data_path) -> int:
    with open(data_path) as f:
        for line in f:
            w = line.split()
            if w[1:3] == ["atom", "types"]:
                return int(w[0])
    raise ValueError(f"{data_path}: no 'N atom types' line in the header")


def _removal(volumes: np.ndarray, target: float, rng: np.random.Generator) -> np.ndarray:
    """Mask of the particles kept: removed in random order while the kept volume is above
    ``target``; the last one comes back if that lands nearer the target."""
    keep = np.ones(len(volumes), bool)
    kept, last = float(volumes.sum()), None
    for i in rng.permutation(len(volumes)):
        if kept <= target:
            break
        keep[i], kept, last = False, kept - volumes[i], i
    if last is not None and abs(kept + volumes[last] - target) < abs(kept - target):
        keep[last] = True
    return keep


def dilute_specimen(folder, phi: float, seed: int) -> dict:
    """Dilute the jammed specimen ``folder``/dense.* to packing fraction ``phi``: the jammed files
    move to jammed.*, dense.data and dense.dump become the diluted specimen (its restart is not
    written: nothing reads it). Returns dict(jammed_phi, removed, kept)."""
    out = Path(folder)
    step, _, atoms = read_dump_last(out / "dense.dump")
    box = read_data_box(out / "dense.data")
    ntypes = _ntypes(out / "dense.data")
    volume_box = float(np.prod(box[:, 1] - box[:, 0]))
    vol = 4.0 / 3.0 * np.pi * atoms.radius.to_numpy() ** 3
    phi_jam = vol.sum() / volume_box
    if not 0 < phi < phi_jam:
        raise ValueError(f"dilution: phi {phi} must be in (0, {phi_jam:.4f}), the jammed specimen's packing fraction")
    rng = np.random.default_rng([seed, 2])          # own stream, still seed-determined
    keep = np.zeros(len(atoms), bool)
    types = atoms.type.to_numpy()
    for t in np.unique(types):                      # each type in proportion: the volume fractions stay
        sel = np.flatnonzero(types == t)
        keep[sel] = _removal(vol[sel], vol[sel].sum() * phi / phi_jam, rng)
    for ext in ("data", "dump", "restart"):
        if (out / f"dense.{ext}").exists():
            shutil.move(out / f"dense.{ext}", out / f"{JAMMED_PREFIX}.{ext}")
    kept = atoms[keep].reset_index(drop=True)
    r = kept.radius.to_numpy()
    density = kept["mass"].to_numpy() / (4.0 / 3.0 * np.pi * r ** 3)     # mass-scaled, as the jammed data file
    write_data(out / "dense.data", box, kept[["x", "y", "z"]].to_numpy(), 2 * r, kept.type.to_numpy(), density,
               ntypes=ntypes, title=f"liggghts-sinter specimen: jammed at {phi_jam:.4f}, diluted to {phi} (A69)")
    write_dump(out / "dense.dump", step, box, kept)
    return dict(jammed_phi=float(phi_jam), removed=int((~keep).sum()), kept=int(keep.sum()))
